// One Euro filter in fixed point (formulas and defaults in one_euro.hpp).
#include "dsp/one_euro.hpp"

#include "dsp/geometry.hpp"

namespace mocapi::dsp {

namespace {

// tau in microseconds, q16: tau = 1e6 / (2 pi fc) = (1e6 * 2^16 / (2 pi)) * 2^16 / fcQ16.
constexpr int64_t kTauNumer = 10430378350;  // round(1e6 * 2^16 / (2 pi))
constexpr int64_t kMaxVelQ16 = INT32_MAX;   // velocity clamp, 32767 mm/s

// x + alpha (target - x). Scaling and overflow: |target - x| < 2^33, alpha <= 2^30 -> < 2^63.
int64_t blend(int64_t x, int64_t target, int32_t alphaQ30)
{
	return x + roundShift(int64_t{alphaQ30} * (target - x), kQ30);
}

} // namespace

// Scaling and overflow: fc in [655, 65536000] (q16) so tau q16 = kTauNumer * 2^16 / fc is
// in [1.0e4, 1.0e12] (< 2^40); dt q16 <= 250000 * 2^16 < 2^34; alpha = dt / (dt + tau) by an
// exact long division into q30 (<= 2^30).
int32_t oneEuroAlphaQ30(int32_t fcHzQ16, uint64_t dtUs)
{
	const int64_t fc = clamp64(fcHzQ16, kOneEuroMinHzQ16, kOneEuroMaxHzQ16);
	const int64_t dt = int64_t(dtUs > kOneEuroMaxGapUs ? kOneEuroMaxGapUs : dtUs) << 16;
	int64_t tau = 0, alpha = 0;
	if (!divShiftRound(kTauNumer, fc, 16, &tau) || !divShiftRound(dt, dt + tau, kQ30, &alpha))
		return kOneQ30;
	return int32_t(alpha);
}

// Scaling and overflow: positions q16 (|x| < 2^31), differences < 2^32; raw velocity
// (x - x^) * 1e6 / dt < 2^52, clamped to +-2^31 (q16 mm/s); |dx^|^2 < 3 * 2^62 (uint64);
// beta * |dx^| < 2^31 * 2^32 as uint64, >> 16 then clamped to the cutoff range.
Vec3Mm OneEuro3::filter(const Vec3Mm &xMmQ16, uint64_t tUs)
{
	if (!params_.enabled) {
		primed_ = false;
		return xMmQ16;
	}
	if (!primed_ || tUs < lastUs_ || tUs - lastUs_ > kOneEuroMaxGapUs) {
		primed_ = true;
		lastUs_ = tUs;
		x_ = xMmQ16;
		dx_ = {};
		return x_;
	}
	const uint64_t dtUs = tUs - lastUs_;
	if (dtUs == 0)
		return x_;
	lastUs_ = tUs;
	const int64_t dt = int64_t(dtUs);

	const int64_t xs[3] = {xMmQ16.x, xMmQ16.y, xMmQ16.z};
	int64_t xh[3] = {x_.x, x_.y, x_.z};
	int64_t dxh[3] = {dx_.x, dx_.y, dx_.z};
	const int32_t alphaD = oneEuroAlphaQ30(params_.dCutoffHzQ16, dtUs);
	uint64_t speed2 = 0;
	for (int i = 0; i < 3; ++i) {
		const int64_t raw = clamp64(roundDiv((xs[i] - xh[i]) * 1000000, dt), -kMaxVelQ16, kMaxVelQ16);
		dxh[i] = blend(dxh[i], raw, alphaD);
		speed2 += uint64_t(dxh[i] * dxh[i]);
	}
	const uint64_t speed = isqrt64(speed2);  // mm/s q16
	const uint64_t beta = params_.betaQ16 > 0 ? uint64_t(params_.betaQ16) : 0;
	const uint64_t boost = (beta * speed) >> 16;
	const int64_t fc = clamp64(int64_t{params_.minCutoffHzQ16} + int64_t(boost > uint64_t(kOneEuroMaxHzQ16) ? kOneEuroMaxHzQ16 : boost),
				   kOneEuroMinHzQ16, kOneEuroMaxHzQ16);
	const int32_t alpha = oneEuroAlphaQ30(int32_t(fc), dtUs);
	for (int i = 0; i < 3; ++i)
		xh[i] = blend(xh[i], xs[i], alpha);
	x_ = {sat32(xh[0]), sat32(xh[1]), sat32(xh[2])};
	dx_ = {sat32(dxh[0]), sat32(dxh[1]), sat32(dxh[2])};
	return x_;
}

} // namespace mocapi::dsp
