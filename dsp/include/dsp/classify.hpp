#pragma once
// Colour classification: every pixel is converted to HSV (hsv.hpp), tested against
// up to kClassTableCapacity (= kMaxClasses) HSV boxes and, if a background model is
// given, dropped when it matches the background (background.hpp). The result is
// one bit plane per class.
//
// Classes may overlap: a pixel inside two boxes is set in both planes.
//
// Human units (ColourBoxDeg): hue in integer degrees 0..360, both ends inclusive;
// hueLoDeg > hueHiDeg wraps through red (350..10 = 350..360 and 0..10); 0..360 is
// every hue. Saturation and value in percent 0..100, inclusive, lo <= hi.
// makeClassTable() converts once to the internal scale (ClassTableQ):
//   hueLo = round(hueLoDeg * 1536 / 360) (a lower bound of 360 means 0),
//   hueHi likewise (an upper bound of 360 means 1535),
//   sat/val = round(pct * 255 / 100).
// Grey pixels have hue 0 (red); give a class satLoPct > 0 to keep greys out.
//
// Speed of the portable kernel (GCC 12 -O2, one x86-64 core of a shared, loaded
// machine, 640x480 NV12, 3 classes; callgrind instruction counts are load-free):
//   worst case, random colours:  ~99 instructions/pixel, ~6-9 ns/pixel;
//                                +40 instructions/pixel with background drop;
//   scene-like frame (grey wall, skin, small markers) with buildChromaReject:
//                                ~0.9 ns/pixel, ~1.4 ns/pixel with background;
//   classifyRowsReference:       ~237 instructions/pixel, ~25 ns/pixel.
// The per-pixel work is branch-free (random data costs the same as real data)
// except the per-pair reject test and a per-64-pixel skip of empty chunks.
#include <cstdint>

#include "dsp/background.hpp"
#include "dsp/bitplane.hpp"
#include "dsp/blob.hpp"
#include "dsp/hsv.hpp"
#include "dsp/image.hpp"
#include "dsp/status.hpp"

namespace mocapi::dsp {

// Capacity of a class table: one entry per detector class (kMaxClasses, blob.hpp).
inline constexpr int kClassTableCapacity = kMaxClasses;

struct ColourBoxDeg {
	int hueLoDeg = 0, hueHiDeg = 360;
	int satLoPct = 0, satHiPct = 100;
	int valLoPct = 0, valHiPct = 100;
};

// One box in the internal HSV scale, every bound inclusive. hueLo > hueHi wraps.
struct HsvBoxQ {
	uint16_t hueLo = 0, hueHi = kHueSteps - 1;
	uint8_t satLo = 0, satHi = 255;
	uint8_t valLo = 0, valHi = 255;
};

// The converted table. The three masks are derived from box[] by makeClassTable:
// bit c of hueMask[h] & satMask[s] & valMask[v] is set iff (h, s, v) is in box[c];
// bits >= count are zero. Optional chroma reject map (buildChromaReject): bit
// (u << 8 | v) of rejectUv set iff no luma 0..255 puts (y, u, v) in any class, so
// classifyRows can skip both pixels of such a chroma pair without computing HSV.
// About 10.3 KB; plain data, copy freely.
struct ClassTableQ {
	int32_t count = 0;
	YuvRange range = YuvRange::kLimited;
	HsvBoxQ box[kClassTableCapacity];
	uint8_t hueMask[kHueSteps] = {};
	uint8_t satMask[256] = {};
	uint8_t valMask[256] = {};
	bool hasChromaReject = false;  // rejectUv valid (set by buildChromaReject only)
	uint64_t rejectUv[65536 / 64] = {};
};

// Converts count boxes (human units) into *out. Errors (status.hpp): kErrClassCount
// (count < 0 or > kClassTableCapacity, or boxes == nullptr with count > 0), kErrHue (a hue
// bound outside 0..360), kErrSaturation / kErrValue (a bound outside 0..100, or lo > hi),
// kErrMemory (out null). On an error *out is left empty (count 0) so a misconfigured
// detector classifies nothing.
[[nodiscard]] Status makeClassTable(const ColourBoxDeg *boxes, int32_t count, YuvRange range,
				    ClassTableQ *out);

// Fills t->rejectUv and sets hasChromaReject. Exhaustive over all 2^24 (y, u, v)
// with hsvFromYuv, so exact by construction: about 0.2 s on a desktop core, ~1 s on
// a Pi 4; call once after makeClassTable (at start-up), not per frame. Speeds up
// classifyRows on real scenes, where most chroma pairs cannot be a marker; results
// are bit-identical with or without it. Error kErrMemory if t is null.
[[nodiscard]] Status buildChromaReject(ClassTableQ *t);

// Direct box test (the reference path uses this, the fast path the masks).
[[nodiscard]] constexpr bool inBox(const HsvBoxQ &b, Hsv p) {
	const bool hueOk = b.hueLo <= b.hueHi ? (p.h >= b.hueLo && p.h <= b.hueHi)
					      : (p.h >= b.hueLo || p.h <= b.hueHi);
	return hueOk && p.s >= b.satLo && p.s <= b.satHi && p.v >= b.valLo && p.v <= b.valHi;
}

// Class bits of one HSV value from the masks (bit c = class c).
[[nodiscard]] inline uint8_t classBits(const ClassTableQ &t, Hsv p) {
	return static_cast<uint8_t>(t.hueMask[p.h] & t.satMask[p.s] & t.valMask[p.v]);
}

// Scaling and overflow: per pixel exactly hsvFromYuv (hsv.hpp, int32 q1_16 sums)
// then the mask lookup; background distance <= 765 (background.hpp). No wider
// intermediates, nothing accumulates across pixels.
// Fills rows [row0, row1) (clamped to [0, src.height)) of planes[0 .. table.count):
// bit set = pixel in that class and not background. Whole rows are written (the
// words of a row up to wordsPerRow(src.width)), so bits past width stay zero.
// Each plane must be at least src.width x src.height. bg may be nullptr (no
// background drop); a bg that is not ready() or has another size drops nothing.
// Rows are independent, so callers may split a frame into bands across threads.
// Works on every PixelFormat, odd sizes, padded or negative strides, in place.
void classifyRows(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &table,
		  const BitPlane *planes, int32_t row0, int32_t row1);

// Slow obvious per-pixel path (sampleYuv, hsvFromYuv, inBox per class,
// BitPlane::set); classifyRows is bit-exact with it for any table made by
// makeClassTable (the fast path reads the masks, this one the boxes, so do not
// edit box[] by hand). Same scaling as classifyRows.
void classifyRowsReference(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &table,
			   const BitPlane *planes, int32_t row0, int32_t row1);

// Chroma class map: the class boxes re-expressed on (U, V), built once at start-up
// from a ClassTableQ, so that the per-frame kernel (classifyRowsFast) needs no HSV.
// For every chroma pair k = u << 8 | v, let M(y) = classBits(hsvFromYuv(y, u, v)),
// y = 0..255 (the exact per-pixel function, so the map is exact by construction):
//   entry[k].bits == 0           no luma puts this chroma in any class;
//   otherwise yLo / yHi are the first and last y with M(y) != 0 and
//     exact == 0: M(y) == bits for every y in [yLo, yHi] (one interval, one class set);
//     exact == 1: M is not of that form (classes with different luma intervals, or a
//                 hue that wobbles across a box edge by the rounding of R, G, B); bits is
//                 the OR of M over [yLo, yHi] and the kernel recomputes M(y) there.
// candidate[] has bit k set iff entry[k].bits != 0 (8 KB, stays in L1); coarse[v >> 4]
// has bit (u >> 4) set iff some candidate lies in that 16 x 16 chroma cell. The free
// box [freeULo, freeUHi] x [freeVLo, freeVHi]: of the boxes that hold no candidate and
// contain the largest candidate-free grey square [128 - r, 128 + r]^2, one of largest area
// (hasFreeBox false when (128, 128) itself is a candidate); the vector kernels skip pairs inside it without a table look-up
// (candidates.hpp). Walls, skin and most backdrops fall inside it.
// Memory: sizeof(ChromaClassMap), about 264 KB; plain data, caller-owned, one map may
// serve every detector built from the same table.
struct ChromaClass {
	uint8_t yLo = 0;
	uint8_t yHi = 0;
	uint8_t bits = 0;
	uint8_t exact = 0;
};

struct ChromaClassMap {
	int32_t count = 0;                   // of the source table
	YuvRange range = YuvRange::kLimited;  // of the source table
	HsvBoxQ box[kClassTableCapacity];    // of the source table (chromaMapMatches)
	bool hasFreeBox = false;
	uint8_t freeULo = 128, freeUHi = 128, freeVLo = 128, freeVHi = 128;
	// The free box as 32-byte lo / span patterns under each layout's chroma bytes (byte j
	// in the box iff lo[j] <= b <= lo[j] + span[j]; other bytes lo 0, span 255), for the
	// vector kernels: kFreeYuv4 packed u at 4j and v at 4j + 2, kFreeUv2 / kFreeVu2
	// semi-planar, kFreeU1 / kFreeV1 one plane each.
	enum FreePattern { kFreeYuv4, kFreeUv2, kFreeVu2, kFreeU1, kFreeV1, kFreePatterns };
	uint8_t freeLo[kFreePatterns][32] = {};
	uint8_t freeSpan[kFreePatterns][32] = {};
	uint16_t coarse[16] = {};
	uint64_t candidate[65536 / 64] = {};
	ChromaClass entry[65536];
};

// Fills *map from t: exhaustive over all 2^24 (y, u, v), about 0.1-0.3 s on a desktop
// core. Error kErrMemory if map is null.
[[nodiscard]] Status buildChromaClassMap(const ClassTableQ &t, ChromaClassMap *map);
// True when map was built from a table with t's count, range and boxes.
[[nodiscard]] bool chromaMapMatches(const ClassTableQ &t, const ChromaClassMap &map);

// Which first-pass kernel classifyRowsFast runs (candidates.hpp). The caller picks one
// the CPU has: on x86-64 by its CPU features at start-up, on ARM kNeon when built for a
// board with NEON. Every level gives the same bits; a level this build of the library
// does not contain (simdLevelBuilt) runs the portable kernel.
enum class SimdLevel : uint8_t { kPortable, kSse41, kAvx2, kNeon };
[[nodiscard]] bool simdLevelBuilt(SimdLevel level);

// The same contract and the same bits as classifyRows / classifyRowsReference, through
// the chroma map (which must match table, chromaMapMatches): per chroma pair one
// candidate-bit test; only candidate pixels get the luma interval test, the exact
// recomputation where the entry says so, and the background test. Rows with no
// candidate cost one pass over their chroma; `level` picks that pass's kernel.
// Scaling and overflow: table lookups and 8-bit compares; the exact recomputation and
// the background distance are those of classifyRows.
void classifyRowsFast(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &table,
		      const ChromaClassMap &map, const BitPlane *planes, int32_t row0, int32_t row1,
		      SimdLevel level = SimdLevel::kPortable);

// Y, U, V of pixel (col, row) of any view (the chroma sample rule of image.hpp).
struct Yuv8 {
	uint8_t y = 0;
	uint8_t u = 0;
	uint8_t v = 0;
};
[[nodiscard]] Yuv8 sampleYuv(const ImageView &src, int32_t col, int32_t row);

} // namespace mocapi::dsp
