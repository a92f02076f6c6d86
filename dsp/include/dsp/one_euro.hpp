#pragma once
// One Euro filter (Casiez et al. 2012) in fixed point, on 3D marker positions.
#include <cstdint>

#include "dsp/fixed.hpp"

namespace mocapi::dsp {

struct OneEuroParamsQ {
	int32_t minCutoffHzQ16 = 0;   // Hz, q15_16
	int32_t betaQ16 = 0;          // cutoff slope, Hz per (mm/s), q15_16
	int32_t dCutoffHzQ16 = 0;     // derivative cutoff, Hz, q15_16
	bool enabled = true;
};

class OneEuro3 {
public:
	void configure(const OneEuroParamsQ &p) { params_ = p; }
	void reset() { primed_ = false; }
	// Filters one sample taken at tUs (microseconds, increasing); returns the estimate.
	[[nodiscard]] Vec3i filter(const Vec3i &xMmQ16, uint64_t tUs);

private:
	OneEuroParamsQ params_;
	bool primed_ = false;
	uint64_t lastUs_ = 0;
	Vec3i x_;      // filtered position, mm q15_16
	Vec3i dx_;     // filtered velocity, mm/s q15_16
};

} // namespace mocapi::dsp
