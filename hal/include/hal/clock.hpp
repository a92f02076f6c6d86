#pragma once
// Clocks. The only time source the pipeline's callers use.
#include <cstdint>

namespace mocapi::hal {

// CLOCK_MONOTONIC in nanoseconds.
[[nodiscard]] uint64_t monotonicNs();

} // namespace mocapi::hal
