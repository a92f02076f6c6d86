// Colour classification through the chroma class map (classify.hpp): building the map
// once from the exact HSV boxes, and the per-frame kernel that reads it.
#include "dsp/classify.hpp"

#include "dsp/candidates.hpp"

namespace mocapi::dsp {

namespace {

inline const uint8_t *rowPtr(const uint8_t *plane, int32_t stride, int32_t row) {
	return plane + int64_t{row} * stride;
}

// M(y) for y = 0..255 of one chroma pair. Scaling and overflow: the q1_16 sums of
// rgbFromYuv (hsv.hpp), regrouped (chroma terms once) but the same integers.
void classesOverLuma(const ClassTableQ &t, const YuvMatrixQ16 &m, int32_t u, int32_t v, uint8_t *out) {
	const int32_t du = u - 128;
	const int32_t dv = v - 128;
	const int32_t rt = m.crv * dv + (1 << 15);
	const int32_t gt = (1 << 15) - m.cgu * du - m.cgv * dv;
	const int32_t bt = m.cbu * du + (1 << 15);
	for (int32_t y = 0; y < 256; ++y) {
		const int32_t yt = m.cy * (y - m.yOffset);
		const Hsv h = hsvFromRgb(detail::clamp255((yt + rt) >> 16), detail::clamp255((yt + gt) >> 16),
					 detail::clamp255((yt + bt) >> 16));
		out[y] = classBits(t, h);
	}
}

// How a row's chroma pairs are laid out: pair i has u at u[i * step], v at v[i * step].
struct ChromaRow {
	const uint8_t *u;
	const uint8_t *v;
	int32_t step;
};

// Luma of pixel x of row r (x < width).
template <PixelFormat F>
inline uint32_t lumaAt(const uint8_t *yRow, int32_t x) {
	if constexpr (F == PixelFormat::kYuyv)
		return yRow[2 * x];
	else if constexpr (F == PixelFormat::kUyvy)
		return yRow[2 * x + 1];
	else
		return yRow[x];
}

template <PixelFormat F>
inline ChromaRow chromaRow(const ImageView &s, int32_t r) {
	if constexpr (F == PixelFormat::kYuyv) {
		const uint8_t *p = rowPtr(s.plane0, s.stride0, r);
		return ChromaRow{p + 1, p + 3, 4};
	} else if constexpr (F == PixelFormat::kUyvy) {
		const uint8_t *p = rowPtr(s.plane0, s.stride0, r);
		return ChromaRow{p, p + 2, 4};
	} else if constexpr (F == PixelFormat::kNv12 || F == PixelFormat::kNv21) {
		const uint8_t *p = rowPtr(s.plane1, s.stride1, r >> 1);
		return F == PixelFormat::kNv12 ? ChromaRow{p, p + 1, 2} : ChromaRow{p + 1, p, 2};
	} else {
		const int32_t cr = F == PixelFormat::kI420 ? r >> 1 : r;
		return ChromaRow{rowPtr(s.plane1, s.stride1, cr), rowPtr(s.plane2, s.stride2, cr), 1};
	}
}

constexpr int32_t kBlockPairs = 256;  // candidate indices gathered per block (stack)

using CandidateFn = int32_t (*)(const uint8_t *, const uint8_t *, int32_t, int32_t, const ChromaClassMap &,
				uint16_t *);

CandidateFn candidateKernel(SimdLevel level) {
	switch (level) {
#if defined(MOCAPI_DSP_X86_SIMD)
	case SimdLevel::kSse41:
		return candidatePairsSse41;
	case SimdLevel::kAvx2:
		return candidatePairsAvx2;
#endif
#if defined(MOCAPI_DSP_NEON)
	case SimdLevel::kNeon:
		return candidatePairsNeon;
#endif
	default:
		return candidatePairsPortable;
	}
}

template <PixelFormat F, YuvRange R>
void classifyRowsFastT(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &t,
		       const ChromaClassMap &map, const BitPlane *planes, int32_t row0, int32_t row1,
		       CandidateFn candidates) {
	const int32_t w = src.width;
	const int32_t nw = wordsPerRow(w);
	const int32_t count = t.count;
	const int32_t pairs = (w + 1) >> 1;
	const int32_t lw = bg != nullptr ? bg->config().lumaWeightQ8 : 0;
	const int32_t mlw = bg != nullptr ? bg->config().markerLumaWeightQ8 : 0;
	uint16_t idx[kBlockPairs];
	// The band's rows of every plane cleared first, as one run of words where the rows are
	// contiguous (one call instead of one per row and class).
	for (int32_t c = 0; c < count; ++c) {
		const bool packed = planes[c].strideWords == nw;
		for (int32_t r = row0; r < row1; r = packed ? row1 : r + 1) {
			uint64_t *p = planes[c].row(r);
			const int64_t words = packed ? int64_t{row1 - row0} * nw : nw;
			for (int64_t i = 0; i < words; ++i)
				p[i] = 0;
		}
	}
	for (int32_t r = row0; r < row1; ++r) {
		uint64_t *rows[kClassTableCapacity];
		for (int32_t c = 0; c < count; ++c)
			rows[c] = planes[c].row(r);
		const ChromaRow cr = chromaRow<F>(src, r);
		const uint8_t *yRow = rowPtr(src.plane0, src.stride0, r);
		const uint8_t *bgY = bg != nullptr ? bg->meanYRow(r) : nullptr;
		const uint8_t *bgTol = bg != nullptr ? bg->tolRow(r) : nullptr;
		const uint8_t *bgUv = bg != nullptr ? bg->chromaRow(r) : nullptr;
		for (int32_t p0 = 0; p0 < pairs; p0 += kBlockPairs) {
			const int32_t n = pairs - p0 < kBlockPairs ? pairs - p0 : kBlockPairs;
			const int32_t k = candidates(cr.u + int64_t{p0} * cr.step, cr.v + int64_t{p0} * cr.step,
						     cr.step, n, map, idx);
			for (int32_t j = 0; j < k; ++j) {
				const int32_t p = p0 + idx[j];
				const uint8_t u = cr.u[int64_t{p} * cr.step];
				const uint8_t v = cr.v[int64_t{p} * cr.step];
				const ChromaClass e = map.entry[uint32_t{u} << 8 | v];
				const int32_t xEnd = 2 * p + 2 < w ? 2 * p + 2 : w;
				const uint8_t bgU = bgUv != nullptr ? bgUv[2 * p] : 0;
				const uint8_t bgV = bgUv != nullptr ? bgUv[2 * p + 1] : 0;
				for (int32_t x = 2 * p; x < xEnd; ++x) {
					const uint32_t y = lumaAt<F>(yRow, x);
					if (y - uint32_t{e.yLo} > uint32_t{e.yHi} - uint32_t{e.yLo})
						continue;  // unsigned: below yLo wraps to a large value
					uint32_t bits = e.bits;
					if (e.exact)
						bits = classBits(t, hsvFromYuv(static_cast<uint8_t>(y), u, v, R));
					if (bits == 0)
						continue;
					if (bgY != nullptr) {
						const BackgroundPixel b = bg->current(BackgroundPixel{bgY[x], bgU, bgV, bgTol[x]});
						const int32_t verdict = backgroundVerdict(b, lw, mlw, static_cast<int32_t>(y), u, v);
						if (verdict == kBackgroundSame ||
						    (verdict == kBackgroundLumaAlone && bg->besideDarker(src, x, r, static_cast<int32_t>(y))))
							continue;
					}
					const uint64_t bit = uint64_t{1} << (x & 63);
					for (int32_t c = 0; c < count; ++c)
						rows[c][x >> 6] |= ((bits >> c) & 1u) ? bit : 0;
				}
			}
		}
	}
}

template <PixelFormat F>
void classifyRowsFastF(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &t,
		       const ChromaClassMap &map, const BitPlane *planes, int32_t row0, int32_t row1,
		       CandidateFn fn) {
	if (t.range == YuvRange::kFull)
		classifyRowsFastT<F, YuvRange::kFull>(src, bg, t, map, planes, row0, row1, fn);
	else
		classifyRowsFastT<F, YuvRange::kLimited>(src, bg, t, map, planes, row0, row1, fn);
}

} // namespace

Status buildChromaClassMap(const ClassTableQ &t, ChromaClassMap *map) {
	if (map == nullptr)
		return Status::error(kErrMemory);
	map->count = t.count;
	map->range = t.range;
	for (int32_t c = 0; c < kClassTableCapacity; ++c)
		map->box[c] = t.box[c];
	for (auto &w : map->coarse)
		w = 0;
	for (auto &b : map->fine)
		b = 0;
	for (auto &w : map->candidate)
		w = 0;
	const YuvMatrixQ16 &m = yuvMatrix(t.range);
	uint8_t bits[256];
	// Per column u: the nearest candidate v at or below 128 (-1: none) and at or above
	// (256: none), for the free box below.
	int16_t below[256], above[256];
	int32_t nearest = 128;  // min over candidates of max(|u - 128|, |v - 128|)
	for (int32_t u = 0; u < 256; ++u) {
		below[u] = -1;
		above[u] = 256;
	}
	for (uint32_t k = 0; k < 65536; ++k) {
		const int32_t u = static_cast<int32_t>(k >> 8);
		const int32_t v = static_cast<int32_t>(k & 255);
		ChromaClass e{};
		if (t.count > 0) {
			classesOverLuma(t, m, u, v, bits);
			int32_t lo = 256, hi = -1;
			uint32_t any = 0;
			for (int32_t y = 0; y < 256; ++y) {
				if (bits[y] == 0)
					continue;
				lo = lo == 256 ? y : lo;
				hi = y;
				any |= bits[y];
			}
			if (any != 0) {
				bool oneSet = true;
				for (int32_t y = lo; y <= hi; ++y)
					oneSet = oneSet && bits[y] == any;
				e = ChromaClass{static_cast<uint8_t>(lo), static_cast<uint8_t>(hi), static_cast<uint8_t>(any),
						static_cast<uint8_t>(oneSet ? 0 : 1)};
				map->candidate[k >> 6] |= uint64_t{1} << (k & 63);
				const int32_t du = u > 128 ? u - 128 : 128 - u;
				const int32_t dv = v > 128 ? v - 128 : 128 - v;
				nearest = (du > dv ? du : dv) < nearest ? (du > dv ? du : dv) : nearest;
				if (v <= 128 && v > below[u])
					below[u] = static_cast<int16_t>(v);
				if (v >= 128 && v < above[u])
					above[u] = static_cast<int16_t>(v);
				map->coarse[v >> 4] = static_cast<uint16_t>(map->coarse[v >> 4] | (1u << (u >> 4)));
				uint8_t &fine = map->fine[(v >> 3) * 4 + (u >> 6)];
				fine = static_cast<uint8_t>(fine | (1u << ((u >> 3) & 7)));
			}
		}
		map->entry[k] = e;
	}
	// The free box: it contains the grey square [128 - r, 128 + r]^2, r = nearest - 1 (the
	// largest free one, so sensor noise on greys stays inside), and of those boxes it has
	// the largest area (first found on ties): for every column range [uLo, uHi] the widest
	// v range free in all its columns.
	map->hasFreeBox = false;
	if (nearest > 0) {
		const int32_t r = nearest - 1;
		int32_t bestArea = -1;
		for (int32_t uLo = 128 - r; uLo >= 0; --uLo) {
			int32_t lo = -1, hi = 256;  // max of below, min of above over [uLo, uHi]
			for (int32_t u = uLo; u < 128 + r; ++u) {
				lo = below[u] > lo ? below[u] : lo;
				hi = above[u] < hi ? above[u] : hi;
			}
			for (int32_t uHi = 128 + r; uHi < 256; ++uHi) {
				lo = below[uHi] > lo ? below[uHi] : lo;
				hi = above[uHi] < hi ? above[uHi] : hi;
				if (lo >= 128 - r || hi <= 128 + r)
					break;  // the grey square is no longer free in these columns
				const int32_t area = (uHi - uLo + 1) * (hi - lo - 1);
				if (area > bestArea) {
					bestArea = area;
					map->hasFreeBox = true;
					map->freeULo = static_cast<uint8_t>(uLo);
					map->freeUHi = static_cast<uint8_t>(uHi);
					map->freeVLo = static_cast<uint8_t>(lo + 1);
					map->freeVHi = static_cast<uint8_t>(hi - 1);
				}
			}
		}
	}
	// period, byte of u, byte of v per pattern (-1: none).
	const int32_t layout[ChromaClassMap::kFreePatterns][3] = {{4, 0, 2}, {2, 0, 1}, {2, 1, 0}, {1, 0, -1}, {1, -1, 0}};
	for (int32_t q = 0; q < ChromaClassMap::kFreePatterns; ++q)
		for (int32_t j = 0; j < 32; ++j) {
			const int32_t r = j % layout[q][0];
			const bool isU = r == layout[q][1], isV = r == layout[q][2];
			map->freeLo[q][j] = isU ? map->freeULo : isV ? map->freeVLo : 0;
			map->freeSpan[q][j] = static_cast<uint8_t>(isU ? map->freeUHi - map->freeULo
								 : isV ? map->freeVHi - map->freeVLo : 255);
		}
	return kStatusOk;
}

bool simdLevelBuilt(SimdLevel level) {
	switch (level) {
	case SimdLevel::kPortable:
		return true;
	case SimdLevel::kSse41:
	case SimdLevel::kAvx2:
#if defined(MOCAPI_DSP_X86_SIMD)
		return true;
#else
		return false;
#endif
	case SimdLevel::kNeon:
#if defined(MOCAPI_DSP_NEON)
		return true;
#else
		return false;
#endif
	}
	return false;
}

bool chromaMapMatches(const ClassTableQ &t, const ChromaClassMap &map) {
	if (map.count != t.count || map.range != t.range)
		return false;
	for (int32_t c = 0; c < t.count; ++c) {
		const HsvBoxQ &a = t.box[c];
		const HsvBoxQ &b = map.box[c];
		if (a.hueLo != b.hueLo || a.hueHi != b.hueHi || a.satLo != b.satLo || a.satHi != b.satHi ||
		    a.valLo != b.valLo || a.valHi != b.valHi)
			return false;
	}
	return true;
}

void classifyRowsFast(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &table,
		      const ChromaClassMap &map, const BitPlane *planes, int32_t row0, int32_t row1,
		      SimdLevel level) {
	row0 = row0 < 0 ? 0 : row0;
	row1 = row1 > src.height ? src.height : row1;
	if (row0 >= row1 || src.width <= 0 || table.count <= 0)
		return;
	if (bg != nullptr && (!bg->ready() || bg->width() != src.width || bg->height() != src.height))
		bg = nullptr;
	const CandidateFn fn = candidateKernel(level);
	switch (src.format) {
	case PixelFormat::kYuyv:
		return classifyRowsFastF<PixelFormat::kYuyv>(src, bg, table, map, planes, row0, row1, fn);
	case PixelFormat::kUyvy:
		return classifyRowsFastF<PixelFormat::kUyvy>(src, bg, table, map, planes, row0, row1, fn);
	case PixelFormat::kNv12:
		return classifyRowsFastF<PixelFormat::kNv12>(src, bg, table, map, planes, row0, row1, fn);
	case PixelFormat::kNv21:
		return classifyRowsFastF<PixelFormat::kNv21>(src, bg, table, map, planes, row0, row1, fn);
	case PixelFormat::kI420:
		return classifyRowsFastF<PixelFormat::kI420>(src, bg, table, map, planes, row0, row1, fn);
	case PixelFormat::kI422:
		return classifyRowsFastF<PixelFormat::kI422>(src, bg, table, map, planes, row0, row1, fn);
	}
}

} // namespace mocapi::dsp
