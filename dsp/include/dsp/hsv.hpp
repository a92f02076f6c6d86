#pragma once
// YUV -> RGB -> HSV in integer arithmetic, one pixel at a time (inline; the
// classification kernel in classify.hpp calls it per pixel).
//
// Input: 8-bit BT.601 Y'CbCr. YuvRange::kLimited (the default, what cameras send):
// Y 16..235, Cb/Cr 16..240 centred on 128; kFull: all three 0..255 (JPEG/JFIF).
// Out-of-range codes are accepted; the RGB they map to is clamped to 0..255.
//
// Internal scales:
//   R, G, B   0..255 integers: round(real-number RGB), then clamped. The matrix
//             coefficients are q1_16 (value * 2^16), so every term fits int32.
//   H (hue)   0..1535 = 256 steps per 60-degree sextant (1 step = 0.234375 deg);
//             0 = red, 512 = green, 1024 = blue. Hue is 0 for greys (max == min).
//   S         0..255 = round(255 * (max - min) / max), 0 when max == 0.
//   V         0..255 = max(R, G, B).
// The two divisions use 256-entry reciprocal tables (kHueRecipQ15, kSatRecipQ16).
//
// Measured worst-case error against the real-number reference (real-valued BT.601
// YUV->RGB, each channel clamped to [0, 255], textbook HSV on that real RGB) over
// all 2^24 (Y, U, V) triples, both ranges; tests/dsp/test_hsv.cpp asserts the bounds
// on the right (Vref, Dref = real-number max and max - min of RGB, 0..255):
//   V: |dV| <= 0.502 units                          bound 0.51
//   S: |dS| <= 0.51 + 241 / Vref units              bound as stated
//      measured: 0.50 (Vref = 255), 2.25 (>= 128), 3.6 (>= 64), 6.5 (>= 32);
//      S of very dark pixels is meaningless (255 * 1 / 2 jumps), gate on V.
//   H: |dH| <= 85 / Dref degrees for Dref >= 1      bound as stated
//      measured: 0.54 deg (Dref >= 128), 0.97 (>= 64), 1.8 (>= 32), 6.7 (>= 8);
//      hue has no meaning as Dref -> 0 (greys), classes gate on S and V anyway.
// The error is the rounding of R, G, B to integers (+-0.5 each); more precision
// would need wider division tables and is not needed for marker classes 20+ deg wide.
#include <cstdint>

namespace mocapi::dsp {

enum class YuvRange : uint8_t { kLimited, kFull };

inline constexpr int32_t kHuePerSextant = 256;
inline constexpr int32_t kHueSteps = 6 * kHuePerSextant;  // 1536 = 360 degrees

struct Hsv {
	uint16_t h = 0;  // 0..1535
	uint8_t s = 0;   // 0..255
	uint8_t v = 0;   // 0..255
};

struct Rgb8 {
	uint8_t r = 0;
	uint8_t g = 0;
	uint8_t b = 0;
};

// BT.601 matrix in q1_16 (Kr = 0.299, Kb = 0.114). Limited range scales luma by
// 255/219 and chroma by 255/224.
struct YuvMatrixQ16 {
	int32_t yOffset;  // 16 (limited) or 0 (full)
	int32_t cy;       // luma gain
	int32_t crv;      // R from Cr
	int32_t cgu;      // G from Cb (subtracted)
	int32_t cgv;      // G from Cr (subtracted)
	int32_t cbu;      // B from Cb
};

inline constexpr YuvMatrixQ16 kYuvLimitedQ16{
	16,
	76309,   // round(255/219 * 2^16)
	104597,  // round(2 * (1 - 0.299) * 255/224 * 2^16)
	25675,   // round(2 * (1 - 0.114) * 0.114 / 0.587 * 255/224 * 2^16)
	53279,   // round(2 * (1 - 0.299) * 0.299 / 0.587 * 255/224 * 2^16)
	132201,  // round(2 * (1 - 0.114) * 255/224 * 2^16)
};
inline constexpr YuvMatrixQ16 kYuvFullQ16{
	0,
	65536,   // 1 * 2^16
	91881,   // round(1.402 * 2^16)
	22553,   // round(2 * (1 - 0.114) * 0.114 / 0.587 * 2^16)
	46802,   // round(2 * (1 - 0.299) * 0.299 / 0.587 * 2^16)
	116130,  // round(1.772 * 2^16)
};

[[nodiscard]] constexpr const YuvMatrixQ16 &yuvMatrix(YuvRange range) {
	return range == YuvRange::kFull ? kYuvFullQ16 : kYuvLimitedQ16;
}

namespace detail {

struct RecipTable {
	uint32_t v[256];
};

// kHueRecipQ15[d] = round(256 * 2^15 / d) = round(2^23 / d); [0] = 0 (greys).
constexpr RecipTable makeHueRecip() {
	RecipTable t{};
	for (uint32_t d = 1; d < 256; ++d)
		t.v[d] = ((uint32_t{1} << 23) + d / 2) / d;
	return t;
}
// kSatRecipQ16[m] = round(255 * 2^16 / m); [0] = 0 (black).
constexpr RecipTable makeSatRecip() {
	RecipTable t{};
	for (uint32_t m = 1; m < 256; ++m)
		t.v[m] = ((uint32_t{255} << 16) + m / 2) / m;
	return t;
}

constexpr int32_t clamp255(int32_t x) { return x < 0 ? 0 : (x > 255 ? 255 : x); }

} // namespace detail

inline constexpr detail::RecipTable kHueRecipQ15 = detail::makeHueRecip();
inline constexpr detail::RecipTable kSatRecipQ16 = detail::makeSatRecip();

// Scaling and overflow: y, u, v are 0..255; terms are q1_16 products:
// |cy * (y - 16)| <= 76309 * 239 < 2^25 and |cbu * (u - 128)| <= 132201 * 128 < 2^25,
// so every sum stays below 2^26. Rounded with + 2^15 then >> 16 (arithmetic, i.e.
// round half up), then clamped to 0..255.
[[nodiscard]] constexpr Rgb8 rgbFromYuv(int32_t y, int32_t u, int32_t v, const YuvMatrixQ16 &m) {
	const int32_t yt = m.cy * (y - m.yOffset) + (1 << 15);
	const int32_t du = u - 128;
	const int32_t dv = v - 128;
	const int32_t r = (yt + m.crv * dv) >> 16;
	const int32_t g = (yt - m.cgu * du - m.cgv * dv) >> 16;
	const int32_t b = (yt + m.cbu * du) >> 16;
	return Rgb8{static_cast<uint8_t>(detail::clamp255(r)), static_cast<uint8_t>(detail::clamp255(g)),
		    static_cast<uint8_t>(detail::clamp255(b))};
}

namespace detail {

// Hue sextant from the channel order, code = (r >= g) | (g >= b) << 1 | (b >= r) << 2:
// h = base + f (rising) or base - f (falling), f = 256 * (mid - min) / (max - min).
// Code 0 cannot occur (r < g < b < r); code 7 is grey (f = 0).
struct SextantTable {
	int16_t base[8];
	int16_t sign[8];  // 0 = +f, -1 = -f
};
inline constexpr SextantTable kSextant{
	//  -    R>B>G  G>=R>B  R>=G>=B  B>G>R  B>=R>=G  G>=B>=R  grey
	{0, 6 * kHuePerSextant, 2 * kHuePerSextant, 0, 4 * kHuePerSextant, 4 * kHuePerSextant,
	 2 * kHuePerSextant, 0},
	{0, -1, -1, 0, -1, 0, 0, 0},
};

} // namespace detail

// Scaling and overflow: r, g, b 0..255. Hue: f = ((mid - min) * kHueRecipQ15[delta]
// + 2^14) >> 15 with (mid - min) <= delta <= 255 and the table <= 2^23, so the
// product < 2^31; f is 0..256. h = base +- f lies in [0, 1536): the one falling
// sextant ending at 1536 (R > B > G) has mid > min, hence f >= 1. Saturation:
// delta <= 255, kSatRecipQ16 <= 255 * 2^16, product < 2^32 unsigned.
// Branch-free (flat selects and a table indexed by the channel order): random
// colours would make a branch mispredict half the time.
[[nodiscard]] constexpr Hsv hsvFromRgb(int32_t r, int32_t g, int32_t b) {
	const int32_t gbMax = g > b ? g : b;
	const int32_t gbMin = g < b ? g : b;
	const int32_t mx = r > gbMax ? r : gbMax;
	const int32_t mn = r < gbMin ? r : gbMin;
	const int32_t delta = mx - mn;
	const int32_t mid = r + g + b - mx - mn;
	const uint32_t code = static_cast<uint32_t>(r >= g) | static_cast<uint32_t>(g >= b) << 1 |
			      static_cast<uint32_t>(b >= r) << 2;
	const int32_t f = ((mid - mn) * static_cast<int32_t>(kHueRecipQ15.v[delta]) + (1 << 14)) >> 15;
	const int32_t sgn = detail::kSextant.sign[code];
	const int32_t h = detail::kSextant.base[code] + ((f ^ sgn) - sgn);
	const uint32_t s = (static_cast<uint32_t>(delta) * kSatRecipQ16.v[mx] + (1u << 15)) >> 16;
	return Hsv{static_cast<uint16_t>(h), static_cast<uint8_t>(s), static_cast<uint8_t>(mx)};
}

// The per-pixel function: 8-bit Y'CbCr to the internal HSV scale above.
[[nodiscard]] constexpr Hsv hsvFromYuv(uint8_t y, uint8_t u, uint8_t v,
				       YuvRange range = YuvRange::kLimited) {
	const Rgb8 c = rgbFromYuv(y, u, v, yuvMatrix(range));
	return hsvFromRgb(c.r, c.g, c.b);
}

// Degrees (integer, 0..360) to internal hue steps: round(deg * 1536 / 360) =
// round(deg * 64 / 15); 360 maps to 1536 (callers wrap or clamp).
[[nodiscard]] constexpr int32_t hueFromDeg(int32_t deg) { return (deg * 64 + 7) / 15; }

} // namespace mocapi::dsp
