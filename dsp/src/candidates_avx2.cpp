// First pass of classifyRowsFast, AVX2 twin of candidates.cpp (candidates.hpp): the
// grey-square test on 32 bytes per instruction.
#include <immintrin.h>

#include "dsp/candidates_scan.hpp"

namespace mocapi::dsp {

namespace {

struct GreyMaskAvx2 {
	__m256i radius;
	// As the SSE4.1 twin: |b - 128| = abs((b ^ 0x80) as int8) read unsigned.
	uint32_t operator()(const uint8_t *p) const {
		const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(p));
		const __m256i a = _mm256_abs_epi8(_mm256_xor_si256(x, _mm256_set1_epi8(static_cast<char>(0x80))));
		return static_cast<uint32_t>(
		    _mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(a, radius), radius)));
	}
};

} // namespace

int32_t candidatePairsAvx2(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			   const ChromaClassMap &map, uint16_t *out) {
	if (map.greyRadius < 0)
		return candidatePairsPortable(u, v, step, n, map, out);
	const GreyMaskAvx2 grey{_mm256_set1_epi8(static_cast<char>(map.greyRadius))};
	return detail::scanCandidates(u, v, step, n, map, out, grey);
}

} // namespace mocapi::dsp
