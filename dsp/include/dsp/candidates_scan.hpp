#pragma once
// The driver the vector twins of candidatePairsPortable share (candidates.hpp). Each twin
// supplies InRange, built from two 32-byte patterns lo[] and span[], whose operator()(p)
// returns a 32-bit mask: bit j set iff lo[j] <= p[j] <= lo[j] + span[j] (j < 32). The
// map's patterns put its free box (classify.hpp) under the chroma bytes of each layout, so
// whole blocks of pairs inside it are skipped; every other pair gets the bitmap test, and
// the output is the portable kernel's by construction. Only included by *_sse41.cpp and
// *_avx2.cpp; no intrinsics here.
// Scaling and overflow: bit operations on 32-bit masks; indices < n <= 65535.
#include <bit>
#include <cstdint>

#include "dsp/candidates.hpp"

namespace mocapi::dsp::detail {

// Appends pairs i0 + j for the set bits b of `check` (j = b / kBitsPerPair) that pass
// the bitmap test.
template <int32_t kBitsPerPair>
inline int32_t appendChecked(uint32_t check, int32_t i0, const uint8_t *u, const uint8_t *v, int32_t step,
			     const ChromaClassMap &map, uint16_t *out, int32_t k) {
	while (check != 0) {
		const int32_t j = std::countr_zero(check) / kBitsPerPair;
		check &= check - 1;
		const int32_t i = i0 + j;
		out[k] = static_cast<uint16_t>(i);
		k += isCandidate(map, u[int64_t{i} * step], v[int64_t{i} * step]) ? 1 : 0;
	}
	return k;
}

template <typename InRange>
int32_t scanCandidates(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n, const ChromaClassMap &map,
		       uint16_t *out) {
	int32_t i = 0, k = 0;
	using M = ChromaClassMap;
	if (step == 4 && v == u + 2) {
		// Packed 4:2:2 from u: u of pair j at byte 4j, v at 4j + 2. 32 bytes cover pairs
		// i..i+7 and end at u + 4i + 31 <= u + 4(n - 1) + 2 while i + 9 <= n.
		const InRange in(map.freeLo[M::kFreeYuv4], map.freeSpan[M::kFreeYuv4]);
		for (; i + 9 <= n; i += 8) {
			const uint32_t m = in(u + int64_t{4} * i);
			const uint32_t check = ~(m & (m >> 2)) & 0x11111111u;
			k = appendChecked<4>(check, i, u, v, 4, map, out, k);
		}
	} else if (step == 2 && (v == u + 1 || u == v + 1)) {
		// Semi-planar: the pair's two bytes are 2j and 2j + 1 from the lower pointer.
		const uint8_t *base = u < v ? u : v;
		const int q = u < v ? M::kFreeUv2 : M::kFreeVu2;
		const InRange in(map.freeLo[q], map.freeSpan[q]);
		for (; i + 16 <= n; i += 16) {
			const uint32_t m = in(base + int64_t{2} * i);
			const uint32_t check = ~(m & (m >> 1)) & 0x55555555u;
			k = appendChecked<2>(check, i, u, v, 2, map, out, k);
		}
	} else if (step == 1) {
		const InRange inU(map.freeLo[M::kFreeU1], map.freeSpan[M::kFreeU1]);
		const InRange inV(map.freeLo[M::kFreeV1], map.freeSpan[M::kFreeV1]);
		for (; i + 32 <= n; i += 32) {
			const uint32_t check = ~(inU(u + i) & inV(v + i));
			k = appendChecked<1>(check, i, u, v, 1, map, out, k);
		}
	}
	for (; i < n; ++i) {
		out[k] = static_cast<uint16_t>(i);
		k += isCandidate(map, u[int64_t{i} * step], v[int64_t{i} * step]) ? 1 : 0;
	}
	return k;
}

} // namespace mocapi::dsp::detail
