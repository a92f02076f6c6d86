// First pass of classifyRowsFast, NEON twin of candidates.cpp (candidates.hpp): the
// free-box test on 16 bytes per instruction (AArch64 and 32-bit ARM NEON alike).
#include <arm_neon.h>

#include "dsp/candidates_scan.hpp"

namespace mocapi::dsp {

namespace {

struct InRangeNeon {
	uint8x16_t lo[2], span[2];
	InRangeNeon(const uint8_t *l, const uint8_t *s) {
		for (int h = 0; h < 2; ++h) {
			lo[h] = vld1q_u8(l + 16 * h);
			span[h] = vld1q_u8(s + 16 * h);
		}
	}
	// Bit j of the result: lo <= p[j] <= lo + span, as (p[j] - lo) mod 256 <= span. The
	// 0xFF/0x00 lanes become bits by weighting lane j with 1 << (j & 7) and folding the
	// halves' lanes with three pairwise adds (the weights are distinct bits).
	uint32_t half(const uint8_t *p, int h) const {
		static const uint8_t kWeights[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
		const uint8x16_t in = vcleq_u8(vsubq_u8(vld1q_u8(p), lo[h]), span[h]);
		const uint8x16_t bits = vandq_u8(in, vld1q_u8(kWeights));
		uint8x8_t s = vpadd_u8(vget_low_u8(bits), vget_high_u8(bits));
		s = vpadd_u8(s, s);
		s = vpadd_u8(s, s);
		return static_cast<uint32_t>(vget_lane_u8(s, 0)) | static_cast<uint32_t>(vget_lane_u8(s, 1)) << 8;
	}
	uint32_t operator()(const uint8_t *p) const { return half(p, 0) | half(p + 16, 1) << 16; }
};

} // namespace

int32_t candidatePairsNeon(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			   const ChromaClassMap &map, uint16_t *out) {
	if (!map.hasFreeBox)
		return candidatePairsPortable(u, v, step, n, map, out);
	return detail::scanCandidates<InRangeNeon>(u, v, step, n, map, out);
}

} // namespace mocapi::dsp
