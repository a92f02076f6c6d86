// Compile-time checks of the fixed-point helpers (no code is generated here).
#include "dsp/fixed.hpp"

namespace mocapi::dsp {

static_assert(roundShift(3, 1) == 2 && roundShift(-3, 1) == -2, "half away from zero");
static_assert(roundDiv(7, 2) == 4 && roundDiv(-7, 2) == -4 && roundDiv(7, -2) == -4);
static_assert(isqrt64(0) == 0 && isqrt64(15) == 3 && isqrt64(16) == 4);
static_assert(isqrt64(~uint64_t{0}) == 0xFFFFFFFFu && isqrt64Serial(~uint64_t{0}) == 0xFFFFFFFFu);
static_assert(isqrt64(1) == 1 && isqrt64(2) == 1 && isqrt64(3) == 1 && isqrt64(4) == 2);
static_assert(isqrt64(0xFFFFFFFE00000001) == 0xFFFFFFFFu && isqrt64(0xFFFFFFFE00000000) == 0xFFFFFFFEu);

} // namespace mocapi::dsp
