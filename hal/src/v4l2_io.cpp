#include "hal/v4l2_io.hpp"

#include <cerrno>
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include "hal/clock.hpp"

namespace mocapi::hal {

namespace {

class SystemV4l2Io final : public V4l2Io {
public:
	int open(const char *path) override
	{
		const int fd = ::open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC);
		return fd < 0 ? -errno : fd;
	}
	void close(int fd) override { ::close(fd); }
	int ioctl(int fd, unsigned long request, void *arg) override
	{
		for (;;) {
			const int r = ::ioctl(fd, request, arg);
			if (r >= 0)
				return r;
			if (errno != EINTR)
				return -errno;
		}
	}
	int poll(int fd, short events, int timeoutMs, short *revents) override
	{
		pollfd p{fd, events, 0};
		for (;;) {
			const int r = ::poll(&p, 1, timeoutMs);
			if (r >= 0) {
				*revents = p.revents;
				return r;
			}
			if (errno != EINTR)
				return -errno;
		}
	}
	void *mmap(int fd, size_t length, int64_t offset) override
	{
		void *p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
				 off_t(offset));
		return p == MAP_FAILED ? nullptr : p;
	}
	void munmap(void *addr, size_t length) override { ::munmap(addr, length); }
	uint64_t nowNs() override { return monotonicNs(); }
	void sleepNs(uint64_t ns) override { sleepUntilNs(monotonicNs() + ns); }
};

} // namespace

V4l2Io &systemV4l2Io()
{
	static SystemV4l2Io io;
	return io;
}

} // namespace mocapi::hal
