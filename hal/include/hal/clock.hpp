#pragma once
// Clocks. The only time source the pipeline's callers use.
#include <cstdint>

namespace mocapi::hal {

// CLOCK_MONOTONIC in nanoseconds.
[[nodiscard]] uint64_t monotonicNs();

} // namespace mocapi::hal

namespace mocapi::hal {

// Sleeps until CLOCK_MONOTONIC reaches tNs (returns at once when it has passed).
void sleepUntilNs(uint64_t tNs);

} // namespace mocapi::hal
