#include "hal/clock.hpp"

#include <time.h>

namespace mocapi::hal {

uint64_t monotonicNs()
{
	timespec ts{};
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return uint64_t(ts.tv_sec) * 1000000000u + uint64_t(ts.tv_nsec);
}

} // namespace mocapi::hal
