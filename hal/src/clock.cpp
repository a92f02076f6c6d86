#include "hal/clock.hpp"

#include <cerrno>
#include <time.h>

namespace mocapi::hal {

uint64_t monotonicNs()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return uint64_t(ts.tv_sec) * 1000000000u + uint64_t(ts.tv_nsec);
}

} // namespace mocapi::hal

namespace mocapi::hal {

void sleepUntilNs(uint64_t tNs)
{
	timespec ts{};
	ts.tv_sec = time_t(tNs / 1000000000u);
	ts.tv_nsec = long(tNs % 1000000000u);
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
	}
}

} // namespace mocapi::hal
