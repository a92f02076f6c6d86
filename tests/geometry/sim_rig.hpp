#pragma once
// Real-number side of the tracker tests: 3-vectors (calib/vec3.hpp), fixed-point conversions
// and a pinhole camera made from a centre and a look-at point, as the calibration model
// (fw::CalibCamera: DLT of K [R | -R C], radial k1 about the image centre with scale 400 px).
// Test-only.
#include <cmath>
#include <cstdint>

#include "calib/calib_model.hpp"
#include "calib/vec3.hpp"
#include "dsp/fixed.hpp"
#include "support/look_at.hpp"

namespace mocapi::test {

using fw::V3; // calib/vec3.hpp, shared with the synthesizer

inline V3 unit(V3 a)
{
	return (1.0 / norm(a)) * a;
}

inline constexpr double kQ16 = 65536.0;
inline dsp::Vec3Mm toQ(V3 a)
{
	return {int32_t(std::lround(a.x * kQ16)), int32_t(std::lround(a.y * kQ16)),
		int32_t(std::lround(a.z * kQ16))};
}
inline V3 fromQ(dsp::Vec3Mm a)
{
	return {a.x / kQ16, a.y / kQ16, a.z / kQ16};
}

struct SimCam {
	fw::CalibCamera cal;
	V3 C, ax, ay, az; // centre and camera axes (x right, y down, z forward)
	double f = 550;
};

// A width x height camera at C looking at target, focal f px, barrel k1 (scale 400 px).
inline SimCam makeSimCam(const char *name, V3 C, V3 target, double f, double k1, int width,
			 int height)
{
	SimCam s;
	s.C = C;
	s.f = f;
	s.az = unit(target - C);
	s.ax = unit(cross(s.az, V3{0, 1, 0}));
	s.ay = cross(s.az, s.ax);
	const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;
	const double R[3][3] = {
	    {s.ax.x, s.ax.y, s.ax.z}, {s.ay.x, s.ay.y, s.ay.z}, {s.az.x, s.az.y, s.az.z}};
	const double eye[3] = {C.x, C.y, C.z};
	double dlt[11];
	pinholeDlt(f, cx, cy, R, eye, dlt);
	s.cal.name = name;
	s.cal.width = width;
	s.cal.height = height;
	for (int i = 0; i < 11; ++i)
		s.cal.dlt[size_t(i)] = dlt[i];
	s.cal.cx = cx;
	s.cal.cy = cy;
	s.cal.scale = 400;
	s.cal.k1 = k1;
	s.cal.k2 = 0;
	return s;
}

} // namespace mocapi::test
