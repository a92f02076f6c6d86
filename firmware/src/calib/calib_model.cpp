#include "calib/calib_model.hpp"

#include <algorithm>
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

namespace {

// Solves the 3x3 system M x = b by Cramer's rule; false when (near) singular.
bool solve3(const double M[3][3], const double b[3], double x[3])
{
	const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
			   M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
			   M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
	double scale = 0;
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			scale = std::fmax(scale, std::fabs(M[i][j]));
	if (!(std::fabs(det) > 1e-14 * scale * scale * scale))
		return false;
	for (int k = 0; k < 3; ++k) {
		double A[3][3];
		for (int i = 0; i < 3; ++i)
			for (int j = 0; j < 3; ++j)
				A[i][j] = j == k ? b[i] : M[i][j];
		x[k] = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
			A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
			A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0])) / det;
	}
	return true;
}

} // namespace

bool cameraCentre(const CalibCamera &c, double C[3])
{
	const auto &L = c.dlt;
	const double M[3][3] = {{L[0], L[1], L[2]}, {L[4], L[5], L[6]}, {L[8], L[9], L[10]}};
	const double b[3] = {-L[3], -L[7], -1.0};
	return solve3(M, b, C);
}

bool triangulate(const Calibration &cal, Pixel left, Pixel right, double X[3])
{
	// Each view gives two equations (L1 - u L9) X + (L2 - u L10) Y + (L3 - u L11) Z = u - L4
	// (and likewise for v); accumulate the 3x3 normal equations.
	double N[3][3] = {}, r[3] = {};
	const Pixel obs[2] = {left, right};
	for (int k = 0; k < 2; ++k) {
		const auto &L = cal.cam[k].dlt;
		const Pixel p = undistort(cal.cam[k], obs[k]);
		const double rows[2][4] = {
			{L[0] - p.u * L[8], L[1] - p.u * L[9], L[2] - p.u * L[10], p.u - L[3]},
			{L[4] - p.v * L[8], L[5] - p.v * L[9], L[6] - p.v * L[10], p.v - L[7]},
		};
		for (const auto &a : rows) {
			for (int i = 0; i < 3; ++i) {
				for (int j = 0; j < 3; ++j)
					N[i][j] += a[i] * a[j];
				r[i] += a[i] * a[3];
			}
		}
	}
	return solve3(N, r, X);
}

namespace {

double cross(const Pixel &o, const Pixel &a, const Pixel &b)
{
	return (a.u - o.u) * (b.v - o.v) - (a.v - o.v) * (b.u - o.u);
}

} // namespace

// Andrew's monotone chain.
double hullArea(std::vector<Pixel> p)
{
	if (p.size() < 3)
		return 0;
	std::sort(p.begin(), p.end(), [](const Pixel &a, const Pixel &b) {
		return a.u < b.u || (a.u == b.u && a.v < b.v);
	});
	std::vector<Pixel> h(2 * p.size());
	size_t k = 0;
	for (size_t i = 0; i < p.size(); ++i) {
		while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0)
			--k;
		h[k++] = p[i];
	}
	for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
		while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0)
			--k;
		h[k++] = p[i];
	}
	h.resize(k - 1);
	double a = 0;
	for (size_t i = 0; i < h.size(); ++i) {
		const Pixel &q = h[i], &r = h[(i + 1) % h.size()];
		a += q.u * r.v - r.u * q.v;
	}
	return std::fabs(a) / 2;
}

} // namespace mocapi::fw
