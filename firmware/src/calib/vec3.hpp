#pragma once
// The real-number 3-vector of the camera model's users (mocapi_model): the scene synthesizer
// (tools/synth) and the tracker tests (tests/geometry) place markers and cameras with it.
// Millimetres or unit directions, as the caller says; header-only.
#include <cmath>

namespace mocapi::fw {

struct V3 {
	double x = 0, y = 0, z = 0;
};

inline V3 operator+(V3 a, V3 b)
{
	return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline V3 operator-(V3 a, V3 b)
{
	return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline V3 operator-(V3 a)
{
	return {-a.x, -a.y, -a.z};
}
inline V3 operator*(V3 a, double s)
{
	return {a.x * s, a.y * s, a.z * s};
}
inline V3 operator*(double s, V3 a)
{
	return a * s;
}
inline double dot(V3 a, V3 b)
{
	return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline V3 cross(V3 a, V3 b)
{
	return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(V3 a)
{
	return std::sqrt(dot(a, a));
}

} // namespace mocapi::fw
