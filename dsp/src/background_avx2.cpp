// The exposure compensation's samples of a packed 4:2:2 row, AVX2 twin of
// gainSamplesPackedPortable (background.cpp; gain_samples.hpp): eight samples a step, from
// plain loads and shuffles (the samples sit at regular places in the row), no gathers.
#include <immintrin.h>

#include "dsp/gain_samples.hpp"

namespace mocapi::dsp {

namespace {

// ceil(2^28 / d) for d = kMinStored .. 1023 (entries below unused). For 0 <= n < 2^18 and
// those d, floor(n * m / 2^28) = floor(n / d) exactly: m d = 2^28 + e with 0 <= e < d, so
// n m / 2^28 = n / d + n e / (d 2^28), and n e < 2^18 * 2^10 = 2^28 keeps the excess below
// 1 / d, less than the distance from n / d up to the next integer.
constexpr int32_t kRecipBits = 28;
constexpr int32_t kMaxDivisor = 1023; // R', G', B' are at most 534 (gain::rgbOf)
struct Reciprocals {
	int32_t v[kMaxDivisor + 1] = {};
	constexpr Reciprocals()
	{
		for (int32_t d = gain::kMinStored; d <= kMaxDivisor; ++d)
			v[d] = ((int32_t{1} << kRecipBits) + d - 1) / d;
	}
};
constexpr Reciprocals kRecip{};

// R', G', B' of gain::rgbOf in 32-bit lanes.
struct RgbLanes {
	__m256i r, g, b;
};
inline RgbLanes rgbLanes(__m256i y, __m256i u, __m256i v)
{
	const __m256i c =
	    _mm256_mullo_epi32(_mm256_sub_epi32(y, _mm256_set1_epi32(16)), _mm256_set1_epi32(298));
	const __m256i d = _mm256_sub_epi32(u, _mm256_set1_epi32(128));
	const __m256i e = _mm256_sub_epi32(v, _mm256_set1_epi32(128));
	const __m256i c128 = _mm256_add_epi32(c, _mm256_set1_epi32(128));
	const __m256i r = _mm256_add_epi32(c128, _mm256_mullo_epi32(e, _mm256_set1_epi32(409)));
	const __m256i g =
	    _mm256_sub_epi32(c128, _mm256_add_epi32(_mm256_mullo_epi32(d, _mm256_set1_epi32(100)),
						    _mm256_mullo_epi32(e, _mm256_set1_epi32(208))));
	const __m256i b = _mm256_add_epi32(c128, _mm256_mullo_epi32(d, _mm256_set1_epi32(516)));
	return {_mm256_srai_epi32(r, 8), _mm256_srai_epi32(g, 8), _mm256_srai_epi32(b, 8)};
}

// gain::addRatio's bin for eight (f, s), plus base (the channel's first bin): the quotient
// f * 256 / s (f > 0, s >= kMinStored: truncation is floor) as a reciprocal product in 64-bit
// lanes, even and odd lanes apart, the eight reciprocals read as scalars (an AVX2 gather is
// microcoded on AMD's cores and was the slower way here); lanes with f <= 0, s < kMinStored or the
// ratio outside the gain range get the dump bin. Scaling and overflow: 0 < f <= 534 -> n < 2^18; m
// <= 2^23 + 1; n m < 2^42; the quotient < 2^14, so its odd lanes shifted left by 4 (= right by 28,
// into the high half) fit.
inline __m256i binLanes(__m256i f, __m256i s, int32_t base)
{
	const __m256i valid =
	    _mm256_and_si256(_mm256_cmpgt_epi32(s, _mm256_set1_epi32(gain::kMinStored - 1)),
			     _mm256_cmpgt_epi32(f, _mm256_setzero_si256()));
	const __m256i sc =
	    _mm256_min_epi32(_mm256_max_epi32(s, _mm256_set1_epi32(gain::kMinStored)),
			     _mm256_set1_epi32(kMaxDivisor));
	alignas(32) int32_t si[8];
	_mm256_store_si256(reinterpret_cast<__m256i *>(si), sc);
	const __m256i m =
	    _mm256_setr_epi32(kRecip.v[si[0]], kRecip.v[si[1]], kRecip.v[si[2]], kRecip.v[si[3]],
			      kRecip.v[si[4]], kRecip.v[si[5]], kRecip.v[si[6]], kRecip.v[si[7]]);
	const __m256i n = _mm256_slli_epi32(f, 8);
	const __m256i even = _mm256_srli_epi64(_mm256_mul_epu32(n, m), kRecipBits);
	const __m256i odd = _mm256_slli_epi64(
	    _mm256_mul_epu32(_mm256_srli_epi64(n, 32), _mm256_srli_epi64(m, 32)), 32 - kRecipBits);
	const __m256i q =
	    _mm256_sub_epi32(_mm256_blend_epi32(even, odd, 0xAA), _mm256_set1_epi32(kGainMinQ8));
	const __m256i inRange =
	    _mm256_and_si256(_mm256_cmpgt_epi32(q, _mm256_set1_epi32(-1)),
			     _mm256_cmpgt_epi32(_mm256_set1_epi32(gain::kDumpBin), q));
	const __m256i bin = _mm256_blendv_epi8(_mm256_set1_epi32(gain::kDumpBin), q,
					       _mm256_and_si256(valid, inRange));
	return _mm256_add_epi32(bin, _mm256_set1_epi32(base));
}

} // namespace

// Sample j is column c = kGainSampleStep / 2 + 8 j: the frame's bytes of a sample are the
// 32-bit word at the lowest of fy, fu, fv plus 2c = 8 + 16 j (its Y, U, V are bytes 0..3 of
// that word: fy, fu, fv differ by at most 3 in both packed orders), dword 2 of the 16 bytes
// from 16 j; the model's Y is byte 0 of the word at by + 4 + 8 j, dword 1 of the 8 bytes from
// 8 j, and its U, V bytes 0 and 1 of the word at buv + 4 + 8 j. So a step of eight samples is
// eight 16-byte loads of the frame and two 32-byte loads of each model row, and shuffles put
// sample j0 + {0, 1, 4, 5, 2, 3, 6, 7} in lanes 0..7 of all three (the order does not matter
// to the histogram, only that the lanes agree). No gathers: AMD's cores run them as
// microcode, slower than these loads. The loads reach 7 bytes past sample j0 + 7's frame
// word and 3 past its model bytes, short of sample j0 + 8's bytes, which the portable kernel
// reads: hence j + 9 <= total. All of it lies within the row from its first byte (c >= 4).
int32_t gainSamplesPackedAvx2(const uint8_t *fy, const uint8_t *fu, const uint8_t *fv,
			      const uint8_t *by, const uint8_t *buv, int32_t width, int32_t *hist)
{
	static_assert(kGainSampleStep == 8 && kGainSampleStep / 2 >= 3);
	const uint8_t *f0 = fy < fu ? (fy < fv ? fy : fv) : (fu < fv ? fu : fv);
	const __m256i shY = _mm256_set1_epi32(static_cast<int32_t>(8 * (fy - f0)));
	const __m256i shU = _mm256_set1_epi32(static_cast<int32_t>(8 * (fu - f0)));
	const __m256i shV = _mm256_set1_epi32(static_cast<int32_t>(8 * (fv - f0)));
	const __m256i low = _mm256_set1_epi32(0xFF);
	const int32_t total =
	    width > kGainSampleStep / 2
		? (width - kGainSampleStep / 2 + kGainSampleStep - 1) / kGainSampleStep
		: 0;
	int32_t j = 0;
	alignas(32) int32_t bins[24];
	for (; j + 9 <= total; j += 8) {
		// Frame: lanes of 128 bits hold samples (lo, hi) at dword 2; unpacking the high
		// halves of two such pairs and keeping dwords 0 and 2 of each gives the order
		// above.
		const uint8_t *fj = f0 + 2 * kGainSampleStep * int64_t{j};
		auto pair = [fj](int32_t lo, int32_t hi) {
			return _mm256_loadu2_m128i(reinterpret_cast<const __m128i *>(fj + 16 * hi),
						   reinterpret_cast<const __m128i *>(fj + 16 * lo));
		};
		const __m256i fa = _mm256_unpackhi_epi64(pair(0, 2), pair(1, 3));
		const __m256i fb = _mm256_unpackhi_epi64(pair(4, 6), pair(5, 7));
		const __m256i fw = _mm256_castps_si256(
		    _mm256_shuffle_ps(_mm256_castsi256_ps(fa), _mm256_castsi256_ps(fb), 0x88));
		// Model: dwords 1 and 3 of each 128-bit lane of two 32-byte loads.
		auto model = [j](const uint8_t *m) {
			const uint8_t *mj = m + kGainSampleStep * int64_t{j};
			return _mm256_castps_si256(_mm256_shuffle_ps(
			    _mm256_castsi256_ps(
				_mm256_loadu_si256(reinterpret_cast<const __m256i *>(mj))),
			    _mm256_castsi256_ps(
				_mm256_loadu_si256(reinterpret_cast<const __m256i *>(mj + 32))),
			    0xDD));
		};
		const __m256i yw = model(by), cw = model(buv);
		const RgbLanes f = rgbLanes(_mm256_and_si256(_mm256_srlv_epi32(fw, shY), low),
					    _mm256_and_si256(_mm256_srlv_epi32(fw, shU), low),
					    _mm256_and_si256(_mm256_srlv_epi32(fw, shV), low));
		const RgbLanes s = rgbLanes(_mm256_and_si256(yw, low), _mm256_and_si256(cw, low),
					    _mm256_and_si256(_mm256_srli_epi32(cw, 8), low));
		_mm256_store_si256(reinterpret_cast<__m256i *>(bins), binLanes(f.r, s.r, 0));
		_mm256_store_si256(reinterpret_cast<__m256i *>(bins + 8),
				   binLanes(f.g, s.g, kGainBinCount));
		_mm256_store_si256(reinterpret_cast<__m256i *>(bins + 16),
				   binLanes(f.b, s.b, 2 * kGainBinCount));
		for (int k = 0; k < 24; ++k)
			++hist[bins[k]];
	}
	for (; j < total; ++j) {
		const int32_t c = kGainSampleStep / 2 + kGainSampleStep * j;
		const gain::Rgb s = gain::rgbOf(by[c], buv[c], buv[c + 1]);
		const gain::Rgb f = gain::rgbOf(fy[2 * c], fu[2 * c], fv[2 * c]);
		gain::addRatio(hist, f.r, s.r);
		gain::addRatio(hist + kGainBinCount, f.g, s.g);
		gain::addRatio(hist + 2 * kGainBinCount, f.b, s.b);
	}
	return total;
}

} // namespace mocapi::dsp
