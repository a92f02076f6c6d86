// Unit quaternions in q1_30 (conventions in quat.hpp).
#include "dsp/quat.hpp"

#include "dsp/geometry.hpp"

namespace mocapi::dsp {

namespace {

// Unit quaternion along a 4-vector of int64 in any one format (|component| < 2^62).
QuatQ30 unit4(const int64_t v[4])
{
	int32_t c[4];
	unitBlockQ30(v, 4, c);
	if (c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0)
		return QuatQ30{};  // a zero 4-vector is the identity
	return QuatQ30{c[0], c[1], c[2], c[3]};
}

// CORDIC arctangent table: kAtanQ30[i] = round(atan(2^-i) * 2^30).
constexpr int32_t kAtanQ30[31] = {843314857, 497837829, 263043837, 133525159, 67021687, 33543516, 16775851,
				   8388437,   4194283,   2097149,   1048576,   524288,   262144,   131072,
				   65536,     32768,     16384,     8192,      4096,     2048,     1024,
				   512,       256,       128,       64,        32,       16,       8,
				   4,         2,         1};

// atan2(y, x) for x >= 0, y >= 0, in radians q1_30 (range [0, pi/2]).
// CORDIC vectoring, 31 micro-rotations: the residual angle after step i is below atan(2^-i),
// so the error is about 2^-30 (last step) + 31 * 2^-31 (table rounding) < 2e-8 rad.
// Scaling and overflow: inputs < 2^31 are shifted up to <= 2^60; the CORDIC gain 1.647 and
// the initial sqrt(2) keep |x|, |y| < 2^62.
int64_t atan2PositiveQ30(int64_t y, int64_t x)
{
	if (x == 0 && y == 0)
		return 0;
	int64_t m = x > y ? x : y;
	int up = 0;
	while ((m << up) < (int64_t{1} << 59))
		++up;
	int shift = 0;
	while ((m >> shift) >= (int64_t{1} << 60))
		++shift;
	x = shift > 0 ? x >> shift : x << up;
	y = shift > 0 ? y >> shift : y << up;
	int64_t angle = 0;
	for (int i = 0; i < 31; ++i) {
		const int64_t xs = x >> i, ys = y >> i;
		if (y > 0) {
			x += ys;
			y -= xs;
			angle += kAtanQ30[i];
		} else if (y < 0) {
			x -= ys;
			y += xs;
			angle -= kAtanQ30[i];
		}
	}
	return angle;
}

} // namespace

// Scaling and overflow: q1_30 products q60, four of them < 2^62 for |a|, |b| <= 1.
QuatQ30 quatMul(const QuatQ30 &a, const QuatQ30 &b)
{
	const int64_t aw = a.w, ax = a.x, ay = a.y, az = a.z;
	QuatQ30 r;
	r.w = sat32(roundShift(aw * b.w - ax * b.x - ay * b.y - az * b.z, kQ30));
	r.x = sat32(roundShift(aw * b.x + ax * b.w + ay * b.z - az * b.y, kQ30));
	r.y = sat32(roundShift(aw * b.y - ax * b.z + ay * b.w + az * b.x, kQ30));
	r.z = sat32(roundShift(aw * b.z + ax * b.y - ay * b.x + az * b.w, kQ30));
	return r;
}

QuatQ30 quatConj(const QuatQ30 &q)
{
	return {q.w, -q.x, -q.y, -q.z};
}

QuatQ30 quatNormalize(const QuatQ30 &q)
{
	const int64_t v[4] = {q.w, q.x, q.y, q.z};
	return unit4(v);
}

// v' = R(q) v with the rotation matrix of the unit quaternion q.
// Scaling and overflow: R entries q30 (|R_ij| <= 1, made from q60 products < 2^62);
// R_ij v_j < 2^61, the sum of three < 2^63; the result saturates to int32 (a rotation keeps
// |v|, so it only can when |v| is already near 2^31).
template <typename Unit>
Vec3<Unit> quatRotate(const QuatQ30 &q, const Vec3<Unit> &v)
{
	const int64_t w = q.w, x = q.x, y = q.y, z = q.z;
	const int64_t xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z, wx = w * x,
		      wy = w * y, wz = w * z;
	const int64_t R[3][3] = {
		{kOneQ30 - roundShift(2 * (yy + zz), kQ30), roundShift(2 * (xy - wz), kQ30), roundShift(2 * (xz + wy), kQ30)},
		{roundShift(2 * (xy + wz), kQ30), kOneQ30 - roundShift(2 * (xx + zz), kQ30), roundShift(2 * (yz - wx), kQ30)},
		{roundShift(2 * (xz - wy), kQ30), roundShift(2 * (yz + wx), kQ30), kOneQ30 - roundShift(2 * (xx + yy), kQ30)},
	};
	Vec3<Unit> r;
	r.x = sat32(roundShift(R[0][0] * v.x + R[0][1] * v.y + R[0][2] * v.z, kQ30));
	r.y = sat32(roundShift(R[1][0] * v.x + R[1][1] * v.y + R[1][2] * v.z, kQ30));
	r.z = sat32(roundShift(R[2][0] * v.x + R[2][1] * v.y + R[2][2] * v.z, kQ30));
	return r;
}
template Vec3Mm quatRotate(const QuatQ30 &q, const Vec3Mm &v);
template Vec3Dir quatRotate(const QuatQ30 &q, const Vec3Dir &v);

// q = normalise(1 + a.b, a x b) for unit a, b, computed through s = a + b:
//   1 + a.b = |s|^2 / 2 and a x b = a x s.
// Near a.b = -1 both are tiny; through s they keep their relative precision (s is the exact
// sum of the quantised unit vectors), where 1 + a.b formed directly would lose ~2^-29 absolute.
// Antiparallel (every component of s below 2^-26, i.e. within 2.6e-8 rad of pi; a few LSB
// is the quantisation noise of s): (0, axis) with axis the part of the
// hint's axis perpendicular to a, or, without a usable hint, the fixed choice
// axis = unit(a x e), e the world axis least aligned with a (x before y before z on ties);
// for a = (0, -1, 0) that is (0, 0, 1).
// Scaling and overflow: a, b q30 unit (|.| <= 1 + 2^-29); s q30 < 2^31 per component;
// |s|^2 q60 <= 4 * 2^60 (a norm bound); a x s q60 < 2^62; then unit4.
QuatQ30 shortestArcOfUnits(const Vec3Dir &a, const Vec3Dir &b, const QuatQ30 *hint)
{
	if ((a.x == 0 && a.y == 0 && a.z == 0) || (b.x == 0 && b.y == 0 && b.z == 0))
		return QuatQ30{};
	const int64_t s[3] = {int64_t{a.x} + b.x, int64_t{a.y} + b.y, int64_t{a.z} + b.z};
	constexpr int64_t kAntiQ30 = int64_t{1} << 4;  // round(2^-26 * 2^30), 16 LSB
	if (abs64(s[0]) < kAntiQ30 && abs64(s[1]) < kAntiQ30 && abs64(s[2]) < kAntiQ30) {
		// Axis perpendicular to a: h - (h.a) a, from the hint's axis when usable.
		if (hint) {
			// p = (a x h) x a = h |a|^2 - (h.a) a: exactly perpendicular to a in integers (the
			// triple product with a repeated vanishes), even though a is only unit to 2^-30.
			// a x h q60 < 2^61 is block-shifted to c < 2^31; c x a < 2^62.
			const Vec3Dir h = unitVectorQ30(hint->x, hint->y, hint->z);
			const int64_t c60[3] = {int64_t{a.y} * h.z - int64_t{a.z} * h.y, int64_t{a.z} * h.x - int64_t{a.x} * h.z,
						int64_t{a.x} * h.y - int64_t{a.y} * h.x};
			const int64_t m = abs64(c60[0]) > abs64(c60[1]) ? (abs64(c60[0]) > abs64(c60[2]) ? abs64(c60[0]) : abs64(c60[2]))
								: (abs64(c60[1]) > abs64(c60[2]) ? abs64(c60[1]) : abs64(c60[2]));
			// Usable when at least 2^-10 of the hint's axis is perpendicular to a.
			constexpr int64_t kMinPerpQ60 = int64_t{1} << 50;  // round(2^-10 * 2^60)
			if (m >= kMinPerpQ60) {
				int shift = 0;
				while ((m >> shift) >= (int64_t{1} << 31))
					++shift;
				const int64_t c[3] = {roundShift(c60[0], shift), roundShift(c60[1], shift), roundShift(c60[2], shift)};
				const Vec3Dir ax = unitVectorQ30(c[1] * a.z - c[2] * a.y, c[2] * a.x - c[0] * a.z, c[0] * a.y - c[1] * a.x);
				return {0, ax.x, ax.y, ax.z};
			}
		}
		const int64_t ax = abs64(a.x), ay = abs64(a.y), az = abs64(a.z);
		const int64_t e[3] = {ax <= ay && ax <= az ? 1 : 0, ay < ax && ay <= az ? 1 : 0, az < ax && az < ay ? 1 : 0};
		const Vec3Dir axis = unitVectorQ30(a.y * e[2] - a.z * e[1], a.z * e[0] - a.x * e[2], a.x * e[1] - a.y * e[0]);
		return {0, axis.x, axis.y, axis.z};
	}
	const int64_t v[4] = {(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / 2, a.y * s[2] - a.z * s[1],
			      a.z * s[0] - a.x * s[2], a.x * s[1] - a.y * s[0]};
	return unit4(v);
}

// angle = 2 atan2(|xyz|, w) with q taken with w >= 0 (angle in [0, pi]); axis = xyz / |xyz|.
// The identity gives axis (1, 0, 0), angle 0. atan2 by CORDIC (error < 2e-8 rad, doubled).
// Scaling: the atan2 result in q1_30 is numerically 2 * atan2 in q2_29, so it is used as is.
AxisAngleQ toAxisAngle(const QuatQ30 &qIn)
{
	QuatQ30 q = qIn;
	if (q.w < 0)
		q = {-q.w, -q.x, -q.y, -q.z};
	AxisAngleQ r;
	const int64_t x = q.x, y = q.y, z = q.z;
	const uint64_t n2 = uint64_t(x * x) + uint64_t(y * y) + uint64_t(z * z);  // q60, < 3 * 2^60
	uint64_t s = isqrt64(n2);
	if (n2 - s * s > s)
		++s;
	if (s == 0) {
		r.axisQ30 = {kOneQ30, 0, 0};
		r.angleQ29 = 0;
		return r;
	}
	r.axisQ30 = unitVectorQ30(x, y, z);
	r.angleQ29 = int32_t(atan2PositiveQ30(int64_t(s), q.w));
	return r;
}

void armJoints(const Vec3Dir &restQ30, const Vec3Mm &shoulder, const Vec3Mm &elbow, const Vec3Mm &hand, QuatQ30 *upper,
	       QuatQ30 *fore)
{
	// Bone vectors in mm q15_16; differences of positions within +-2^30 (16 m) fit int32.
	const Vec3Mm up = {sat32(int64_t{elbow.x} - shoulder.x), sat32(int64_t{elbow.y} - shoulder.y),
			  sat32(int64_t{elbow.z} - shoulder.z)};
	const Vec3Mm fo = {sat32(int64_t{hand.x} - elbow.x), sat32(int64_t{hand.y} - elbow.y),
			  sat32(int64_t{hand.z} - elbow.z)};
	*upper = shortestArc(restQ30, up);
	// The forearm in the upper arm's frame: conj(upper) applied to the world forearm vector.
	const Vec3Mm foLocal = quatRotate(quatConj(*upper), fo);
	*fore = shortestArc(restQ30, foLocal);
}

} // namespace mocapi::dsp
