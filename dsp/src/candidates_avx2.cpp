// First pass of classifyRowsFast, AVX2 twin of candidates.cpp (candidates.hpp): the
// free-box test on 32 bytes per instruction.
#include <immintrin.h>

#include "dsp/candidates_scan.hpp"

namespace mocapi::dsp {

namespace {

struct InRangeAvx2 {
	__m256i lo, span;
	InRangeAvx2(const uint8_t *l, const uint8_t *s)
	    : lo(_mm256_loadu_si256(reinterpret_cast<const __m256i *>(l))),
	      span(_mm256_loadu_si256(reinterpret_cast<const __m256i *>(s))) {}
	// lo <= x <= lo + span  iff  max((x - lo) mod 256, span) == span.
	uint32_t operator()(const uint8_t *p) const {
		const __m256i d = _mm256_sub_epi8(_mm256_loadu_si256(reinterpret_cast<const __m256i *>(p)), lo);
		return static_cast<uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(d, span), span)));
	}
};

} // namespace

int32_t candidatePairsAvx2(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			   const ChromaClassMap &map, uint16_t *out) {
	if (!map.hasFreeBox)
		return candidatePairsPortable(u, v, step, n, map, out);
	return detail::scanCandidates<InRangeAvx2>(u, v, step, n, map, out);
}

} // namespace mocapi::dsp
