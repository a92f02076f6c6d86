#pragma once
// The system calls the V4L2 backend makes, behind one seam: the real kernel in production, a
// fake kernel in the unit tests (short buffers, corrupt JPEG, timestamps going backwards,
// EAGAIN storms, a device vanishing mid-stream: what no driver does on demand).
//
// Every call returns its result or a negated errno value (-ENODEV); none leaves anything in
// errno. ioctl() and poll() retry EINTR themselves.
#include <cstddef>
#include <cstdint>

namespace mocapi::hal {

class V4l2Io {
public:
	virtual ~V4l2Io() = default;
	// open(path, O_RDWR | O_NONBLOCK | O_CLOEXEC): a descriptor, or -errno.
	[[nodiscard]] virtual int open(const char *path) = 0;
	virtual void close(int fd) = 0;
	// ioctl(fd, request, arg): 0 (or the ioctl's non-negative result), or -errno.
	[[nodiscard]] virtual int ioctl(int fd, unsigned long request, void *arg) = 0;
	// poll() on one descriptor: 1 with *revents set, 0 on timeout, or -errno.
	[[nodiscard]] virtual int poll(int fd, short events, int timeoutMs, short *revents) = 0;
	// mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset): nullptr on failure.
	[[nodiscard]] virtual void *mmap(int fd, size_t length, int64_t offset) = 0;
	virtual void munmap(void *addr, size_t length) = 0;
	// CLOCK_MONOTONIC in nanoseconds, and a sleep on that clock.
	[[nodiscard]] virtual uint64_t nowNs() = 0;
	virtual void sleepNs(uint64_t ns) = 0;
};

// The real kernel (one process-wide instance; stateless, so shared freely).
[[nodiscard]] V4l2Io &systemV4l2Io();

} // namespace mocapi::hal
