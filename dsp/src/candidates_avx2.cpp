// First pass of classifyRowsFast, AVX2 twin of candidates.cpp (candidates.hpp). Packed
// 4:2:2 (YUYV, UYVY): eight pairs a step through the 8 x 8 chroma cells (no free box needed,
// so a colourful backdrop costs about what a grey wall does), the bitmap test only in cells
// that hold a candidate. Other layouts: the free-box test on 32 bytes per instruction.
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

// For each 8-bit mask m, the positions of its set bits, ascending, in its first popcount(m)
// 16-bit lanes (the rest zero): a block's candidates are written with one store.
struct SetBitLanes {
	alignas(16) uint16_t lane[256][8] = {};
	constexpr SetBitLanes() {
		for (int m = 0; m < 256; ++m) {
			int k = 0;
			for (int b = 0; b < 8; ++b)
				if ((m >> b) & 1)
					lane[m][k++] = static_cast<uint16_t>(b);
		}
	}
};
constexpr SetBitLanes kSetBitLanes{};

// Packed 4:2:2 from u: pair j's u at byte 4j, v at 4j + 2, so the 32-bit lane j of 32 bytes
// holds u in its low byte and v in its third. Eight pairs a step. First the 8 x 8 chroma
// cells: map.fine read as 32 little-endian words is, per v >> 3, a word whose bit u >> 3 says
// the cell holds a candidate (classify.hpp), so four vpermd over those words, picked by bits
// 3 and 4 of v >> 3, give each lane its word, and a variable shift tests its bit. A step with
// no pair in such a cell (most of a grey wall's, most of a colourful photo's) is done; the
// others get the exact test, key = u << 8 | v into the bitmap read as 32-bit words (x86 is
// little-endian: bit k of the map is bit k & 31 of word k >> 5), one gather for the eight.
// The candidates are stored as one vector of indices (kSetBitLanes) plus i, advancing k by
// their count; that store writes out[k .. k + 7], within out[0 .. i + 7] (k <= i). 32 bytes
// cover pairs i..i+7 and end at u + 4i + 31 <= u + 4(n - 1) + 2 while i + 9 <= n.
// Scaling and overflow: cell indices < 32, keys < 2^16, word indices < 2^11, shifts < 32,
// indices i + 7 < n <= 65535.
int32_t packedPairsCells(const uint8_t *u, const uint8_t *v, int32_t n, const ChromaClassMap &map, uint16_t *out) {
	static_assert(sizeof(map.fine) == 128);
	const __m256i t0 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(map.fine));
	const __m256i t1 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(map.fine + 32));
	const __m256i t2 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(map.fine + 64));
	const __m256i t3 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(map.fine + 96));
	const int *words = reinterpret_cast<const int *>(map.candidate);
	const __m256i low5 = _mm256_set1_epi32(31);
	const __m256i lowByte = _mm256_set1_epi32(0xFF);
	auto inCell = [&](__m256i d) {
		const __m256i cv = _mm256_srli_epi32(d, 19);  // v >> 3 in bits 0..4 (vpermd reads 0..2)
		const __m256 hi3 = _mm256_castsi256_ps(_mm256_slli_epi32(cv, 28));  // sign: bit 3
		const __m256 hi4 = _mm256_castsi256_ps(_mm256_slli_epi32(cv, 27));  // sign: bit 4
		const __m256 w01 = _mm256_blendv_ps(_mm256_castsi256_ps(_mm256_permutevar8x32_epi32(t0, cv)),
						    _mm256_castsi256_ps(_mm256_permutevar8x32_epi32(t1, cv)), hi3);
		const __m256 w23 = _mm256_blendv_ps(_mm256_castsi256_ps(_mm256_permutevar8x32_epi32(t2, cv)),
						    _mm256_castsi256_ps(_mm256_permutevar8x32_epi32(t3, cv)), hi3);
		const __m256i w = _mm256_castps_si256(_mm256_blendv_ps(w01, w23, hi4));
		const __m256i cu = _mm256_and_si256(_mm256_srli_epi32(d, 3), low5);  // u >> 3
		return _mm256_slli_epi32(_mm256_srlv_epi32(w, cu), 31);
	};
	int32_t k = 0;
	auto exact = [&](__m256i d, int32_t i) {
		const __m256i key = _mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(d, lowByte), 8),
						    _mm256_and_si256(_mm256_srli_epi32(d, 16), lowByte));
		const __m256i bw = _mm256_i32gather_epi32(words, _mm256_srli_epi32(key, 5), 4);
		const __m256i bit = _mm256_slli_epi32(_mm256_srlv_epi32(bw, _mm256_and_si256(key, low5)), 31);
		const uint32_t m = static_cast<uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(bit)));
		const __m128i idx = _mm_add_epi16(_mm_load_si128(reinterpret_cast<const __m128i *>(kSetBitLanes.lane[m])),
						  _mm_set1_epi16(static_cast<int16_t>(i)));
		_mm_storeu_si128(reinterpret_cast<__m128i *>(out + k), idx);
		k += std::popcount(m);
	};
	int32_t i = 0;
	for (; i + 17 <= n; i += 16) {
		const __m256i d0 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(u + int64_t{4} * i));
		const __m256i d1 = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(u + int64_t{4} * i + 32));
		const __m256i c0 = inCell(d0), c1 = inCell(d1);
		const __m256i any = _mm256_or_si256(c0, c1);
		if (_mm256_testz_si256(any, any))
			continue;
		exact(d0, i);
		exact(d1, i + 8);
	}
	for (; i + 9 <= n; i += 8) {
		const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i *>(u + int64_t{4} * i));
		const __m256i c = inCell(d);
		if (!_mm256_testz_si256(c, c))
			exact(d, i);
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
		return packedPairsCells(u, v, n, map, out);
	if (!map.hasFreeBox)
		return candidatePairsPortable(u, v, step, n, map, out);
	return detail::scanCandidates<InRangeAvx2>(u, v, step, n, map, out);
}

} // namespace mocapi::dsp
