#pragma once
// Small 3D helpers on mm q15_16 points and q1_30 ray directions, shared by the tracker stages.
//
// Scaling and overflow: every coordinate difference is taken in int64 and clamped to +-2^30
// (16384 mm) before it is squared or multiplied by a q1_30 direction, so a squared 3D norm
// stays below 3 * 2^60 < 2^62 and a dot product with a direction below 3 * 2^60.
#include <cstdint>

#include "dsp/fixed.hpp"
#include "dsp/geometry.hpp"

namespace mocapi::dsp {

// A coordinate difference (mm q15_16) clamped to +-2^30.
[[nodiscard]] constexpr int64_t clampDiff(int64_t d)
{
	constexpr int64_t lim = int64_t{1} << 30;
	return clamp64(d, -lim, lim);
}

// |a - b| in the inputs' format (mm q15_16).
[[nodiscard]] inline int32_t dist3(const Vec3Mm &a, const Vec3Mm &b)
{
	const int64_t dx = clampDiff(int64_t{a.x} - b.x);
	const int64_t dy = clampDiff(int64_t{a.y} - b.y);
	const int64_t dz = clampDiff(int64_t{a.z} - b.z);
	return static_cast<int32_t>(isqrt64(static_cast<uint64_t>(dx * dx + dy * dy + dz * dz)));
}

// Signed distance along the ray from its origin to the foot of p, mm q15_16.
[[nodiscard]] inline int64_t rayParam(const RayQ &r, const Vec3Mm &p)
{
	const int64_t dx = clampDiff(int64_t{p.x} - r.originMmQ16.x);
	const int64_t dy = clampDiff(int64_t{p.y} - r.originMmQ16.y);
	const int64_t dz = clampDiff(int64_t{p.z} - r.originMmQ16.z);
	return roundShift(dx * r.dirQ30.x + dy * r.dirQ30.y + dz * r.dirQ30.z, kQ30);
}

// origin + t dir, t in mm q15_16 (t <= 0 gives the origin).
[[nodiscard]] inline Vec3Mm pointAt(const RayQ &r, int64_t t)
{
	if (t < 0)
		t = 0;
	return {sat32(r.originMmQ16.x + roundShift(t * r.dirQ30.x, kQ30)),
		sat32(r.originMmQ16.y + roundShift(t * r.dirQ30.y, kQ30)),
		sat32(r.originMmQ16.z + roundShift(t * r.dirQ30.z, kQ30))};
}

// Point of the ray closest to p (never behind the origin).
[[nodiscard]] inline Vec3Mm closestOnRay(const RayQ &r, const Vec3Mm &p) { return pointAt(r, rayParam(r, p)); }

} // namespace mocapi::dsp
