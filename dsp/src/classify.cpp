// Colour classification kernel: YUV -> HSV -> class bits -> background drop -> bit planes.
#include "dsp/classify.hpp"

namespace mocapi::dsp {

namespace {

constexpr bool pctOk(int lo, int hi) { return lo >= 0 && hi <= 100 && lo <= hi; }
constexpr uint8_t pctTo255(int pct) { return static_cast<uint8_t>((pct * 255 + 50) / 100); }  // round(pct * 255 / 100)

inline const uint8_t *rowPtr(const uint8_t *plane, int32_t stride, int32_t row) {
	return plane + int64_t{row} * stride;
}

// Chroma row of luma row r: 4:2:0 formats halve it.
constexpr bool verticallySubsampled(PixelFormat f) {
	return f == PixelFormat::kNv12 || f == PixelFormat::kNv21 || f == PixelFormat::kI420;
}

constexpr int kChunk = 64;  // pixels per chunk = one bit-plane word

// Loads pixels [x0, x0 + n) of row r, n <= kChunk: y[i] for i < n (y[n] = 0 when n
// is odd), u[p], v[p] for the ceil(n / 2) chroma pairs. x0 is even. Never reads past
// pixel x0 + n - 1 (or its chroma sample).
template <PixelFormat F>
inline void loadChunk(const ImageView &s, int32_t r, int32_t x0, int32_t n, uint8_t *y, uint8_t *u,
		      uint8_t *v) {
	const int32_t pairs = (n + 1) >> 1;
	const int32_t full = n >> 1;
	if constexpr (F == PixelFormat::kYuyv || F == PixelFormat::kUyvy) {
		// Y0 U Y1 V  /  U Y0 V Y1
		constexpr int kY = F == PixelFormat::kYuyv ? 0 : 1;
		constexpr int kC = F == PixelFormat::kYuyv ? 1 : 0;
		const uint8_t *p = rowPtr(s.plane0, s.stride0, r) + int64_t{x0} * 2;
		for (int32_t i = 0; i < full; ++i) {
			y[2 * i] = p[4 * i + kY];
			y[2 * i + 1] = p[4 * i + kY + 2];
			u[i] = p[4 * i + kC];
			v[i] = p[4 * i + kC + 2];
		}
		if (n & 1) {
			y[n - 1] = p[4 * full + kY];
			y[n] = 0;
			u[full] = p[4 * full + kC];
			v[full] = p[4 * full + kC + 2];
		}
	} else {
		const uint8_t *py = rowPtr(s.plane0, s.stride0, r) + x0;
		for (int32_t i = 0; i < n; ++i)
			y[i] = py[i];
		if (n & 1)
			y[n] = 0;
		const int32_t cr = verticallySubsampled(F) ? r >> 1 : r;
		if constexpr (F == PixelFormat::kNv12 || F == PixelFormat::kNv21) {
			constexpr int kU = F == PixelFormat::kNv12 ? 0 : 1;
			const uint8_t *pc = rowPtr(s.plane1, s.stride1, cr) + x0;
			for (int32_t i = 0; i < pairs; ++i) {
				u[i] = pc[2 * i + kU];
				v[i] = pc[2 * i + 1 - kU];
			}
		} else {
			const uint8_t *pu = rowPtr(s.plane1, s.stride1, cr) + (x0 >> 1);
			const uint8_t *pv = rowPtr(s.plane2, s.stride2, cr) + (x0 >> 1);
			for (int32_t i = 0; i < pairs; ++i) {
				u[i] = pu[i];
				v[i] = pv[i];
			}
		}
	}
}

// Transposes an 8x8 bit matrix held as 8 bytes (byte i = row i, bit j = column j).
constexpr uint64_t transpose8x8(uint64_t x) {
	uint64_t t = (x ^ (x >> 7)) & 0x00AA00AA00AA00AAull;
	x = x ^ t ^ (t << 7);
	t = (x ^ (x >> 14)) & 0x0000CCCC0000CCCCull;
	x = x ^ t ^ (t << 14);
	t = (x ^ (x >> 28)) & 0x00000000F0F0F0F0ull;
	x = x ^ t ^ (t << 28);
	return x;
}
static_assert(transpose8x8(0x0000000000000002ull) == 0x0000000000000100ull);  // (row 0, col 1) -> (row 1, col 0)
static_assert(transpose8x8(0x8000000000000000ull) == 0x8000000000000000ull);

// clamp255 as a table: the pre-clamp R, G, B of any 8-bit (Y, U, V) lie in
// [-278, 536] for both matrices (|luma term| <= 279, |chroma term| <= 259), so a
// 1024-entry table centred at kClampBias covers them with margin.
constexpr int32_t kClampBias = 384;
struct ClampTable {
	uint8_t v[1024];
};
constexpr ClampTable makeClampTable() {
	ClampTable t{};
	for (int32_t i = 0; i < 1024; ++i)
		t.v[i] = static_cast<uint8_t>(detail::clamp255(i - kClampBias));
	return t;
}
constexpr ClampTable kClamp = makeClampTable();
static_assert((kYuvLimitedQ16.cy * 239 + kYuvLimitedQ16.cbu * 127 + (1 << 15)) >> 16 < 1024 - kClampBias);
static_assert((kYuvLimitedQ16.cy * -16 - kYuvLimitedQ16.cbu * 128) >> 16 >= -kClampBias);
static_assert((kYuvFullQ16.cy * 255 + kYuvFullQ16.cbu * 127 + (1 << 15)) >> 16 < 1024 - kClampBias);
static_assert((-kYuvFullQ16.cbu * 128) >> 16 >= -kClampBias);

// Class bits of n pixels (n <= kChunk) from y[] and the pair chroma u[], v[].
// Scaling and overflow: as hsvFromYuv (hsv.hpp): the same q1_16 integer sums, only
// regrouped (chroma terms once per pair) and clamped by table, so the result is
// bit-exact with hsvFromYuv + classBits. The matrix is a template constant so that
// the coefficients are immediates.
// Returns the OR of all n masks (0: nothing to drop or pack in this chunk).
template <YuvRange R>
inline uint32_t colourBits(const uint8_t *y, const uint8_t *u, const uint8_t *v, int32_t n,
			   const ClassTableQ &t, uint8_t *mask) {
	constexpr YuvMatrixQ16 m = R == YuvRange::kFull ? kYuvFullQ16 : kYuvLimitedQ16;
	const uint8_t *clamp = kClamp.v + kClampBias;
	const int32_t pairs = (n + 1) >> 1;
	const bool reject = t.hasChromaReject;
	uint32_t any = 0;
	for (int32_t p = 0; p < pairs; ++p) {
		if (reject) {
			// No luma can put this chroma in a class: both pixels are empty. A branch,
			// but a well predicted one on real scenes (long runs of non-marker colour).
			const uint32_t k = uint32_t{u[p]} << 8 | v[p];
			if ((t.rejectUv[k >> 6] >> (k & 63)) & 1u) {
				mask[2 * p] = 0;
				mask[2 * p + 1] = 0;
				continue;
			}
		}
		const int32_t du = u[p] - 128;
		const int32_t dv = v[p] - 128;
		const int32_t rt = m.crv * dv + (1 << 15);
		const int32_t gt = (1 << 15) - m.cgu * du - m.cgv * dv;
		const int32_t bt = m.cbu * du + (1 << 15);
		const int32_t y0 = m.cy * (y[2 * p] - m.yOffset);
		const int32_t y1 = m.cy * (y[2 * p + 1] - m.yOffset);
		mask[2 * p] = classBits(t, hsvFromRgb(clamp[(y0 + rt) >> 16], clamp[(y0 + gt) >> 16],
						       clamp[(y0 + bt) >> 16]));
		mask[2 * p + 1] = classBits(t, hsvFromRgb(clamp[(y1 + rt) >> 16], clamp[(y1 + gt) >> 16],
							   clamp[(y1 + bt) >> 16]));
		any |= uint32_t{mask[2 * p]} | mask[2 * p + 1];
	}
	return any;
}

// Clears the bits of pixels that match the background.
// Scaling and overflow: backgroundDistance <= 765, compared with tol <= 127.
// x0 is even (a chunk start), so pixel i of the chunk has the model's chroma pair i >> 1.
inline void dropBackground(const BackgroundModel &bg, const ImageView &src, int32_t r, int32_t x0,
			   const uint8_t *y, const uint8_t *u, const uint8_t *v, int32_t n, uint8_t *mask) {
	const int32_t lumaWeightQ8 = bg.config().lumaWeightQ8;
	const int32_t markerLumaWeightQ8 = bg.config().markerLumaWeightQ8;
	const uint8_t *my = bg.meanYRow(r) + x0;
	const uint8_t *mt = bg.tolRow(r) + x0;
	const uint8_t *muv = bg.chromaRow(r) + x0;
	for (int32_t i = 0; i < n; ++i) {
		const BackgroundPixel b = bg.current(BackgroundPixel{my[i], muv[i & ~1], muv[(i & ~1) + 1], mt[i]});
		const int32_t k = backgroundVerdict(b, lumaWeightQ8, markerLumaWeightQ8, y[i], u[i >> 1], v[i >> 1]);
		// A pixel that differs in luma alone is rare: its neighbours are read only then.
		const bool fg = k == kBackgroundDiffers ||
				(k == kBackgroundLumaAlone && mask[i] != 0 && !bg.besideDarker(src, x0 + i, r, y[i]));
		mask[i] = static_cast<uint8_t>(mask[i] & -static_cast<int32_t>(fg));
	}
}

// Per-pixel class bytes (bit c = class c) to per-class words, 8 pixels at a time
// through an 8x8 bit transpose. mask[n .. kChunk) must be zero.
// Scaling and overflow: bit moves only; byte g of a class word is pixels 8g..8g+7.
inline void packChunk(const uint8_t *mask, int32_t n, int32_t count, uint64_t *out) {
	for (int32_t c = 0; c < count; ++c)
		out[c] = 0;
	const int32_t groups = (n + 7) >> 3;
	for (int32_t g = 0; g < groups; ++g) {
		uint64_t x = 0;
		for (int b = 0; b < 8; ++b)
			x |= uint64_t{mask[8 * g + b]} << (8 * b);
		x = transpose8x8(x);
		for (int32_t c = 0; c < count; ++c)
			out[c] |= ((x >> (8 * c)) & 0xFFu) << (8 * g);
	}
}

// One instantiation per (format, range): no per-pixel branch on either.
template <PixelFormat F, YuvRange R>
void classifyRowsT(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &t,
		   const BitPlane *planes, int32_t row0, int32_t row1) {
	const int32_t w = src.width;
	const int32_t count = t.count;
	uint8_t y[kChunk + 1];
	uint8_t u[kChunk / 2];
	uint8_t v[kChunk / 2];
	uint8_t mask[kChunk];
	uint64_t out[kClassTableCapacity];
	for (int32_t r = row0; r < row1; ++r) {
		for (int32_t x0 = 0, word = 0; x0 < w; x0 += kChunk, ++word) {
			const int32_t n = w - x0 < kChunk ? w - x0 : kChunk;
			loadChunk<F>(src, r, x0, n, y, u, v);
			// An empty chunk (common on real scenes with the chroma reject map) skips
			// the background pass and the packing: the words are simply zero.
			if (colourBits<R>(y, u, v, n, t, mask) == 0) {
				for (int32_t c = 0; c < count; ++c)
					planes[c].row(r)[word] = 0;
				continue;
			}
			if (bg != nullptr)
				dropBackground(*bg, src, r, x0, y, u, v, n, mask);
			// Bytes past n: zero (also overwrites the odd padding pixel).
			for (int32_t i = n; i < kChunk; ++i)
				mask[i] = 0;
			packChunk(mask, n, count, out);
			for (int32_t c = 0; c < count; ++c)
				planes[c].row(r)[word] = out[c];
		}
	}
}

template <PixelFormat F>
void classifyRowsF(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &t,
		   const BitPlane *planes, int32_t row0, int32_t row1) {
	if (t.range == YuvRange::kFull)
		classifyRowsT<F, YuvRange::kFull>(src, bg, t, planes, row0, row1);
	else
		classifyRowsT<F, YuvRange::kLimited>(src, bg, t, planes, row0, row1);
}

} // namespace

Status makeClassTable(const ColourBoxDeg *boxes, int32_t count, YuvRange range, ClassTableQ *out) {
	if (out == nullptr)
		return Status::error(kErrMemory);
	*out = ClassTableQ{};
	out->range = range;
	if (count < 0 || count > kClassTableCapacity || (count > 0 && boxes == nullptr))
		return Status::error(kErrClassCount);
	HsvBoxQ q[kClassTableCapacity];
	for (int32_t c = 0; c < count; ++c) {
		const ColourBoxDeg &b = boxes[c];
		if (b.hueLoDeg < 0 || b.hueLoDeg > 360 || b.hueHiDeg < 0 || b.hueHiDeg > 360)
			return Status::error(kErrHue);
		if (!pctOk(b.satLoPct, b.satHiPct))
			return Status::error(kErrSaturation);
		if (!pctOk(b.valLoPct, b.valHiPct))
			return Status::error(kErrValue);
		int32_t lo = hueFromDeg(b.hueLoDeg);
		int32_t hi = hueFromDeg(b.hueHiDeg);
		lo = lo >= kHueSteps ? lo - kHueSteps : lo;  // 360 starts at red
		hi = hi >= kHueSteps ? kHueSteps - 1 : hi;   // 360 ends just before red
		q[c] = HsvBoxQ{static_cast<uint16_t>(lo), static_cast<uint16_t>(hi), pctTo255(b.satLoPct),
			       pctTo255(b.satHiPct), pctTo255(b.valLoPct), pctTo255(b.valHiPct)};
	}
	for (int32_t c = 0; c < count; ++c) {
		const HsvBoxQ &b = q[c];
		out->box[c] = b;
		const uint8_t bit = static_cast<uint8_t>(1u << c);
		for (int32_t h = 0; h < kHueSteps; ++h) {
			const bool in = b.hueLo <= b.hueHi ? (h >= b.hueLo && h <= b.hueHi)
							   : (h >= b.hueLo || h <= b.hueHi);
			if (in)
				out->hueMask[h] = static_cast<uint8_t>(out->hueMask[h] | bit);
		}
		for (int32_t s = b.satLo; s <= b.satHi; ++s)
			out->satMask[s] = static_cast<uint8_t>(out->satMask[s] | bit);
		for (int32_t s = b.valLo; s <= b.valHi; ++s)
			out->valMask[s] = static_cast<uint8_t>(out->valMask[s] | bit);
	}
	out->count = count;
	return kStatusOk;
}

// Scaling and overflow: as hsvFromYuv; the OR of class bits fits uint8_t.
Status buildChromaReject(ClassTableQ *t) {
	if (t == nullptr)
		return Status::error(kErrMemory);
	for (uint32_t k = 0; k < 65536; ++k) {
		const uint8_t u = static_cast<uint8_t>(k >> 8);
		const uint8_t v = static_cast<uint8_t>(k & 255);
		uint32_t any = 0;
		for (int32_t y = 0; y < 256; ++y)
			any |= classBits(*t, hsvFromYuv(static_cast<uint8_t>(y), u, v, t->range));
		const uint64_t bit = uint64_t{1} << (k & 63);
		if (any == 0)
			t->rejectUv[k >> 6] |= bit;
		else
			t->rejectUv[k >> 6] &= ~bit;
	}
	t->hasChromaReject = true;
	return kStatusOk;
}

Yuv8 sampleYuv(const ImageView &s, int32_t col, int32_t row) {
	switch (s.format) {
	case PixelFormat::kYuyv: {
		const uint8_t *p = rowPtr(s.plane0, s.stride0, row) + int64_t{col >> 1} * 4;
		return Yuv8{p[(col & 1) * 2], p[1], p[3]};
	}
	case PixelFormat::kUyvy: {
		const uint8_t *p = rowPtr(s.plane0, s.stride0, row) + int64_t{col >> 1} * 4;
		return Yuv8{p[1 + (col & 1) * 2], p[0], p[2]};
	}
	case PixelFormat::kNv12:
	case PixelFormat::kNv21: {
		const uint8_t *c = rowPtr(s.plane1, s.stride1, row >> 1) + int64_t{col >> 1} * 2;
		const uint8_t y = rowPtr(s.plane0, s.stride0, row)[col];
		return s.format == PixelFormat::kNv12 ? Yuv8{y, c[0], c[1]} : Yuv8{y, c[1], c[0]};
	}
	case PixelFormat::kI420:
	case PixelFormat::kI422: {
		const int32_t cr = s.format == PixelFormat::kI420 ? row >> 1 : row;
		return Yuv8{rowPtr(s.plane0, s.stride0, row)[col], rowPtr(s.plane1, s.stride1, cr)[col >> 1],
			    rowPtr(s.plane2, s.stride2, cr)[col >> 1]};
	}
	}
	return Yuv8{};
}

namespace {

// Rows clamped to the image; the background is used only when it fits the view.
bool clampRows(const ImageView &src, int32_t &row0, int32_t &row1) {
	row0 = row0 < 0 ? 0 : row0;
	row1 = row1 > src.height ? src.height : row1;
	return row0 < row1 && src.width > 0;
}

const BackgroundModel *usableBackground(const ImageView &src, const BackgroundModel *bg) {
	if (bg == nullptr || !bg->ready() || bg->width() != src.width || bg->height() != src.height)
		return nullptr;
	return bg;
}

} // namespace

void classifyRowsReference(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &table,
			   const BitPlane *planes, int32_t row0, int32_t row1) {
	if (!clampRows(src, row0, row1))
		return;
	bg = usableBackground(src, bg);
	for (int32_t r = row0; r < row1; ++r) {
		for (int32_t c = 0; c < table.count; ++c) {
			uint64_t *words = planes[c].row(r);
			for (int32_t i = 0; i < wordsPerRow(src.width); ++i)
				words[i] = 0;
		}
		for (int32_t x = 0; x < src.width; ++x) {
			const Yuv8 p = sampleYuv(src, x, r);
			const Hsv h = hsvFromYuv(p.y, p.u, p.v, table.range);
			const bool fg = bg == nullptr || bg->isForeground(x, r, p.y, p.u, p.v, &src);
			for (int32_t c = 0; c < table.count; ++c)
				planes[c].set(x, r, fg && inBox(table.box[c], h));
		}
	}
}

void classifyRows(const ImageView &src, const BackgroundModel *bg, const ClassTableQ &table,
		  const BitPlane *planes, int32_t row0, int32_t row1) {
	if (!clampRows(src, row0, row1) || table.count <= 0)
		return;
	bg = usableBackground(src, bg);
	switch (src.format) {
	case PixelFormat::kYuyv:
		return classifyRowsF<PixelFormat::kYuyv>(src, bg, table, planes, row0, row1);
	case PixelFormat::kUyvy:
		return classifyRowsF<PixelFormat::kUyvy>(src, bg, table, planes, row0, row1);
	case PixelFormat::kNv12:
		return classifyRowsF<PixelFormat::kNv12>(src, bg, table, planes, row0, row1);
	case PixelFormat::kNv21:
		return classifyRowsF<PixelFormat::kNv21>(src, bg, table, planes, row0, row1);
	case PixelFormat::kI420:
		return classifyRowsF<PixelFormat::kI420>(src, bg, table, planes, row0, row1);
	case PixelFormat::kI422:
		return classifyRowsF<PixelFormat::kI422>(src, bg, table, planes, row0, row1);
	}
}

} // namespace mocapi::dsp
