#include "support/notify_socket.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace mocapi::test {

int bindNotifySocket(const std::string &name)
{
	sockaddr_un a{};
	if (name.size() < 2 || name[0] != '@' || name.size() > sizeof(a.sun_path)) {
		errno = EINVAL;
		return -1;
	}
	const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
	if (fd < 0)
		return -1;
	a.sun_family = AF_UNIX;
	std::memcpy(a.sun_path, name.data(), name.size());
	a.sun_path[0] = '\0';
	if (::bind(fd, reinterpret_cast<sockaddr *>(&a),
		   socklen_t(offsetof(sockaddr_un, sun_path) + name.size())) != 0) {
		const int e = errno;
		::close(fd);
		errno = e;
		return -1;
	}
	return fd;
}

} // namespace mocapi::test
