#include "calib/calib_model.hpp"

#include <cmath>

namespace mocapi::fw {

bool projectUndistorted(const CalibCamera &c, const double X[3], Pixel *out)
{
	const auto &L = c.dlt;
	const double w = L[8] * X[0] + L[9] * X[1] + L[10] * X[2] + 1.0;
	if (!(w > 1e-12))
		return false;
	out->u = (L[0] * X[0] + L[1] * X[1] + L[2] * X[2] + L[3]) / w;
	out->v = (L[4] * X[0] + L[5] * X[1] + L[6] * X[2] + L[7]) / w;
	return true;
}

Pixel distort(const CalibCamera &c, Pixel p)
{
	const double x = (p.u - c.cx) / c.scale;
	const double y = (p.v - c.cy) / c.scale;
	const double r2 = x * x + y * y;
	const double f = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
	return {c.cx + (p.u - c.cx) * f, c.cy + (p.v - c.cy) * f};
}

Pixel undistort(const CalibCamera &c, Pixel d)
{
	// Solve d = distort(p) for p: p = c + (d - c) / f(p), iterated from p = d.
	const double xd = (d.u - c.cx) / c.scale;
	const double yd = (d.v - c.cy) / c.scale;
	double x = xd, y = yd;
	for (int i = 0; i < 20; ++i) {
		const double r2 = x * x + y * y;
		const double f = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
		x = xd / f;
		y = yd / f;
	}
	return {c.cx + x * c.scale, c.cy + y * c.scale};
}

bool project(const CalibCamera &c, const double X[3], Pixel *out)
{
	Pixel p;
	if (!projectUndistorted(c, X, &p))
		return false;
	*out = distort(c, p);
	return true;
}

} // namespace mocapi::fw
