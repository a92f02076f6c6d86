#include "hal/udp.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace mocapi::hal {

namespace {

static_assert(sizeof(sockaddr_storage) <= 128);

bool resolve(const std::string &host, uint16_t port, int family, bool passive, sockaddr_storage *out,
	     socklen_t *len, std::string *err)
{
	addrinfo hints{};
	hints.ai_family = family;
	hints.ai_socktype = SOCK_DGRAM;
	hints.ai_flags = passive ? AI_PASSIVE : 0;
	addrinfo *res = nullptr;
	const std::string service = std::to_string(port);
	const int r = getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(), &hints, &res);
	if (r != 0 || !res) {
		*err = (host.empty() ? std::string("*") : host) + ": " + gai_strerror(r);
		return false;
	}
	std::memcpy(out, res->ai_addr, res->ai_addrlen);
	*len = res->ai_addrlen;
	freeaddrinfo(res);
	return true;
}

bool isMulticast(const sockaddr_storage &a)
{
	if (a.ss_family == AF_INET)
		return IN_MULTICAST(ntohl(reinterpret_cast<const sockaddr_in &>(a).sin_addr.s_addr));
	if (a.ss_family == AF_INET6)
		return IN6_IS_ADDR_MULTICAST(&reinterpret_cast<const sockaddr_in6 &>(a).sin6_addr);
	return false;
}

std::string errnoText(const std::string &what)
{
	return what + ": " + std::strerror(errno);
}

} // namespace

bool parseHostPort(const std::string &spec, std::string *host, uint16_t *port, bool allowZeroPort)
{
	std::string p;
	if (!spec.empty() && spec[0] == '[') {
		const size_t close = spec.find(']');
		if (close == std::string::npos || close + 1 >= spec.size() || spec[close + 1] != ':')
			return false;
		*host = spec.substr(1, close - 1);
		p = spec.substr(close + 2);
	} else {
		const size_t colon = spec.rfind(':');
		if (colon == std::string::npos) {
			host->clear();
			p = spec;
		} else {
			*host = spec.substr(0, colon);
			p = spec.substr(colon + 1);
			if (host->find(':') != std::string::npos)
				return false; // a bare IPv6 address needs [brackets]
		}
	}
	char *end = nullptr;
	const unsigned long v = std::strtoul(p.c_str(), &end, 10);
	if (p.empty() || *end != '\0' || v > 65535 || (v == 0 && !allowZeroPort))
		return false;
	*port = uint16_t(v);
	return true;
}

UdpSender::~UdpSender()
{
	close();
}

void UdpSender::close()
{
	if (fd_ >= 0) {
		::close(fd_);
		fd_ = -1;
	}
}

bool UdpSender::open(const std::string &destination, const UdpSenderOptions &opt, std::string *err)
{
	close();
	std::string host;
	uint16_t port = 0;
	if (!parseHostPort(destination, &host, &port) || host.empty()) {
		*err = "'" + destination + "' is not HOST:PORT (IPv6: [ADDR]:PORT)";
		return false;
	}
	sockaddr_storage dst{};
	socklen_t dstLen = 0;
	if (!resolve(host, port, AF_UNSPEC, false, &dst, &dstLen, err))
		return false;
	const int fd = ::socket(dst.ss_family, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
	if (fd < 0) {
		*err = errnoText("udp socket");
		return false;
	}
	const int one = 1;
	ipv6_ = dst.ss_family == AF_INET6;
	sockaddr_storage src{};
	socklen_t srcLen = 0;
	if (!opt.bindAddress.empty()) {
		std::string bhost = opt.bindAddress;
		uint16_t bport = 0;
		if (opt.bindAddress.find(']') != std::string::npos ||
		    std::count(opt.bindAddress.begin(), opt.bindAddress.end(), ':') == 1) {
			if (!parseHostPort(opt.bindAddress, &bhost, &bport, true)) {
				*err = "bind address '" + opt.bindAddress + "' is not ADDR[:PORT]";
				::close(fd);
				return false;
			}
		}
		if (!resolve(bhost, bport, dst.ss_family, true, &src, &srcLen, err) ||
		    ::bind(fd, reinterpret_cast<sockaddr *>(&src), srcLen) != 0) {
			if (err->empty() || srcLen)
				*err = errnoText("bind " + opt.bindAddress);
			::close(fd);
			return false;
		}
	}
	if (!ipv6_)
		(void)setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof(one));
	if (isMulticast(dst)) {
		const int hops = opt.multicastHops;
		const int loop = opt.multicastLoop ? 1 : 0;
		if (ipv6_) {
			(void)setsockopt(fd, IPPROTO_IPV6, IPV6_MULTICAST_HOPS, &hops, sizeof(hops));
			(void)setsockopt(fd, IPPROTO_IPV6, IPV6_MULTICAST_LOOP, &loop, sizeof(loop));
			const unsigned scope = reinterpret_cast<const sockaddr_in6 &>(dst).sin6_scope_id;
			if (scope)
				(void)setsockopt(fd, IPPROTO_IPV6, IPV6_MULTICAST_IF, &scope, sizeof(scope));
		} else {
			const unsigned char ttl = (unsigned char)(hops), lp = (unsigned char)loop;
			(void)setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl));
			(void)setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &lp, sizeof(lp));
			if (srcLen) {
				const in_addr ifa = reinterpret_cast<const sockaddr_in &>(src).sin_addr;
				(void)setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &ifa, sizeof(ifa));
			}
		}
	}
	std::memcpy(addr_, &dst, dstLen);
	addrLen_ = dstLen;
	fd_ = fd;
	return true;
}

bool UdpSender::send(const uint8_t *data, size_t n)
{
	if (fd_ < 0) {
		stats_.dropError++;
		return false;
	}
	sockaddr_storage dst;
	std::memcpy(&dst, addr_, sizeof(dst)); // addr_ is bytes: the header holds no OS types
	for (;;) {
		const ssize_t r = ::sendto(fd_, data, n, MSG_DONTWAIT | MSG_NOSIGNAL,
					   reinterpret_cast<const sockaddr *>(&dst), socklen_t(addrLen_));
		if (r >= 0) {
			stats_.sent++;
			return true;
		}
		if (errno == EINTR)
			continue;
		stats_.lastErrno = errno;
		if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)
			stats_.dropBusy++;
		else if (errno == ECONNREFUSED)
			stats_.dropRefused++;
		else
			stats_.dropError++;
		return false;
	}
}

UdpReceiver::~UdpReceiver()
{
	close();
}

void UdpReceiver::close()
{
	if (fd_ >= 0) {
		::close(fd_);
		fd_ = -1;
	}
}

bool UdpReceiver::open(const std::string &spec, std::string *err)
{
	close();
	std::string host;
	uint16_t port = 0;
	if (!parseHostPort(spec, &host, &port, true)) {
		*err = "'" + spec + "' is not PORT or ADDR:PORT (IPv6: [ADDR]:PORT)";
		return false;
	}
	sockaddr_storage addr{};
	socklen_t len = 0;
	int fd = -1;
	const int one = 1, zero = 0;
	if (host.empty()) {
		// Every address: a dual-stack IPv6 socket, or IPv4 alone where IPv6 is absent.
		fd = ::socket(AF_INET6, SOCK_DGRAM | SOCK_CLOEXEC, 0);
		if (fd >= 0) {
			(void)setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &zero, sizeof(zero));
			sockaddr_in6 a{};
			a.sin6_family = AF_INET6;
			a.sin6_addr = in6addr_any;
			a.sin6_port = htons(port);
			std::memcpy(&addr, &a, sizeof(a));
			len = sizeof(a);
		} else {
			fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
			sockaddr_in a{};
			a.sin_family = AF_INET;
			a.sin_addr.s_addr = htonl(INADDR_ANY);
			a.sin_port = htons(port);
			std::memcpy(&addr, &a, sizeof(a));
			len = sizeof(a);
		}
		if (fd < 0) {
			*err = errnoText("udp socket");
			return false;
		}
	} else {
		if (!resolve(host, port, AF_UNSPEC, true, &addr, &len, err))
			return false;
		fd = ::socket(addr.ss_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
		if (fd < 0) {
			*err = errnoText("udp socket");
			return false;
		}
	}
	const bool group = isMulticast(addr);
	if (group)
		(void)setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
	if (::bind(fd, reinterpret_cast<sockaddr *>(&addr), len) != 0) {
		*err = errnoText("bind " + spec);
		::close(fd);
		return false;
	}
	if (group) {
		int r = 0;
		if (addr.ss_family == AF_INET) {
			ip_mreq m{};
			m.imr_multiaddr = reinterpret_cast<sockaddr_in &>(addr).sin_addr;
			m.imr_interface.s_addr = htonl(INADDR_ANY);
			r = setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof(m));
		} else {
			ipv6_mreq m{};
			m.ipv6mr_multiaddr = reinterpret_cast<sockaddr_in6 &>(addr).sin6_addr;
			m.ipv6mr_interface = reinterpret_cast<sockaddr_in6 &>(addr).sin6_scope_id;
			r = setsockopt(fd, IPPROTO_IPV6, IPV6_JOIN_GROUP, &m, sizeof(m));
		}
		if (r != 0) {
			*err = errnoText("join multicast group " + host);
			::close(fd);
			return false;
		}
	}
	sockaddr_storage bound{};
	socklen_t blen = sizeof(bound);
	if (getsockname(fd, reinterpret_cast<sockaddr *>(&bound), &blen) == 0)
		port_ = ntohs(bound.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6 &>(bound).sin6_port
							 : reinterpret_cast<sockaddr_in &>(bound).sin_port);
	fd_ = fd;
	return true;
}

long UdpReceiver::receive(uint8_t *data, size_t cap, int timeoutMs)
{
	if (fd_ < 0)
		return -EBADF;
	pollfd p{fd_, POLLIN, 0};
	const int pr = ::poll(&p, 1, timeoutMs);
	if (pr == 0)
		return 0;
	if (pr < 0)
		return errno == EINTR ? 0 : -long(errno);
	const ssize_t r = ::recv(fd_, data, cap, MSG_DONTWAIT);
	if (r < 0)
		return (errno == EAGAIN || errno == EINTR) ? 0 : -long(errno);
	return long(r);
}

} // namespace mocapi::hal
