#pragma once
// Synthetic stereo rigs for the calibration tests: pinhole K[R|t] cameras looking at the
// origin, f ~ 550 px, 640x480, principal point at the image centre, radial distortion in
// the calib_model.hpp model (what tools/synth renders).
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/calib_points.hpp"
#include "support/look_at.hpp"

namespace mocapi::fw::test {

using mocapi::test::lookAtRotation;
using mocapi::test::pinholeDlt;

struct SynthCamera {
	CalibCamera cal;   // ground truth in the shared model
	double eye[3];     // camera centre, mm
};

inline SynthCamera makeCamera(const char *name, double ex, double ey, double ez, double f = 550,
			      double k1 = 0, double k2 = 0, int w = 640, int h = 480)
{
	SynthCamera s;
	s.eye[0] = ex;
	s.eye[1] = ey;
	s.eye[2] = ez;
	// Camera axes: z forward (to the origin), x right, y down (image v grows downwards).
	const double target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
	double R[3][3];
	lookAtRotation(s.eye, target, up, R);
	const double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0;
	pinholeDlt(f, cx, cy, R, s.eye, s.cal.dlt.data());
	s.cal.name = name;
	s.cal.width = w;
	s.cal.height = h;
	s.cal.cx = cx;
	s.cal.cy = cy;
	s.cal.scale = w / 2.0;
	s.cal.k1 = k1;
	s.cal.k2 = k2;
	return s;
}

struct Rig {
	SynthCamera cam[2];
	Calibration truth() const
	{
		Calibration c;
		c.cam[0] = cam[0].cal;
		c.cam[1] = cam[1].cal;
		return c;
	}
};

inline Rig makeRig(double k1 = 0, double k2 = 0)
{
	Rig r;
	r.cam[0] = makeCamera("left", -700, 350, 1650, 550, k1, k2);
	r.cam[1] = makeCamera("right", 650, 300, 1700, 545, k1 * 0.8, k2);
	return r;
}

inline bool inImage(const Pixel &p, int w = 640, int h = 480)
{
	return p.u > 2 && p.v > 2 && p.u < w - 3 && p.v < h - 3;
}

// n random points in the box |x| < hx, |y| < hy, |z| < hz, visible in both views, observed
// with Gaussian pixel noise sigma.
inline std::vector<CalibPoint> makePoints(const Rig &rig, int n, double sigma, unsigned seed,
					  double hx = 700, double hy = 500, double hz = 400)
{
	std::mt19937 rng(seed);
	std::uniform_real_distribution<double> ux(-hx, hx), uy(-hy, hy), uz(-hz, hz);
	std::normal_distribution<double> noise(0.0, sigma);
	std::vector<CalibPoint> pts;
	while (static_cast<int>(pts.size()) < n) {
		CalibPoint p;
		p.X[0] = ux(rng);
		p.X[1] = uy(rng);
		p.X[2] = uz(rng);
		bool ok = true;
		for (int v = 0; v < 2 && ok; ++v) {
			ok = project(rig.cam[v].cal, p.X, &p.obs[v]) && inImage(p.obs[v]);
			p.obs[v].u += noise(rng);
			p.obs[v].v += noise(rng);
		}
		if (ok)
			pts.push_back(p);
	}
	return pts;
}

} // namespace mocapi::fw::test

namespace mocapi::fw::test {

// A compact calibration object: the first n (8 or 24) of a box's corners, edge midpoints and
// side face centres, box size sx x sy x sz mm centred at (cx, cy, cz), observed with noise.
inline std::vector<CalibPoint> makeBoxPoints(const Rig &rig, int n, double sigma, unsigned seed,
					     double sx = 900, double sy = 700, double sz = 400,
					     double cx = 0, double cy = -60, double cz = 200)
{
	std::vector<std::array<double, 3>> unit;
	for (int k = 0; k < 8; ++k)
		unit.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
	for (int axis = 0; axis < 3; ++axis)
		for (int k = 0; k < 4; ++k) {
			std::array<double, 3> c;
			c[axis] = 0.5;
			c[(axis + 1) % 3] = k & 1;
			c[(axis + 2) % 3] = (k >> 1) & 1;
			unit.push_back(c);
		}
	unit.push_back({0.5, 0.5, 1});
	unit.push_back({0.5, 0.5, 0});
	unit.push_back({1, 0.5, 0.5});
	unit.push_back({0, 0.5, 0.5});
	unit.resize(static_cast<size_t>(n));
	std::mt19937 rng(seed);
	std::normal_distribution<double> noise(0.0, sigma);
	std::vector<CalibPoint> pts;
	for (const auto &u : unit) {
		CalibPoint p;
		p.X[0] = cx + (u[0] - 0.5) * sx;
		p.X[1] = cy + (u[1] - 0.5) * sy;
		p.X[2] = cz + (u[2] - 0.5) * sz;
		for (int v = 0; v < 2; ++v) {
			if (!project(rig.cam[v].cal, p.X, &p.obs[v]))
				return {};
			p.obs[v].u += noise(rng);
			p.obs[v].v += noise(rng);
		}
		pts.push_back(p);
	}
	return pts;
}

} // namespace mocapi::fw::test
