#pragma once
// Fixed-point conventions for all of dsp/.
//
// Format names: qI_F is a two's-complement (or unsigned, where the type says so)
// integer holding a value scaled by 2^F, with I integer bits and F fraction bits,
// the sign bit excluded. q15 alone means q0_15 (int16_t), q30 means q1_30 (int32_t)
// and q16_16 means q15_16 in an int32_t (15 integer bits + sign) unless stated.
//
// Rules of the house:
//  - No floating point in dsp/: the portable sources compile with -mgeneral-regs-only.
//    Constants are written as integers next to their derivation, e.g.
//    `constexpr int32_t kHalfQ16 = 32768; // round(0.5 * 2^16)`.
//  - Every kernel states its scaling and overflow bounds in a comment.
//  - Right shifts of negative values are arithmetic (C++20 guarantees it).
//  - Rounding is round-half-away-from-zero unless a function says otherwise.
#include <cstdint>

namespace mocapi::dsp {

inline constexpr int kQ16 = 16;  // fraction bits of q16_16
inline constexpr int kQ30 = 30;  // fraction bits of q1_30
inline constexpr int32_t kOneQ16 = 1 << kQ16;
inline constexpr int32_t kOneQ30 = 1 << kQ30;

// Rounding right shift of a signed 64-bit value by s (1 <= s <= 62), half away from zero.
[[nodiscard]] constexpr int64_t roundShift(int64_t v, int s) {
	const int64_t half = int64_t{1} << (s - 1);
	return v >= 0 ? (v + half) >> s : -((-v + half) >> s);
}

// Rounding signed division, half away from zero. d != 0; |n| + |d|/2 must fit int64.
[[nodiscard]] constexpr int64_t roundDiv(int64_t n, int64_t d) {
	const bool neg = (n < 0) != (d < 0);
	const uint64_t un = n < 0 ? uint64_t(-n) : uint64_t(n);
	const uint64_t ud = d < 0 ? uint64_t(-d) : uint64_t(d);
	const uint64_t q = (un + ud / 2) / ud;
	return neg ? -int64_t(q) : int64_t(q);
}

// Saturating narrowing to int32 (any format: the value is clamped, not rescaled).
[[nodiscard]] constexpr int32_t sat32(int64_t v)
{
	return v > INT32_MAX ? INT32_MAX : (v < INT32_MIN ? INT32_MIN : static_cast<int32_t>(v));
}

// |v| for v > INT64_MIN.
[[nodiscard]] constexpr int64_t abs64(int64_t v) { return v < 0 ? -v : v; }

// v clamped to [lo, hi] (lo <= hi).
[[nodiscard]] constexpr int64_t clamp64(int64_t v, int64_t lo, int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Product of two qX_F values in q(F) with rounding: (a * b) >> F.
// Overflow: the 64-bit product must fit, i.e. |a*b| < 2^63.
[[nodiscard]] constexpr int64_t mulQ(int64_t a, int64_t b, int fracBits) {
	return roundShift(a * b, fracBits);
}

// Number of significant bits of v: 0 for 0, 64 - (leading zeros) otherwise.
[[nodiscard]] constexpr int bitLength(uint64_t v) { return v == 0 ? 0 : 64 - __builtin_clzll(v); }

// floor(sqrt(v)), bit by bit (32 iterations at most): the reference isqrt64 is checked
// against (tests/geometry), and the table below is made with.
[[nodiscard]] constexpr uint32_t isqrt64Serial(uint64_t v) {
	uint64_t res = 0;
	uint64_t bit = uint64_t{1} << 62;
	while (bit > v)
		bit >>= 2;
	while (bit != 0) {
		if (v >= res + bit) {
			v -= res + bit;
			res = (res >> 1) + bit;
		} else {
			res >>= 1;
		}
		bit >>= 2;
	}
	return static_cast<uint32_t>(res);
}

// Seeds of isqrt64: entry i - 64 (i = 64..255, the top 8 bits of a value normalised to
// [2^62, 2^64)) is ceil(sqrt((i + 1) * 2^22)) = ceil(sqrt(i + 1) * 2^11) <= 2^15.
struct IsqrtSeeds {
	uint16_t v[192] = {};
	constexpr IsqrtSeeds() {
		for (int i = 64; i < 256; ++i) {
			const uint64_t n = uint64_t(i + 1) << 22;
			const uint64_t r = isqrt64Serial(n);
			v[i - 64] = static_cast<uint16_t>(r * r < n ? r + 1 : r);
		}
	}
};
inline constexpr IsqrtSeeds kIsqrtSeeds{};

// floor(sqrt(v)) for any uint64_t, integer only, equal to isqrt64Serial for every v.
// A seed x0 >= sqrt(v) from the top 8 bits (within 0.8 %), two Newton steps
// x <- floor((x + floor(v / x)) / 2), which never go below floor(sqrt(v)) (AM-GM) and leave
// x within 3 of it, then a decrement while x^2 > v.
// Scaling and overflow: w = v << sh (sh even) in [2^62, 2^64); the seed T * 2^17 < 2^32
// bounds sqrt(w) from above, and shifted back by sh / 2 (rounding up) sqrt(v); x <= 2^32, so
// x + v / x < 2^33; x is clamped to 2^32 - 1 (floor(sqrt(v)) always is) before squaring.
[[nodiscard]] constexpr uint32_t isqrt64(uint64_t v) {
	if (v == 0)
		return 0;
	const int sh = __builtin_clzll(v) & ~1;
	const uint64_t w = v << sh;
	const uint64_t seed = uint64_t{kIsqrtSeeds.v[(w >> 56) - 64]} << 17;
	const int down = sh >> 1;
	uint64_t x = (seed + (uint64_t{1} << down) - 1) >> down;
	x = (x + v / x) >> 1;
	x = (x + v / x) >> 1;
	if (x > 0xFFFFFFFFu)
		x = 0xFFFFFFFFu;
	while (x * x > v)
		--x;
	return static_cast<uint32_t>(x);
}

// Scales the n-vector v (n <= 4, |v[i]| < 2^62, any one format) to unit length in q1_30,
// writing n components to out; a zero vector gives zeros. Rounded to nearest throughout.
// Scaling and overflow: v is block-shifted so its largest component is in [2^30, 2^31)
// (2^-31 relative precision whatever its size); the squared norm is then < 4 * 2^62 = 2^64
// (uint64), the rounded root fits, and the quotient numerator c * 2^30 < 2^61.
inline void unitBlockQ30(const int64_t *v, int n, int32_t *out)
{
	int64_t m = 0;
	for (int i = 0; i < n; ++i) {
		const int64_t a = abs64(v[i]);
		m = a > m ? a : m;
	}
	if (m == 0) {
		for (int i = 0; i < n; ++i)
			out[i] = 0;
		return;
	}
	// The least shift with m >> shift < 2^31, the least up with m << up >= 2^30.
	const int bits = bitLength(uint64_t(m));
	const int shift = bits > 31 ? bits - 31 : 0;
	const int up = bits < 31 ? 31 - bits : 0;
	int64_t c[4];
	uint64_t n2 = 0;
	for (int i = 0; i < n; ++i) {
		c[i] = shift > 0 ? roundShift(v[i], shift) : v[i] * (int64_t{1} << up);
		n2 += uint64_t(c[i] * c[i]);  // each < 2^62
	}
	uint64_t len = isqrt64(n2);
	if (n2 - len * len > len)  // round the root to nearest: (len + 1/2)^2 = len^2 + len + 1/4
		++len;
	for (int i = 0; i < n; ++i)
		out[i] = int32_t(roundDiv(c[i] * kOneQ30, int64_t(len)));
}

// Three-vector of int32 in the q format its Unit names. Positions and unit directions are
// distinct types: passing one where the other is expected does not compile, and a conversion
// between them is always spelled out (unitVectorQ30, geometry.hpp).
template <typename Unit>
struct Vec3 {
	int32_t x = 0;
	int32_t y = 0;
	int32_t z = 0;
};
struct MmQ16 {};   // world mm in q15_16 (+-32768 mm): positions, offsets, velocities (mm/s q15_16)
struct UnitQ30 {}; // a unit direction in q1_30
using Vec3Mm = Vec3<MmQ16>;
using Vec3Dir = Vec3<UnitQ30>;

} // namespace mocapi::dsp
