#pragma once
// The samples of BackgroundModel::compensate (background.hpp): on the kGainSampleStep grid,
// the ratio of each of the frame's R', G', B' to the learned model's, binned by q8 ratio.
// A row of packed 4:2:2 (YUYV, UYVY) has kernels:
//   gainSamplesPackedPortable  one sample at a time, three integer divisions (background.cpp)
//   gainSamplesPackedAvx2      eight samples a step: loads and shuffles of the frame's and the
//                              model's bytes (no gathers), R', G', B' in 32-bit lanes, the
//                              divisions as exact reciprocal products, then the 24 histogram
//                              increments
//                              (background_avx2.cpp)
// Both add the same counts to the same bins for the same input (tests/dsp/test_background.cpp)
// and read only bytes of the row from its first byte to the last one the portable kernel reads.
// Frame row: pixel c's Y at fy[2c], its pair's U, V at fu[2c], fv[2c] (c even); model row:
// Y at by[c], U, V at buv[c], buv[c + 1]. hist is kGainBinCount bins per channel (R', G', B'
// one after the other). Returns the number of samples (columns kGainSampleStep / 2 + k
// kGainSampleStep below width).
#include <cstdint>

#include "dsp/background.hpp"
#include "dsp/classify.hpp"

namespace mocapi::dsp {

namespace gain {

// Gamma-encoded R', G', B' of a limited-range BT.601 YUV triple, not clamped (a linear
// map, so that gains on R', G', B' map back to YUV exactly; BackgroundModel::current()
// uses the same integers). Scaling: q8 coefficients, |298 * 239| + |516 * 127| < 2^18;
// results within about -230..+535.
struct Rgb {
	int32_t r, g, b;
};
[[nodiscard]] inline Rgb rgbOf(int32_t y, int32_t u, int32_t v)
{
	const int32_t c = y - 16, d = u - 128, e = v - 128;
	return {(298 * c + 409 * e + 128) >> 8, (298 * c - 100 * d - 208 * e + 128) >> 8,
		(298 * c + 516 * d + 128) >> 8};
}

// One ratio sample of a channel: frame value f over stored value s, into its gain bin
// (q8 ratio - kGainMinQ8), or into the last bin when the ratio is outside the gain range,
// f <= 0 or s < kMinStored. The last three need no test of their own: f <= 0 gives a
// quotient <= 0, and a dark stored value is replaced by the divisor kNoRatio, whose
// quotient is below 8 in magnitude; both fall below kGainMinQ8.
// Scaling: |f| < 2^10, so f * 256 < 2^18.
inline constexpr int32_t kMinStored = 32; // darker stored values give coarse ratios
inline constexpr int32_t kNoRatio = 1 << 15;
inline constexpr int32_t kDumpBin = kGainMaxQ8 - kGainMinQ8;
[[gnu::always_inline]] inline void addRatio(int32_t *hist, int32_t f, int32_t s)
{
	const int32_t d = s < kMinStored ? kNoRatio : s;
	const uint32_t q = static_cast<uint32_t>(f * 256 / d - kGainMinQ8);
	++hist[q < uint32_t{kDumpBin} ? q : uint32_t{kDumpBin}];
}

} // namespace gain

// Bins per channel: one per q8 gain step in kGainMinQ8 .. kGainMaxQ8 - 1, then the dump bin.
inline constexpr int32_t kGainBinCount = kGainMaxQ8 - kGainMinQ8 + 1;

[[nodiscard]] int32_t gainSamplesPackedPortable(const uint8_t *fy, const uint8_t *fu,
						const uint8_t *fv, const uint8_t *by,
						const uint8_t *buv, int32_t width, int32_t *hist);
[[nodiscard]] int32_t gainSamplesPackedAvx2(const uint8_t *fy, const uint8_t *fu, const uint8_t *fv,
					    const uint8_t *by, const uint8_t *buv, int32_t width,
					    int32_t *hist);

// The kernel for level (the portable one where level's is not built), for compensate().
[[nodiscard]] GainRowFn gainSamplesKernel(SimdLevel level);

} // namespace mocapi::dsp
