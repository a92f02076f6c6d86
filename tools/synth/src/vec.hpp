#pragma once
// Small double-precision vector and quaternion helpers for the synthesizer.
#include <cmath>

#include "calib/vec3.hpp"

namespace mocapi::synth {

// The vector itself and its arithmetic are the camera model's (calib/vec3.hpp).
using fw::V3;

inline V3 normalize(V3 a)
{
	const double n = norm(a);
	return n > 0 ? a * (1.0 / n) : V3{};
}
inline V3 lerp(V3 a, V3 b, double t)
{
	return a + (b - a) * t;
}

// Row-major 3x3.
struct M3 {
	double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};
inline V3 operator*(const M3 &a, V3 v)
{
	return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z,
		a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
		a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
inline M3 operator*(const M3 &a, const M3 &b)
{
	M3 r;
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			r.m[i][j] =
			    a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
	return r;
}
inline M3 transpose(const M3 &a)
{
	M3 r;
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			r.m[i][j] = a.m[j][i];
	return r;
}
// Rotation by `deg` degrees about axis 0 (x), 1 (y) or 2 (z).
inline M3 axisRotation(int axis, double deg)
{
	const double a = deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
	M3 r;
	if (axis == 0)
		r.m[1][1] = c, r.m[1][2] = -s, r.m[2][1] = s, r.m[2][2] = c;
	else if (axis == 1)
		r.m[0][0] = c, r.m[0][2] = s, r.m[2][0] = -s, r.m[2][2] = c;
	else
		r.m[0][0] = c, r.m[0][1] = -s, r.m[1][0] = s, r.m[1][1] = c;
	return r;
}

// Hamilton quaternion, w first.
struct Quat {
	double w = 1, x = 0, y = 0, z = 0;
};
inline Quat conj(Quat q)
{
	return {q.w, -q.x, -q.y, -q.z};
}
inline Quat operator*(Quat a, Quat b)
{
	return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
		a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
		a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
		a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline V3 rotate(Quat q, V3 v)
{
	const Quat p = q * Quat{0, v.x, v.y, v.z} * conj(q);
	return {p.x, p.y, p.z};
}
// The shortest-arc rotation taking unit a onto the direction of b.
inline Quat shortestArc(V3 a, V3 b)
{
	a = normalize(a);
	b = normalize(b);
	const double d = dot(a, b);
	if (d < -1.0 + 1e-12) {
		// Antiparallel: any axis perpendicular to a.
		V3 axis = cross(a, V3{1, 0, 0});
		if (norm(axis) < 1e-6)
			axis = cross(a, V3{0, 0, 1});
		axis = normalize(axis);
		return {0, axis.x, axis.y, axis.z};
	}
	const V3 c = cross(a, b);
	Quat q{1 + d, c.x, c.y, c.z};
	const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
	return {q.w / n, q.x / n, q.y / n, q.z / n};
}

} // namespace mocapi::synth
