// First pass of classifyRowsFast, AVX2 twin of candidates.cpp (candidates.hpp). Packed
// 4:2:2 (YUYV, UYVY): the candidate bitmap itself, eight pairs per gather (no free box
// needed, so a colourful backdrop costs what a grey wall does). Other layouts: the free-box
// test on 32 bytes per instruction.
#include <immintrin.h>

#include <bit>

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

// Packed 4:2:2 from u: pair j's u at byte 4j, v at 4j + 2, so the 32-bit lane j of 32 bytes
// holds u in its low byte and v in its third; key = u << 8 | v indexes the bitmap, read as
// 32-bit words (x86 is little-endian: bit k of the map is bit k & 31 of word k >> 5). 32
// bytes cover pairs i..i+7 and end at u + 4i + 31 <= u + 4(n - 1) + 2 while i + 9 <= n.
// Scaling and overflow: keys < 2^16, word indices < 2^11, shifts < 32.
int32_t packedPairsGather(const uint8_t *u, const uint8_t *v, int32_t n, const ChromaClassMap &map, uint16_t *out) {
	const int *words = reinterpret_cast<const int *>(map.candidate);
	const __m256i lowByte = _mm256_set1_epi32(0xFF);
	const __m256i low5 = _mm256_set1_epi32(31);
	int32_t i = 0, k = 0;
	for (; i + 9 <= n; i += 8) {
		const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(u + int64_t{4} * i));
		const __m256i uu = _mm256_slli_epi32(_mm256_and_si256(d, lowByte), 8);
		const __m256i vv = _mm256_and_si256(_mm256_srli_epi32(d, 16), lowByte);
		const __m256i key = _mm256_or_si256(uu, vv);
		const __m256i w = _mm256_i32gather_epi32(words, _mm256_srli_epi32(key, 5), 4);
		const __m256i bit = _mm256_slli_epi32(_mm256_srlv_epi32(w, _mm256_and_si256(key, low5)), 31);
		uint32_t m = static_cast<uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(bit)));
		while (m != 0) {
			out[k++] = static_cast<uint16_t>(i + std::countr_zero(m));
			m &= m - 1;
		}
	}
	for (; i < n; ++i) {
		out[k] = static_cast<uint16_t>(i);
		k += isCandidate(map, u[int64_t{4} * i], v[int64_t{4} * i]) ? 1 : 0;
	}
	return k;
}

} // namespace

int32_t candidatePairsAvx2(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			   const ChromaClassMap &map, uint16_t *out) {
	if (step == 4 && v == u + 2)
		return packedPairsGather(u, v, n, map, out);
	if (!map.hasFreeBox)
		return candidatePairsPortable(u, v, step, n, map, out);
	return detail::scanCandidates<InRangeAvx2>(u, v, step, n, map, out);
}

} // namespace mocapi::dsp
