#include "hal/events.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <unistd.h>

namespace mocapi::hal {

static_assert(sizeof(sigset_t) <= 128, "StopSignals::oldMask_ holds a sigset_t");

Waker::~Waker()
{
	if (fd_ >= 0)
		::close(fd_);
}

bool Waker::open(std::string *err)
{
	fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
	if (fd_ < 0) {
		*err = std::string("eventfd: ") + std::strerror(errno);
		return false;
	}
	return true;
}

void Waker::wake()
{
	const uint64_t one = 1;
	// EAGAIN only when the counter is about to overflow: a wake-up is pending anyway.
	(void)!::write(fd_, &one, sizeof(one));
}

void Waker::drain()
{
	uint64_t v = 0;
	(void)!::read(fd_, &v, sizeof(v));
}

StopSignals::~StopSignals()
{
	if (fd_ >= 0)
		::close(fd_);
	if (masked_) {
		// oldMask_ is bytes (the header holds no OS types): copy it into a sigset_t.
		sigset_t old;
		std::memcpy(&old, oldMask_, sizeof(old));
		::pthread_sigmask(SIG_SETMASK, &old, nullptr);
	}
}

bool StopSignals::open(std::string *err)
{
	sigset_t set;
	sigemptyset(&set);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGINT);
	sigaddset(&set, SIGHUP);
	sigset_t old;
	if (::pthread_sigmask(SIG_BLOCK, &set, &old) != 0) {
		*err = "cannot block the stop signals";
		return false;
	}
	std::memcpy(oldMask_, &old, sizeof(old));
	masked_ = true;
	fd_ = ::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
	if (fd_ < 0) {
		*err = std::string("signalfd: ") + std::strerror(errno);
		return false;
	}
	return true;
}

int StopSignals::take()
{
	signalfd_siginfo si;
	const ssize_t r = ::read(fd_, &si, sizeof(si));
	return r == ssize_t(sizeof(si)) ? int(si.ssi_signo) : 0;
}

int pollReadable(const int *fds, bool *ready, int n, int timeoutMs)
{
	constexpr int kMax = 16;
	pollfd p[kMax];
	const int m = n < kMax ? n : kMax;
	for (int i = 0; i < m; ++i) {
		p[i].fd = fds[i];
		p[i].events = POLLIN;
		p[i].revents = 0;
		ready[i] = false;
	}
	const int r = ::poll(p, nfds_t(m), timeoutMs);
	if (r < 0)
		return -errno;
	for (int i = 0; i < m; ++i)
		ready[i] = fds[i] >= 0 && (p[i].revents & (POLLIN | POLLHUP | POLLERR)) != 0;
	return r;
}

} // namespace mocapi::hal
