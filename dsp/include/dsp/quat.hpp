#pragma once
// Unit quaternions in fixed point for arm joint rotations.
//
// Conventions: q = (w, x, y, z), Hamilton product (i*j = k), q1_30 components.
// A vector v is rotated by q as q * (0, v) * conj(q) (active rotation, right-handed).
// Joints: upper = shortest arc taking the rest direction a onto shoulder->elbow (the
// paper's axis r = a x b, angle acos(a.b)); fore is relative to upper, so the world
// forearm direction is (q_upper * q_fore) applied to a (the paper's s and beta,
// expressed in the upper arm's frame).
#include <cstdint>

#include "dsp/fixed.hpp"
#include "dsp/geometry.hpp"
#include "dsp/pose.hpp"

namespace mocapi::dsp {

[[nodiscard]] QuatQ30 quatMul(const QuatQ30 &a, const QuatQ30 &b);
[[nodiscard]] QuatQ30 quatConj(const QuatQ30 &q);
// Unit quaternion along q (any non-zero scale; zero gives the identity), norm 1 within 2^-29.
[[nodiscard]] QuatQ30 quatNormalize(const QuatQ30 &q);
// Rotate a vector (a position or offset, or a direction; the result has its type). q must be
// unit. Through the rotation matrix (q30 entries); saturates only if |v| is near 2^31.
// Defined for Vec3Mm and Vec3Dir (quat.cpp).
template <typename Unit>
[[nodiscard]] Vec3<Unit> quatRotate(const QuatQ30 &q, const Vec3<Unit> &v);

// Shortest-arc rotation taking direction a onto direction b (any non-zero lengths; each is
// normalised first, so their q formats may differ), q = normalise(1 + a.b, a x b), no
// trigonometry. For a.b = -1 (antiparallel, within 2.6e-8 rad) the result is (0, axis) with
// axis the one perpendicular to a closest to hint's axis; without a hint (or when the hint's
// axis is within 2^-10 of a) the fixed choice axis = unit(a x e), e the world axis least
// aligned with a (x, then y, then z on ties): for rest (0, -1, 0), arm straight up, that is
// (0, 0, 1), a half turn about z. A zero a or b gives the identity.
// Accuracy (tests/geometry/test_quat.cpp): a rotated by q is within 1e-6 degrees of b.
// shortestArc of directions already unit (what shortestArc normalises its inputs to).
[[nodiscard]] QuatQ30 shortestArcOfUnits(const Vec3Dir &a, const Vec3Dir &b, const QuatQ30 *hint);
template <typename UnitA, typename UnitB>
[[nodiscard]] QuatQ30 shortestArc(const Vec3<UnitA> &a, const Vec3<UnitB> &b, const QuatQ30 *hint = nullptr)
{
	return shortestArcOfUnits(unitVectorQ30(a.x, a.y, a.z), unitVectorQ30(b.x, b.y, b.z), hint);
}

// Axis-angle form (the paper's): unit axis q1_30, angle in radians q2_29 in [0, pi].
// q and -q give the same result (w >= 0 is taken); the identity gives axis (1, 0, 0), angle 0.
// The angle is 2 atan2(|xyz|, w) by a 31-step integer CORDIC: error < 2e-8 rad (measured 9e-9).
struct AxisAngleQ {
	Vec3Dir axisQ30;
	int32_t angleQ29 = 0;
};
[[nodiscard]] AxisAngleQ toAxisAngle(const QuatQ30 &q);

// Both joints of one arm from its markers (world mm q15_16) and the rest direction (q1_30):
// upper = shortestArc(rest, elbow - shoulder), fore = shortestArc(rest, conj(upper) (hand - elbow)),
// so quatRotate(quatMul(upper, fore), rest) is the world forearm direction.
void armJoints(const Vec3Dir &restQ30, const Vec3Mm &shoulder, const Vec3Mm &elbow, const Vec3Mm &hand,
	       QuatQ30 *upper, QuatQ30 *fore);

} // namespace mocapi::dsp
