#pragma once
// What a poll-driven main loop waits on: a Waker (eventfd) that other threads bump, the stop
// signals as a descriptor (signalfd), and poll() over a few descriptors.
//
// Memory: nothing is allocated after open().
#include <cstdint>
#include <string>

namespace mocapi::hal {

// A counter one thread increments (wake) to make another's poll() return.
class Waker {
public:
	Waker() = default;
	~Waker();
	Waker(const Waker &) = delete;
	Waker &operator=(const Waker &) = delete;

	[[nodiscard]] bool open(std::string *err);
	[[nodiscard]] int fd() const { return fd_; }
	// Safe from any thread; never blocks.
	void wake();
	// Clears pending wake-ups (the reader's side).
	void drain();

private:
	int fd_ = -1;
};

// SIGTERM, SIGINT and SIGHUP delivered through a descriptor. open() blocks them in the calling
// thread, so call it before any other thread is made (threads inherit the mask); the
// destructor restores the previous mask.
class StopSignals {
public:
	StopSignals() = default;
	~StopSignals();
	StopSignals(const StopSignals &) = delete;
	StopSignals &operator=(const StopSignals &) = delete;

	[[nodiscard]] bool open(std::string *err);
	[[nodiscard]] int fd() const { return fd_; }
	// The number of a pending signal (SIGTERM, ...), or 0 when none is pending.
	[[nodiscard]] int take();

private:
	int fd_ = -1;
	bool masked_ = false;
	alignas(8) unsigned char oldMask_[128] = {}; // sigset_t
};

// poll() for readability: ready[i] is set for each fds[i] that is readable (or hung up);
// negative fds are ignored. Returns the number ready, 0 on timeout (timeoutMs -1: forever),
// -errno on error (-EINTR included).
[[nodiscard]] int pollReadable(const int *fds, bool *ready, int n, int timeoutMs);

} // namespace mocapi::hal
