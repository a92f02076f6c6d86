#pragma once
// The first pass of classifyRowsFast (classify.hpp): which chroma pairs of a row can be
// in a colour class at all. Pair i (0 <= i < n) has its chroma at u[i * step] and
// v[i * step], step 1 (planar), 2 (semi-planar) or 4 (packed 4:2:2); it is a candidate
// iff bit (u << 8 | v) of map.candidate is set. Each kernel writes the indices of the
// candidates, ascending, to out[] (n entries of room) and returns how many there are.
//
// Twins (same output for the same input; tests/dsp/test_candidates.cpp):
//   candidatePairsPortable  one bitmap test per pair (candidates.cpp)
//   candidatePairsSse41     16- or 32-byte vectors: pairs whose (u, v) lies in the map's
//   candidatePairsAvx2      free box (classify.hpp: a box around grey that holds no
//                           candidate) are skipped without a look-up, the rest get the
//                           bitmap test (candidates_sse41.cpp, _avx2.cpp); the AVX2 twin
//                           reads packed 4:2:2 eight pairs a step through the 8 x 8 chroma
//                           cells (four vpermd over the 128-byte cell map, no gather),
//                           whatever the backdrop, and gives the bitmap test only to pairs
//                           in a cell that holds a candidate
//   candidatePairsNeon      blocks of sixteen pairs: skipped when each pair is in the free
//                           box or in a coarse cell without candidates (a table lookup),
//                           else one bitmap byte per pair loaded into a vector lane and one
//                           bit test for the sixteen (candidates_neon.cpp)
// The vector kernels read only bytes the portable one reads, or bytes between two of
// them (never past u + step * (n - 1) and v + step * (n - 1)).
// Scaling and overflow: byte compares and bit tests only; n <= 65535.
#include <cstdint>

#include "dsp/classify.hpp"

namespace mocapi::dsp {

[[nodiscard]] int32_t candidatePairsPortable(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
					     const ChromaClassMap &map, uint16_t *out);
[[nodiscard]] int32_t candidatePairsSse41(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
					  const ChromaClassMap &map, uint16_t *out);
[[nodiscard]] int32_t candidatePairsAvx2(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
					 const ChromaClassMap &map, uint16_t *out);
[[nodiscard]] int32_t candidatePairsNeon(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
					 const ChromaClassMap &map, uint16_t *out);

// The bitmap test all kernels share.
[[nodiscard]] inline bool isCandidate(const ChromaClassMap &map, uint32_t u, uint32_t v) {
	const uint32_t key = u << 8 | v;
	return (map.candidate[key >> 6] >> (key & 63)) & 1u;
}

} // namespace mocapi::dsp
