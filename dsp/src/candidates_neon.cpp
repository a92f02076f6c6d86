// First pass of classifyRowsFast, NEON twin of candidates.cpp (candidates.hpp), AArch64
// and 32-bit ARM NEON alike. Sixteen pairs a block, their chroma deinterleaved by one
// structure load (vld4 packed, vld2 semi-planar, two vld1 planar). A block is skipped when
// every pair in it is either
//   - in the map's free box (classify.hpp; two byte-range tests), or
//   - in a chroma cell that holds no candidate: on AArch64 the 8 x 8 cells of map.fine
//     (128 bytes: byte (v >> 3) * 4 + (u >> 6), bit (u >> 3) & 7, two 64-byte table
//     lookups, TBL then TBX), on 32-bit ARM the 16 x 16 cells of map.coarse (16 rows
//     (v >> 4) of 16 bits (u >> 4), 32 bytes, so byte 2 (v >> 4) + (u >> 7), bit (u >> 4) & 7,
//     little-endian: one VTBL lookup per half), and one bit test for sixteen pairs;
// neither holds a candidate. Every other block gets the bitmap test for all its pairs: NEON
// has no gather, so each pair's bitmap byte is loaded into a vector lane (appendBlock), and
// one bit test covers the sixteen. Candidates are appended in ascending order, so the list
// is the portable one. A grey wall is skipped by the free box; a colourful backdrop costs
// about three instructions a pair plus the block's vector work.
// Reads: each block's structure load covers its pairs' chroma and the bytes between them
// (packed: up to the next pair's lower chroma byte, so that loop stops one pair early);
// nothing past u + step (n - 1) and v + step (n - 1). The pairs after the last whole block
// are one more block of the last sixteen pairs (packed: loaded from one byte earlier),
// counting only the lanes not yet covered; with fewer than sixteen pairs (seventeen
// packed) they are scalar.
// Scaling and overflow: byte compares, shifts and table indices < 32; lane masks of 64 bits.
#include <arm_neon.h>

#include <bit>

#include "dsp/candidates.hpp"

namespace mocapi::dsp {

namespace {

// The per-map constants of a scan.
struct Prefilter {
	uint8x16_t uLo, uSpan, vLo, vSpan;  // the free box: lo <= b <= lo + span
	uint8x16_t freeOn;                   // 0xFF when the map has a free box, else 0 (none skips)
#if defined(__aarch64__)
	uint8x16x4_t fine0, fine1;           // map.fine, bytes 0..63 and 64..127
#else
	uint8x16x2_t coarse;                 // map.coarse as 32 bytes
#endif
};

Prefilter makePrefilter(const ChromaClassMap &map) {
	Prefilter p;
	p.uLo = vdupq_n_u8(map.freeULo);
	p.uSpan = vdupq_n_u8(static_cast<uint8_t>(map.freeUHi - map.freeULo));
	p.vLo = vdupq_n_u8(map.freeVLo);
	p.vSpan = vdupq_n_u8(static_cast<uint8_t>(map.freeVHi - map.freeVLo));
	p.freeOn = vdupq_n_u8(map.hasFreeBox ? 0xFF : 0);
#if defined(__aarch64__)
	p.fine0 = vld1q_u8_x4(map.fine);
	p.fine1 = vld1q_u8_x4(map.fine + 64);
#else
	uint8_t bytes[32];
	for (int r = 0; r < 16; ++r) {
		bytes[2 * r] = static_cast<uint8_t>(map.coarse[r] & 0xFF);
		bytes[2 * r + 1] = static_cast<uint8_t>(map.coarse[r] >> 8);
	}
	p.coarse.val[0] = vld1q_u8(bytes);
	p.coarse.val[1] = vld1q_u8(bytes + 16);
#endif
	return p;
}

#if !defined(__aarch64__)
// 32-byte table lookup, indices < 32.
inline uint8x16_t lookup32(const uint8x16x2_t &t, uint8x16_t idx) {
	const uint8x8x4_t t4 = {{vget_low_u8(t.val[0]), vget_high_u8(t.val[0]), vget_low_u8(t.val[1]),
				 vget_high_u8(t.val[1])}};
	return vcombine_u8(vtbl4_u8(t4, vget_low_u8(idx)), vtbl4_u8(t4, vget_high_u8(idx)));
}
#endif

// Four bits per lane (lane j at bits 4j..4j+3), set where the pair may be a candidate:
// outside the free box and in a marked cell.
[[gnu::always_inline]] inline uint64_t mayHoldCandidate(const Prefilter &p, uint8x16_t u, uint8x16_t v) {
	const uint8x16_t inU = vcleq_u8(vsubq_u8(u, p.uLo), p.uSpan);
	const uint8x16_t inV = vcleq_u8(vsubq_u8(v, p.vLo), p.vSpan);
	const uint8x16_t isFree = vandq_u8(vandq_u8(inU, inV), p.freeOn);
#if defined(__aarch64__)
	// The 8 x 8 cells: byte (v >> 3) * 4 + (u >> 6) of map.fine, by two 64-byte lookups (TBL
	// gives 0 for an index past its table, TBX keeps the lane), bit (u >> 3) & 7.
	const uint8x16_t idx = vsliq_n_u8(vshrq_n_u8(u, 6), vshrq_n_u8(v, 3), 2);
	const uint8x16_t cell = vqtbx4q_u8(vqtbl4q_u8(p.fine0, idx), p.fine1, vsubq_u8(idx, vdupq_n_u8(64)));
	const uint8x16_t bit = vshlq_u8(vdupq_n_u8(1), vreinterpretq_s8_u8(vandq_u8(vshrq_n_u8(u, 3), vdupq_n_u8(7))));
#else
	const uint8x16_t idx = vsriq_n_u8(vshrq_n_u8(v, 3), u, 7);  // bits 4..1 = v >> 4, bit 0 = u >> 7
	const uint8x16_t cell = lookup32(p.coarse, idx);
	const uint8x16_t bit = vshlq_u8(vdupq_n_u8(1), vreinterpretq_s8_u8(vandq_u8(vshrq_n_u8(u, 4), vdupq_n_u8(7))));
#endif
	const uint8x16_t need = vbicq_u8(vtstq_u8(cell, bit), isFree);
	return vget_lane_u64(vreinterpret_u64_u8(vshrn_n_u16(vreinterpretq_u16_u8(need), 4)), 0);
}

// The exact bitmap test of the sixteen pairs of a block, appending the candidates i0 + j
// among the lanes keep has (four bits a lane, as mayHoldCandidate).
// Bit u << 8 | v of the bitmap is bit v & 7 of its byte u << 5 | v >> 3 (little-endian
// words): the byte indices are stored as 16-bit words by one interleaving store (low byte
// v >> 3 | u << 5, high byte u >> 3), each byte is loaded into its lane (a load and a lane
// insert per pair: NEON has no gather), and one vector bit test finds the candidates.
[[gnu::always_inline]] inline int32_t appendBlock(uint8x16_t u, uint8x16_t v, int32_t i0, const ChromaClassMap &map, uint16_t *out,
			   int32_t k, uint64_t keep) {
	uint32_t idx[8];  // two 16-bit indices each (little-endian: lane 2m low, 2m + 1 high)
	vst2q_u8(reinterpret_cast<uint8_t *>(idx), (uint8x16x2_t{{vsliq_n_u8(vshrq_n_u8(v, 3), u, 5), vshrq_n_u8(u, 3)}}));
	const uint8_t *bytes = reinterpret_cast<const uint8_t *>(map.candidate);
	uint8x16_t g = vdupq_n_u8(0);
	g = vld1q_lane_u8(bytes + (idx[0] & 0xFFFF), g, 0);
	g = vld1q_lane_u8(bytes + (idx[0] >> 16), g, 1);
	g = vld1q_lane_u8(bytes + (idx[1] & 0xFFFF), g, 2);
	g = vld1q_lane_u8(bytes + (idx[1] >> 16), g, 3);
	g = vld1q_lane_u8(bytes + (idx[2] & 0xFFFF), g, 4);
	g = vld1q_lane_u8(bytes + (idx[2] >> 16), g, 5);
	g = vld1q_lane_u8(bytes + (idx[3] & 0xFFFF), g, 6);
	g = vld1q_lane_u8(bytes + (idx[3] >> 16), g, 7);
	g = vld1q_lane_u8(bytes + (idx[4] & 0xFFFF), g, 8);
	g = vld1q_lane_u8(bytes + (idx[4] >> 16), g, 9);
	g = vld1q_lane_u8(bytes + (idx[5] & 0xFFFF), g, 10);
	g = vld1q_lane_u8(bytes + (idx[5] >> 16), g, 11);
	g = vld1q_lane_u8(bytes + (idx[6] & 0xFFFF), g, 12);
	g = vld1q_lane_u8(bytes + (idx[6] >> 16), g, 13);
	g = vld1q_lane_u8(bytes + (idx[7] & 0xFFFF), g, 14);
	g = vld1q_lane_u8(bytes + (idx[7] >> 16), g, 15);
	const uint8x16_t bit = vshlq_u8(vdupq_n_u8(1), vreinterpretq_s8_u8(vandq_u8(v, vdupq_n_u8(7))));
	const uint8x16_t hit = vtstq_u8(g, bit);
	uint64_t lanes = vget_lane_u64(vreinterpret_u64_u8(vshrn_n_u16(vreinterpretq_u16_u8(hit), 4)), 0);
	lanes &= keep & 0x1111111111111111u;  // 4 bits per lane: keep one
	while (lanes != 0) {
		out[k++] = static_cast<uint16_t>(i0 + std::countr_zero(lanes) / 4);
		lanes &= lanes - 1;
	}
	return k;
}

// One block of sixteen pairs whose chroma is u[], v[]; only the lanes keep has count.
[[gnu::always_inline]] inline int32_t block(const Prefilter &p, uint8x16_t u, uint8x16_t v, int32_t i0, const ChromaClassMap &map,
		     uint16_t *out, int32_t k, uint64_t keep = ~uint64_t{0}) {
	return (mayHoldCandidate(p, u, v) & keep) != 0 ? appendBlock(u, v, i0, map, out, k, keep) : k;
}

// The lanes of a last block of pairs n - 16 .. n - 1 that the blocks before it (up to
// pair i, n - 16 <= i) did not cover.
inline uint64_t tailLanes(int32_t i, int32_t n) { return ~uint64_t{0} << (4 * (i - (n - 16))); }

} // namespace

int32_t candidatePairsNeon(const uint8_t *u, const uint8_t *v, int32_t step, int32_t n,
			   const ChromaClassMap &map, uint16_t *out) {
	const Prefilter p = makePrefilter(map);
	int32_t i = 0, k = 0;
	if (step == 4 && (v == u + 2 || u == v + 2)) {
		// Packed 4:2:2 from the lower chroma byte b: 64 bytes b + 4i .. b + 4i + 63 hold
		// pairs i..i+15, chroma in structure lanes 0 and 2; the last byte, b + 4 (i + 16) - 1,
		// lies before pair i + 16's lower byte, inside the row while i + 17 <= n.
		const bool uFirst = v == u + 2;
		const uint8_t *b = uFirst ? u : v;
		for (; i + 17 <= n; i += 16) {
			const uint8x16x4_t q = vld4q_u8(b + int64_t{4} * i);
			k = uFirst ? block(p, q.val[0], q.val[2], i, map, out, k) : block(p, q.val[2], q.val[0], i, map, out, k);
		}
		if (i < n && n >= 17) {
			// The last sixteen pairs, loaded from one byte before pair n - 16's lower byte so
			// that the 64 bytes end at pair n - 1's higher byte (chroma in lanes 1 and 3).
			const int32_t j = n - 16;
			const uint8x16x4_t q = vld4q_u8(b + int64_t{4} * j - 1);
			const uint64_t keep = tailLanes(i, n);
			k = uFirst ? block(p, q.val[1], q.val[3], j, map, out, k, keep)
				   : block(p, q.val[3], q.val[1], j, map, out, k, keep);
			i = n;
		}
	} else if (step == 2 && (v == u + 1 || u == v + 1)) {
		// Semi-planar from the lower byte b: 32 bytes b + 2i .. b + 2i + 31 hold pairs
		// i..i+15 and end at the higher byte of pair i + 15, inside the row while i + 16 <= n.
		const bool uFirst = v == u + 1;
		const uint8_t *b = uFirst ? u : v;
		for (; i + 16 <= n; i += 16) {
			const uint8x16x2_t q = vld2q_u8(b + int64_t{2} * i);
			k = uFirst ? block(p, q.val[0], q.val[1], i, map, out, k) : block(p, q.val[1], q.val[0], i, map, out, k);
		}
		if (i < n && n >= 16) {
			const int32_t j = n - 16;  // the last sixteen pairs, overlapping the blocks done
			const uint8x16x2_t q = vld2q_u8(b + int64_t{2} * j);
			const uint64_t keep = tailLanes(i, n);
			k = uFirst ? block(p, q.val[0], q.val[1], j, map, out, k, keep)
				   : block(p, q.val[1], q.val[0], j, map, out, k, keep);
			i = n;
		}
	} else if (step == 1) {
		for (; i + 16 <= n; i += 16)
			k = block(p, vld1q_u8(u + i), vld1q_u8(v + i), i, map, out, k);
		if (i < n && n >= 16) {
			const int32_t j = n - 16;
			k = block(p, vld1q_u8(u + j), vld1q_u8(v + j), j, map, out, k, tailLanes(i, n));
			i = n;
		}
	}
	for (; i < n; ++i) {
		out[k] = static_cast<uint16_t>(i);
		k += isCandidate(map, u[int64_t{i} * step], v[int64_t{i} * step]) ? 1 : 0;
	}
	return k;
}

} // namespace mocapi::dsp
