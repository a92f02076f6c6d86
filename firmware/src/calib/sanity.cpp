#include "calib/sanity.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mocapi::fw {

namespace {

// Centre and image +u direction (world) of one DLT camera; false when M is singular.
bool centreAndRight(const CalibCamera &c, Eigen::Vector3d *centre, Eigen::Vector3d *right)
{
	const auto &L = c.dlt;
	Eigen::Matrix3d M;
	M << L[0], L[1], L[2], L[4], L[5], L[6], L[8], L[9], L[10];
	const Eigen::Vector3d p4(L[3], L[7], 1.0);
	const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
	if (!lu.isInvertible())
		return false;
	*centre = -lu.solve(p4);
	// A point on the principal axis in front (w = m3.X + 1 > 0 there), its u, and the
	// gradient of u = (m1.X + L4) / w there: (m1 - u m3) / w.
	const Eigen::Vector3d m1 = M.row(0).transpose(), m3 = M.row(2).transpose();
	if (!(m3.norm() > 0))
		return false;
	const Eigen::Vector3d X = *centre + m3 / m3.squaredNorm();
	const double w = m3.dot(X) + 1.0;
	if (!(w > 0))
		return false;
	const double u = (m1.dot(X) + L[3]) / w;
	*right = (m1 - u * m3) / w;
	return right->norm() > 0;
}

} // namespace

int cameraOrder(const Calibration &cal)
{
	Eigen::Vector3d c[2], r[2];
	for (int v = 0; v < 2; ++v)
		if (!centreAndRight(cal.cam[v], &c[v], &r[v]))
			return 0;
	const Eigen::Vector3d base = c[1] - c[0]; // left camera -> right camera
	if (!(base.norm() > 0))
		return 0;
	const double a = base.dot(r[0].normalized()), b = base.dot(r[1].normalized());
	if (a > 0 && b > 0)
		return 1;
	if (a < 0 && b < 0)
		return -1;
	return 0;
}

std::string swappedCamerasWarning(const Calibration &cal, const std::string &source)
{
	if (cameraOrder(cal) >= 0)
		return {};
	return source +
	       ": camera 'left' sits to the right of camera 'right' as both cameras see it (the "
	       "right camera must be on the +u side of the left image): the labels (or the "
	       "left/right pixel columns of the calibration points) look swapped";
}

std::string unitsWarning(const std::vector<CalibPoint> &pts, const std::string &source)
{
	if (pts.size() < 2)
		return {};
	double extent = 0;
	for (int k = 0; k < 3; ++k) {
		double lo = pts[0].X[k], hi = pts[0].X[k];
		for (const CalibPoint &p : pts) {
			lo = std::min(lo, p.X[k]);
			hi = std::max(hi, p.X[k]);
		}
		extent = std::max(extent, hi - lo);
	}
	if (extent >= kMinPlausibleExtentMm)
		return {};
	char buf[64];
	std::snprintf(buf, sizeof(buf), "%.3g", extent);
	return source + ": the points span only " + buf +
	       " mm; world coordinates are millimetres: are these metres?";
}

} // namespace mocapi::fw
