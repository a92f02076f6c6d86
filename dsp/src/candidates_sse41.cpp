// First pass of classifyRowsFast, SSE4.1 twin of candidates.cpp (candidates.hpp): the
// grey-square test on 16 bytes per instruction.
#include <smmintrin.h>

#include "dsp/candidates_scan.hpp"

namespace mocapi::dsp {

namespace {

struct GreyMaskSse41 {
	__m128i radius;
	// |b - 128| as an unsigned byte is abs((b ^ 0x80) as int8), except b = 0 where abs
	// gives 0x80 = 128, which is right too; in the square iff max(|b - 128|, r) == r.
	uint32_t half(const uint8_t *p) const {
		const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i *>(p));
		const __m128i a = _mm_abs_epi8(_mm_xor_si128(x, _mm_set1_epi8(static_cast<char>(0x80))));
		return static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(a, radius), radius)));
	}
	uint32_t operator()(const uint8_t *p) const { return half(p) | half(p + 16) << 16; }
};

} // namespace

int32_t candidatePairsSse41(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			    const ChromaClassMap &map, uint16_t *out) {
	if (map.greyRadius < 0)
		return candidatePairsPortable(u, v, step, n, map, out);
	const GreyMaskSse41 grey{_mm_set1_epi8(static_cast<char>(map.greyRadius))};
	return detail::scanCandidates(u, v, step, n, map, out, grey);
}

} // namespace mocapi::dsp
