#pragma once
// The systemd service notification protocol (sd_notify(3)) without libsystemd: one datagram
// of "KEY=VALUE\n..." text to the AF_UNIX socket named by $NOTIFY_SOCKET (a path, or an
// abstract name when it starts with '@'). READY=1 once running, STATUS=... for
// `systemctl status`, WATCHDOG=1 at least every watchdogUsec() / 2, STOPPING=1 on the way out.
//
// Memory: no allocation after open(); send() writes straight from the caller's bytes.
#include <cstddef>
#include <cstdint>
#include <string>

namespace mocapi::hal {

class SystemdNotifier {
public:
	SystemdNotifier() = default;
	~SystemdNotifier();
	SystemdNotifier(const SystemdNotifier &) = delete;
	SystemdNotifier &operator=(const SystemdNotifier &) = delete;

	// Reads $NOTIFY_SOCKET, $WATCHDOG_USEC and $WATCHDOG_PID. Without $NOTIFY_SOCKET the
	// notifier stays disabled (every send is a no-op that succeeds). False with *err when
	// the variable is set but unusable (too long, not absolute nor '@', no socket).
	[[nodiscard]] bool openFromEnvironment(std::string *err);
	// Opens a given socket name ("/run/..." or "@abstract"); watchdogUsec is taken as given.
	[[nodiscard]] bool open(const std::string &socketName, uint64_t watchdogUsec,
				std::string *err);
	void close();

	[[nodiscard]] bool enabled() const { return fd_ >= 0; }
	// The watchdog interval systemd expects for this process (0: no watchdog). Send
	// WATCHDOG=1 every half of it.
	[[nodiscard]] uint64_t watchdogUsec() const { return watchdogUsec_; }

	// One datagram (non-blocking). False when the socket refused it (counted in failures()).
	bool send(const char *text, size_t n);
	bool send(const char *text);
	[[nodiscard]] uint64_t failures() const { return failures_; }

private:
	int fd_ = -1;
	alignas(8) unsigned char addr_[112] = {}; // sockaddr_un
	unsigned addrLen_ = 0;
	uint64_t watchdogUsec_ = 0;
	uint64_t failures_ = 0;
};

} // namespace mocapi::hal
