#pragma once
// One Euro filter (Casiez et al. 2012) in fixed point, on 3D marker positions.
//
// Per sample, with Te = dt (from microsecond timestamps):
//   alpha(fc) = 1 / (1 + tau / Te) = Te / (Te + tau),  tau = 1 / (2 pi fc)
//   dx  = (x - x^) / Te,  dx^ = dx^ + alpha(dCutoff) (dx - dx^)        (velocity, mm/s)
//   fc  = minCutoff + beta |dx^|                                       (one cutoff for the
//   x^  = x^ + alpha(fc) (x - x^)                                       vector: isotropic)
// Integer only at run time. The first sample, a gap longer than kOneEuroMaxGapUs and a
// timestamp going backwards reset the filter (the sample passes through); a repeated
// timestamp (dt = 0) leaves the state alone and returns the current estimate.
//
// Defaults ("gentle", measured in tests/geometry/test_one_euro.cpp at 60 Hz, 0.5 mm noise):
// 1.5 Hz at rest cuts the jitter of a still marker 2.5x (0.49 -> 0.19 mm rms); beta 0.1 Hz
// per mm/s lifts the cutoff to ~200 Hz at 2 m/s (the discrete lag of a ramp is
// (1 - alpha) / alpha frames): 0.05 frame on a 2 m/s ramp, 0.06 frame on an oscillation
// peaking at 2 m/s. The 3 Hz derivative filter lets the cutoff rise within a frame or two
// of a punch starting. Chosen on rendered takes (CMU punch and dance clips at 60 fps),
// where the earlier 1.5 Hz / 0.04 / 1 Hz set lagged fast hands by 0.3-1 frame (5-15 mm)
// and this set costs < 0.3 mm RMS against no filter.
#include <cstdint>

#include "dsp/fixed.hpp"

namespace mocapi::dsp {

inline constexpr int32_t kOneEuroMinCutoffHzQ16 = 98304;  // round(1.5 * 2^16), 1.5 Hz
inline constexpr int32_t kOneEuroBetaQ16 = 6554;          // round(0.1 * 2^16), Hz per mm/s
inline constexpr int32_t kOneEuroDCutoffHzQ16 = 196608;   // round(3.0 * 2^16), 3 Hz
inline constexpr uint64_t kOneEuroMaxGapUs = 250000;      // 0.25 s: longer gaps reset
// Cutoffs are clamped to [0.01 Hz, 1000 Hz] (tau stays finite and alpha well defined).
inline constexpr int32_t kOneEuroMinHzQ16 = 655;          // round(0.01 * 2^16)
inline constexpr int32_t kOneEuroMaxHzQ16 = 65536000;     // 1000 * 2^16

struct OneEuroParamsQ {
	int32_t minCutoffHzQ16 = kOneEuroMinCutoffHzQ16;  // Hz, q15_16
	int32_t betaQ16 = kOneEuroBetaQ16;                // cutoff slope, Hz per (mm/s), q15_16
	int32_t dCutoffHzQ16 = kOneEuroDCutoffHzQ16;      // derivative cutoff, Hz, q15_16
	bool enabled = true;
};

// alpha = dt / (dt + tau) in q1_30 for a cutoff fc (Hz q15_16, clamped as above) and a
// step dtUs (1 <= dtUs <= kOneEuroMaxGapUs). Exposed for tests and tools.
[[nodiscard]] int32_t oneEuroAlphaQ30(int32_t fcHzQ16, uint64_t dtUs);

class OneEuro3 {
public:
	void configure(const OneEuroParamsQ &p) { params_ = p; }
	void reset() { primed_ = false; }
	// Filters one sample taken at tUs (microseconds, increasing); returns the estimate.
	// Disabled: returns the sample and keeps the filter reset.
	[[nodiscard]] Vec3Mm filter(const Vec3Mm &xMmQ16, uint64_t tUs);

private:
	OneEuroParamsQ params_;
	bool primed_ = false;
	uint64_t lastUs_ = 0;
	Vec3Mm x_;      // filtered position, mm q15_16
	Vec3Mm dx_;     // filtered velocity, mm/s q15_16
};

} // namespace mocapi::dsp
