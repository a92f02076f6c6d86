// First pass of classifyRowsFast, SSE4.1 twin of candidates.cpp (candidates.hpp): the
// free-box test on 16 bytes per instruction.
#include <smmintrin.h>

#include "dsp/candidates_scan.hpp"

namespace mocapi::dsp {

namespace {

struct InRangeSse41 {
	__m128i lo[2], span[2];
	InRangeSse41(const uint8_t *l, const uint8_t *s) {
		for (int h = 0; h < 2; ++h) {
			lo[h] = _mm_loadu_si128(reinterpret_cast<const __m128i *>(l + 16 * h));
			span[h] = _mm_loadu_si128(reinterpret_cast<const __m128i *>(s + 16 * h));
		}
	}
	// lo <= x <= lo + span  iff  (x - lo) mod 256 <= span, i.e. max(x - lo, span) == span.
	uint32_t half(const uint8_t *p, int h) const {
		const __m128i d = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i *>(p)), lo[h]);
		return static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(d, span[h]), span[h])));
	}
	uint32_t operator()(const uint8_t *p) const { return half(p, 0) | half(p + 16, 1) << 16; }
};

} // namespace

int32_t candidatePairsSse41(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			    const ChromaClassMap &map, uint16_t *out) {
	if (!map.hasFreeBox)
		return candidatePairsPortable(u, v, step, n, map, out);
	return detail::scanCandidates<InRangeSse41>(u, v, step, n, map, out);
}

} // namespace mocapi::dsp
