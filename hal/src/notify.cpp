#include "hal/notify.hpp"

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace mocapi::hal {

static_assert(sizeof(sockaddr_un) <= 112, "SystemdNotifier::addr_ holds a sockaddr_un");

SystemdNotifier::~SystemdNotifier()
{
	close();
}

void SystemdNotifier::close()
{
	if (fd_ >= 0)
		::close(fd_);
	fd_ = -1;
}

bool SystemdNotifier::openFromEnvironment(std::string *err)
{
	const char *sock = std::getenv("NOTIFY_SOCKET");
	if (!sock || !*sock)
		return true;
	uint64_t usec = 0;
	if (const char *w = std::getenv("WATCHDOG_USEC")) {
		char *end = nullptr;
		usec = std::strtoull(w, &end, 10);
		if (end == w || *end)
			usec = 0;
		// WATCHDOG_PID names the process the watchdog is for; another process's is not
		// ours.
		if (const char *p = std::getenv("WATCHDOG_PID");
		    p && *p && std::strtol(p, nullptr, 10) != long(::getpid()))
			usec = 0;
	}
	return open(sock, usec, err);
}

bool SystemdNotifier::open(const std::string &name, uint64_t watchdogUsec, std::string *err)
{
	close();
	sockaddr_un a{};
	a.sun_family = AF_UNIX;
	if (name.empty() || (name[0] != '/' && name[0] != '@') ||
	    name.size() >= sizeof(a.sun_path)) {
		*err = "NOTIFY_SOCKET '" + name +
		       "': not an absolute path or @abstract name that fits a socket address";
		return false;
	}
	std::memcpy(a.sun_path, name.data(), name.size());
	if (name[0] == '@')
		a.sun_path[0] =
		    '\0'; // abstract namespace: no terminating NUL, the length says it all
	addrLen_ =
	    unsigned(offsetof(sockaddr_un, sun_path) + name.size() + (name[0] == '@' ? 0 : 1));
	std::memcpy(addr_, &a, sizeof(a));
	fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
	if (fd_ < 0) {
		*err = std::string("NOTIFY_SOCKET: socket: ") + std::strerror(errno);
		return false;
	}
	watchdogUsec_ = watchdogUsec;
	return true;
}

bool SystemdNotifier::send(const char *text, size_t n)
{
	if (fd_ < 0)
		return true;
	sockaddr_un a;
	std::memcpy(&a, addr_, sizeof(a)); // addr_ is bytes: the header holds no OS types
	const ssize_t r = ::sendto(fd_, text, n, MSG_NOSIGNAL | MSG_DONTWAIT,
				   reinterpret_cast<const sockaddr *>(&a), addrLen_);
	if (r != ssize_t(n)) {
		++failures_;
		return false;
	}
	return true;
}

bool SystemdNotifier::send(const char *text)
{
	return send(text, std::strlen(text));
}

} // namespace mocapi::hal
