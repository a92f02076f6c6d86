// First pass of classifyRowsFast, NEON twin of candidates.cpp (candidates.hpp): the
// grey-square test on 16 bytes per instruction (AArch64 and 32-bit ARM NEON alike).
#include <arm_neon.h>

#include "dsp/candidates_scan.hpp"

namespace mocapi::dsp {

namespace {

struct GreyMaskNeon {
	uint8x16_t radius;
	// Bit j of the result: byte j of the 16 in the square. |b - 128| by an absolute
	// difference, compared unsigned; the 0xFF/0x00 lanes become bits by weighting each
	// lane with 1 << (j & 7) and adding the halves' lanes pairwise.
	uint32_t half(const uint8_t *p) const {
		static const uint8_t kWeights[16] = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
		const uint8x16_t x = vld1q_u8(p);
		const uint8x16_t in = vcleq_u8(vabdq_u8(x, vdupq_n_u8(128)), radius);
		const uint8x16_t bits = vandq_u8(in, vld1q_u8(kWeights));
		// Three pairwise adds fold 8 lanes of distinct bits into one byte per half.
		uint8x8_t s = vpadd_u8(vget_low_u8(bits), vget_high_u8(bits));
		s = vpadd_u8(s, s);
		s = vpadd_u8(s, s);
		return static_cast<uint32_t>(vget_lane_u8(s, 0)) | static_cast<uint32_t>(vget_lane_u8(s, 1)) << 8;
	}
	uint32_t operator()(const uint8_t *p) const { return half(p) | half(p + 16) << 16; }
};

} // namespace

int32_t candidatePairsNeon(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			   const ChromaClassMap &map, uint16_t *out) {
	if (map.greyRadius < 0)
		return candidatePairsPortable(u, v, step, n, map, out);
	const GreyMaskNeon grey{vdupq_n_u8(static_cast<uint8_t>(map.greyRadius))};
	return detail::scanCandidates(u, v, step, n, map, out, grey);
}

} // namespace mocapi::dsp
