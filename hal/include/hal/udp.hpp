#pragma once
// UDP datagrams, IPv4 and IPv6: a non-blocking sender (unicast, broadcast, multicast;
// optional source address) and a receiver (any address, a local address, or a joined
// multicast group). One datagram per send(); a datagram the socket cannot take now is
// dropped and counted, never waited for.
//
// Memory: no allocation after open().
#include <cstddef>
#include <cstdint>
#include <string>

namespace mocapi::hal {

// "HOST:PORT", "[V6ADDR]:PORT" (V6ADDR may carry %iface), or a bare "PORT" (host empty).
// False when the port is not 1..65535 (0 allowed when allowZeroPort).
[[nodiscard]] bool parseHostPort(const std::string &spec, std::string *host, uint16_t *port,
				 bool allowZeroPort = false);

struct UdpSenderOptions {
	std::string bindAddress;  // source address ("" = any); "ADDR" or "ADDR:PORT" / "[ADDR]:PORT"
	int multicastHops = 1;    // TTL / hop limit of multicast datagrams
	bool multicastLoop = true;
};

struct UdpStats {
	uint64_t sent = 0;
	uint64_t dropBusy = 0;     // socket buffer full (EAGAIN, ENOBUFS)
	uint64_t dropRefused = 0;  // an earlier datagram was refused (ICMP port unreachable)
	uint64_t dropError = 0;    // any other error (no route, network down, ...)
	int lastErrno = 0;
};

class UdpSender {
public:
	UdpSender() = default;
	~UdpSender();
	UdpSender(const UdpSender &) = delete;
	UdpSender &operator=(const UdpSender &) = delete;

	// destination "HOST:PORT" (numeric or a name, resolved once here). False with *err.
	[[nodiscard]] bool open(const std::string &destination, const UdpSenderOptions &opt,
				std::string *err);
	void close();
	// One datagram; false when it was dropped (counted in stats()).
	bool send(const uint8_t *data, size_t n);
	[[nodiscard]] const UdpStats &stats() const { return stats_; }
	[[nodiscard]] bool isIpv6() const { return ipv6_; }

private:
	int fd_ = -1;
	bool ipv6_ = false;
	alignas(8) unsigned char addr_[128] = {}; // sockaddr_storage
	unsigned addrLen_ = 0;
	UdpStats stats_;
};

class UdpReceiver {
public:
	UdpReceiver() = default;
	~UdpReceiver();
	UdpReceiver(const UdpReceiver &) = delete;
	UdpReceiver &operator=(const UdpReceiver &) = delete;

	// "PORT" (every local IPv6 and IPv4 address), "ADDR:PORT" (one local address), or a
	// multicast "GROUP:PORT" (joined on the default interface, or %iface for IPv6).
	// Port 0 picks a free port (see port()).
	[[nodiscard]] bool open(const std::string &spec, std::string *err);
	void close();
	// Waits up to timeoutMs (-1 forever) for one datagram: its length (truncated to cap),
	// 0 on timeout, -errno on error.
	[[nodiscard]] long receive(uint8_t *data, size_t cap, int timeoutMs);
	[[nodiscard]] uint16_t port() const { return port_; }

private:
	int fd_ = -1;
	uint16_t port_ = 0;
};

} // namespace mocapi::hal
