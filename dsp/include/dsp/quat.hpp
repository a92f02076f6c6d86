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
#include "dsp/pose.hpp"

namespace mocapi::dsp {

[[nodiscard]] QuatQ30 quatMul(const QuatQ30 &a, const QuatQ30 &b);
[[nodiscard]] QuatQ30 quatConj(const QuatQ30 &q);
[[nodiscard]] QuatQ30 quatNormalize(const QuatQ30 &q);
// Rotate a vector (any q format; the result has the same format).
[[nodiscard]] Vec3i quatRotate(const QuatQ30 &q, const Vec3i &v);

// Shortest-arc rotation taking direction a onto direction b (any non-zero lengths, same
// q format for both). For a.b = -1 (antiparallel) the axis is the one perpendicular to a
// closest to hint's axis, or a fixed perpendicular when hint is null.
[[nodiscard]] QuatQ30 shortestArc(const Vec3i &a, const Vec3i &b, const QuatQ30 *hint = nullptr);

// Axis-angle form (the paper's): unit axis q1_30, angle in radians q2_29 in [0, pi].
struct AxisAngleQ {
	Vec3i axisQ30;
	int32_t angleQ29 = 0;
};
[[nodiscard]] AxisAngleQ toAxisAngle(const QuatQ30 &q);

// Both joints of one arm from its markers (world mm q15_16) and the rest direction (q1_30).
void armJoints(const Vec3i &restQ30, const Vec3i &shoulder, const Vec3i &elbow, const Vec3i &hand,
	       QuatQ30 *upper, QuatQ30 *fore);

} // namespace mocapi::dsp
