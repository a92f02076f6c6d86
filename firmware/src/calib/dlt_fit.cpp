#include "calib/dlt_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "calib/camera_q.hpp"
#include "calib/lm.hpp"

namespace mocapi::fw {

namespace {

const char *kViewName[2] = {"left", "right"};

// Radial slope d(r f)/dr below which a lens map counts as folding: 2.5 x makeCameraQ's 0.1,
// so what calibrate keeps loads with a margin.
constexpr double kMinLensSlope = 0.25;
// A distortion model's corner shift must reach this many of its standard deviations. Kept,
// the model's expected squared error at the corner is sigma^2; dropped, it is the true
// shift^2, estimated without bias by shift^2 - sigma^2: keeping wins when shift^2 > 2 sigma^2.
constexpr double kCornerShiftSigmas = 1.41421356237309515;
// Floor of the per-coordinate point noise used for the distortion's uncertainty, pixels.
constexpr double kMinPointSigmaPx = 0.2;

std::string pointName(const CalibPoint &p, size_t i)
{
	if (p.line > 0)
		return "point " + std::to_string(i + 1) + " (line " + std::to_string(p.line) + ")";
	return "point " + std::to_string(i + 1);
}

std::string fmt(const char *f, double v)
{
	char buf[64];
	std::snprintf(buf, sizeof(buf), f, v);
	return buf;
}

Eigen::VectorXd pack(const CalibCamera &c, int terms)
{
	Eigen::VectorXd x(11 + terms);
	for (int i = 0; i < 11; ++i)
		x(i) = c.dlt[i];
	if (terms >= 1)
		x(11) = c.k1;
	if (terms >= 2)
		x(12) = c.k2;
	return x;
}

void unpack(const Eigen::VectorXd &x, CalibCamera *c)
{
	for (int i = 0; i < 11; ++i)
		c->dlt[i] = x(i);
	if (x.size() >= 12)
		c->k1 = x(11);
	if (x.size() >= 13)
		c->k2 = x(12);
}

double residualDistance(const CalibCamera &c, const CalibPoint &p, int view)
{
	double r[2];
	if (!pointResidual(c, p.X, p.obs[view], r, nullptr))
		return std::numeric_limits<double>::infinity();
	return std::hypot(r[0], r[1]);
}

} // namespace

bool checkPointSet(const std::vector<CalibPoint> &pts, std::string *err)
{
	if (pts.size() < static_cast<size_t>(kMinCalibPoints)) {
		*err = "need at least " + std::to_string(kMinCalibPoints) +
		       " calibration points for the 11-parameter DLT, got " + std::to_string(pts.size());
		return false;
	}
	// Duplicates (closer than 0.01 mm): points hashed into 0.01 mm cells, each compared
	// with the points of its own and the 26 neighbouring cells only (N log N); the pair
	// reported is the first in (i, j) order, as a full pairwise scan would find it.
	{
		constexpr double kCell = 0.01;
		using Cell = std::array<int64_t, 3>;
		std::map<Cell, std::vector<size_t>> grid;
		auto cellOf = [&](const CalibPoint &p) {
			Cell c;
			for (int k = 0; k < 3; ++k)
				c[size_t(k)] = int64_t(std::floor(std::clamp(p.X[k] / kCell, -4e15, 4e15)));
			return c;
		};
		for (size_t i = 0; i < pts.size(); ++i)
			grid[cellOf(pts[i])].push_back(i);
		size_t bestI = pts.size(), bestJ = pts.size();
		for (size_t i = 0; i < pts.size(); ++i) {
			if (i > bestI)
				break;
			const Cell c = cellOf(pts[i]);
			for (int64_t dx = -1; dx <= 1; ++dx)
				for (int64_t dy = -1; dy <= 1; ++dy)
					for (int64_t dz = -1; dz <= 1; ++dz) {
						const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
						if (it == grid.end())
							continue;
						for (size_t j : it->second) {
							if (j <= i)
								continue;
							const double d = std::hypot(pts[i].X[0] - pts[j].X[0],
										    pts[i].X[1] - pts[j].X[1],
										    pts[i].X[2] - pts[j].X[2]);
							if (d < kCell && (i < bestI || (i == bestI && j < bestJ))) {
								bestI = i;
								bestJ = j;
							}
						}
					}
		}
		if (bestI < pts.size()) {
			*err = "duplicated point: " + pointName(pts[bestI], bestI) + " and " +
			       pointName(pts[bestJ], bestJ) +
			       " have the same world position; remove one of them";
			return false;
		}
	}
	Eigen::MatrixXd C(pts.size(), 3);
	for (size_t i = 0; i < pts.size(); ++i)
		C.row(i) << pts[i].X[0], pts[i].X[1], pts[i].X[2];
	C.rowwise() -= C.colwise().mean();
	const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(C).singularValues();
	const double ratio = sv(0) > 0 ? sv(2) / sv(0) : 0;
	if (ratio < 0.01) {
		*err = "calibration points are (nearly) coplanar: smallest/largest singular value of the "
		       "centred 3D points is " + fmt("%.2g", ratio) +
		       " (< 0.01); the DLT needs points spread in depth, not on one plane";
		return false;
	}
	return true;
}

bool fitDltLinear(const std::vector<CalibPoint> &pts, int view, std::array<double, 11> *dlt,
		  std::string *err)
{
	const std::string cam = std::string("camera ") + kViewName[view];
	const int n = static_cast<int>(pts.size());
	if (n < kMinCalibPoints) {
		*err = cam + ": need at least 6 points, got " + std::to_string(n);
		return false;
	}
	// Hartley conditioning.
	Eigen::Vector3d m3 = Eigen::Vector3d::Zero();
	Eigen::Vector2d m2 = Eigen::Vector2d::Zero();
	for (const auto &p : pts) {
		m3 += Eigen::Vector3d(p.X[0], p.X[1], p.X[2]);
		m2 += Eigen::Vector2d(p.obs[view].u, p.obs[view].v);
	}
	m3 /= n;
	m2 /= n;
	double d3 = 0, d2 = 0;
	for (const auto &p : pts) {
		d3 += (Eigen::Vector3d(p.X[0], p.X[1], p.X[2]) - m3).norm();
		d2 += (Eigen::Vector2d(p.obs[view].u, p.obs[view].v) - m2).norm();
	}
	d3 /= n;
	d2 /= n;
	if (!(d3 > 0) || !(d2 > 0)) {
		*err = cam + ": all points coincide (in the world or in the image)";
		return false;
	}
	const double s3 = std::sqrt(3.0) / d3, s2 = std::sqrt(2.0) / d2;
	Eigen::Matrix4d T3 = Eigen::Matrix4d::Identity();
	T3.topLeftCorner<3, 3>() *= s3;
	T3.block<3, 1>(0, 3) = -s3 * m3;
	Eigen::Matrix3d T2inv = Eigen::Matrix3d::Identity();
	T2inv.topLeftCorner<2, 2>() /= s2;
	T2inv.block<2, 1>(0, 2) = m2;

	Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 12);
	for (int i = 0; i < n; ++i) {
		const auto &p = pts[i];
		Eigen::Vector4d X(s3 * (p.X[0] - m3(0)), s3 * (p.X[1] - m3(1)), s3 * (p.X[2] - m3(2)), 1);
		const double u = s2 * (p.obs[view].u - m2(0)), v = s2 * (p.obs[view].v - m2(1));
		A.block<1, 4>(2 * i, 0) = X.transpose();
		A.block<1, 4>(2 * i, 8) = -u * X.transpose();
		A.block<1, 4>(2 * i + 1, 4) = X.transpose();
		A.block<1, 4>(2 * i + 1, 8) = -v * X.transpose();
	}
	Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
	const auto &sv = svd.singularValues();
	const double cond = sv(10) / sv(0);
	if (!(cond > 1e-7)) {
		*err = cam + ": near-singular DLT system (second-smallest/largest singular value " +
		       fmt("%.2g", cond) +
		       "); the points do not determine the camera: add points spread in 3D";
		return false;
	}
	const Eigen::VectorXd p = svd.matrixV().col(11);
	Eigen::Matrix<double, 3, 4> Pn;
	Pn << p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7), p(8), p(9), p(10), p(11);
	Eigen::Matrix<double, 3, 4> P = T2inv * Pn * T3;
	// L12 = 1 requires the world origin off the principal plane (denominator at X = 0).
	const double typical = P.block<1, 3>(2, 0).norm() * (m3.norm() + d3);
	if (!(std::fabs(P(2, 3)) > 1e-6 * typical)) {
		*err = cam + ": the world origin lies on the camera's principal plane; the 11-parameter "
		       "DLT (L12 = 1) cannot represent it: move the world origin into the view";
		return false;
	}
	P /= P(2, 3);
	int behind = 0;
	size_t firstBehind = 0;
	for (size_t i = 0; i < pts.size(); ++i) {
		const double w = P(2, 0) * pts[i].X[0] + P(2, 1) * pts[i].X[1] + P(2, 2) * pts[i].X[2] + 1;
		if (!(w > 0)) {
			if (behind++ == 0)
				firstBehind = i;
		}
	}
	if (behind * 2 > n) {
		*err = cam + ": the world origin is behind the camera; with L12 = 1 points in front must "
		       "have a positive denominator: move the world origin in front of both cameras";
		return false;
	}
	if (behind > 0) {
		*err = cam + ": " + pointName(pts[firstBehind], firstBehind) +
		       " is behind the camera after the fit" +
		       (behind > 1 ? " (and " + std::to_string(behind - 1) + " more)" : std::string()) +
		       "; check its world coordinates and pixel positions";
		return false;
	}
	for (int i = 0; i < 11; ++i)
		(*dlt)[i] = P(i / 4, i % 4);
	return true;
}

bool pointResidual(const CalibCamera &c, const double X[3], Pixel obs, double r[2], double J[2][13])
{
	const auto &L = c.dlt;
	const double w = L[8] * X[0] + L[9] * X[1] + L[10] * X[2] + 1.0;
	if (!(w > 1e-12))
		return false;
	const double uu = (L[0] * X[0] + L[1] * X[1] + L[2] * X[2] + L[3]) / w;
	const double vu = (L[4] * X[0] + L[5] * X[1] + L[6] * X[2] + L[7]) / w;
	const double du = uu - c.cx, dv = vu - c.cy;
	const double is2 = 1.0 / (c.scale * c.scale);
	const double r2 = (du * du + dv * dv) * is2;
	const double f = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
	r[0] = c.cx + du * f - obs.u;
	r[1] = c.cy + dv * f - obs.v;
	if (!J)
		return true;
	// d(observed)/d(undistorted), then the DLT derivatives of the undistorted pixel.
	const double fp = c.k1 + 2 * c.k2 * r2;  // df/dr2
	const double a = f + du * fp * 2 * du * is2, b = du * fp * 2 * dv * is2;
	const double cc = dv * fp * 2 * du * is2, d = f + dv * fp * 2 * dv * is2;
	const double Xh[4] = {X[0], X[1], X[2], 1.0};
	double duu[11] = {}, dvu[11] = {};
	for (int k = 0; k < 4; ++k) {
		duu[k] = Xh[k] / w;
		dvu[4 + k] = Xh[k] / w;
	}
	for (int k = 0; k < 3; ++k) {
		duu[8 + k] = -uu * X[k] / w;
		dvu[8 + k] = -vu * X[k] / w;
	}
	for (int k = 0; k < 11; ++k) {
		J[0][k] = a * duu[k] + b * dvu[k];
		J[1][k] = cc * duu[k] + d * dvu[k];
	}
	J[0][11] = du * r2;
	J[1][11] = dv * r2;
	J[0][12] = du * r2 * r2;
	J[1][12] = dv * r2 * r2;
	return true;
}

bool refineCamera(const std::vector<CalibPoint> &pts, int view, int terms, CalibCamera *c)
{
	const int np = 11 + terms;
	const int n = static_cast<int>(pts.size());
	CalibCamera work = *c;
	lm::Function fn = [&](const Eigen::VectorXd &x, Eigen::VectorXd *r, Eigen::MatrixXd *J) {
		unpack(x, &work);
		r->resize(2 * n);
		if (J)
			J->resize(2 * n, np);
		double rr[2], jj[2][13];
		for (int i = 0; i < n; ++i) {
			if (!pointResidual(work, pts[i].X, pts[i].obs[view], rr, J ? jj : nullptr))
				return false;
			(*r)(2 * i) = rr[0];
			(*r)(2 * i + 1) = rr[1];
			if (J) {
				for (int k = 0; k < np; ++k) {
					(*J)(2 * i, k) = jj[0][k];
					(*J)(2 * i + 1, k) = jj[1][k];
				}
			}
		}
		return true;
	};
	Eigen::VectorXd x = pack(*c, terms);
	const lm::Result res = lm::minimise(fn, &x, 200);
	if (!res.ok)
		return false;
	unpack(x, c);
	return true;
}

bool fitCamera(const std::vector<CalibPoint> &pts, int view, int width, int height, int terms,
	       CalibCamera *c, std::string *err)
{
	c->name = kViewName[view];
	c->width = width;
	c->height = height;
	c->cx = (width - 1) / 2.0;
	c->cy = (height - 1) / 2.0;
	c->scale = width / 2.0;
	c->k1 = c->k2 = 0;
	if (!fitDltLinear(pts, view, &c->dlt, err))
		return false;
	if (!refineCamera(pts, view, terms, c)) {
		*err = std::string("camera ") + kViewName[view] + ": non-linear refinement failed";
		return false;
	}
	double ss = 0;
	for (const auto &p : pts) {
		const double d = residualDistance(*c, p, view);
		if (!std::isfinite(d)) {
			*err = std::string("camera ") + kViewName[view] +
			       ": a point ended behind the camera during refinement";
			return false;
		}
		ss += d * d;
	}
	c->rmsPx = std::sqrt(ss / pts.size());
	c->points = static_cast<int>(pts.size());
	return true;
}

bool lensMapSound(const CalibCamera &c, std::string *why)
{
	if (c.k1 == 0 && c.k2 == 0)
		return true;
	double corner = 0;
	for (double u : {-0.5, c.width - 0.5})
		for (double v : {-0.5, c.height - 0.5})
			corner = std::max(corner, std::hypot(u - c.cx, v - c.cy));
	const double target = 1.05 * corner / c.scale;  // observed radius to reach, units of s
	// Walk the undistorted radius outwards until the observed radius passes the target.
	const double step = target / 2000;
	for (int i = 1; i <= 6000; ++i) {
		const double r = i * step, r2 = r * r;
		const double f = 1 + c.k1 * r2 + c.k2 * r2 * r2;
		const double slope = f + 2 * r2 * (c.k1 + 2 * c.k2 * r2);  // d(r f)/dr
		const double rd = r * f;
		if (slope < kMinLensSlope || f < 0.6 || f > 1.25) {
			*why = "the lens map " + std::string(slope < kMinLensSlope ? "stops being monotone" : "is out of bounds") +
			       " at " + fmt("%.0f", rd * c.scale) + " px from the centre, inside the image (corner at " +
			       fmt("%.0f", corner) + " px)";
			return false;
		}
		if (rd >= target)
			return true;
	}
	*why = "the lens map does not reach the image corners";
	return false;
}

LensSupport lensSupport(const std::vector<CalibPoint> &pts, int view, int width, int height, int terms,
			const CalibCamera &c)
{
	LensSupport ls;
	const int n = static_cast<int>(pts.size());
	if (n < kMinDistortionPoints) {
		ls.why = "too few points to pin it down beyond them (" + std::to_string(n) + ", need " +
			 std::to_string(kMinDistortionPoints) + ")";
		return ls;
	}
	std::string why;
	if (!lensMapSound(c, &why)) {
		ls.why = why;
		return ls;
	}
	// Corner shift and its standard deviation: covariance sigma^2 (J^T J)^-1 of the fit
	// (columns scaled for conditioning), propagated to the radial shift at the corner.
	double corner = 0;
	for (double u : {-0.5, width - 0.5})
		for (double v : {-0.5, height - 0.5})
			corner = std::max(corner, std::hypot(u - c.cx, v - c.cy));
	const double rho = corner / c.scale;
	const int np = 11 + terms;
	Eigen::MatrixXd J(2 * n, np);
	double ss = 0;
	for (int i = 0; i < n; ++i) {
		double r[2], jj[2][13];
		if (!pointResidual(c, pts[i].X, pts[i].obs[view], r, jj)) {
			ls.why = "a point is behind the camera";
			return ls;
		}
		ss += r[0] * r[0] + r[1] * r[1];
		for (int k = 0; k < np; ++k) {
			J(2 * i, k) = jj[0][k];
			J(2 * i + 1, k) = jj[1][k];
		}
	}
	// Residual variance per coordinate, floored at 0.2 px: with few degrees of freedom the
	// estimate is itself noisy, and no hand-measured point is better than that.
	const double sigma2 = std::max(ss / (2 * n - np), kMinPointSigmaPx * kMinPointSigmaPx);
	Eigen::VectorXd d(np);
	for (int k = 0; k < np; ++k)
		d(k) = J.col(k).norm() > 0 ? J.col(k).norm() : 1.0;
	const Eigen::MatrixXd Js = J * d.cwiseInverse().asDiagonal();
	const Eigen::MatrixXd cov = (Js.transpose() * Js).ldlt().solve(Eigen::MatrixXd::Identity(np, np));
	Eigen::VectorXd g = Eigen::VectorXd::Zero(np);
	g(11) = c.scale * std::pow(rho, 3) / d(11);
	if (terms >= 2)
		g(12) = c.scale * std::pow(rho, 5) / d(12);
	ls.cornerShiftPx = c.scale * rho * (c.k1 * rho * rho + c.k2 * std::pow(rho, 4));
	ls.cornerSigmaPx = std::sqrt(std::max(0.0, sigma2 * g.dot(cov * g)));
	if (!(std::fabs(ls.cornerShiftPx) >= kCornerShiftSigmas * ls.cornerSigmaPx)) {
		ls.why = "the points cannot pin the lens down at the image corners: shift there " +
			 fmt("%.1f", ls.cornerShiftPx) + " +- " + fmt("%.1f", ls.cornerSigmaPx) + " px";
		return ls;
	}
	ls.ok = true;
	ls.why = "corner shift " + fmt("%.1f", ls.cornerShiftPx) + " +- " + fmt("%.1f", ls.cornerSigmaPx) + " px";
	return ls;
}

double leaveOneOutRms(const std::vector<CalibPoint> &pts, int view, int width, int height, int terms)
{
	const int n = static_cast<int>(pts.size());
	const int params = 11 + terms;
	if (n - 1 < kMinCalibPoints || 2 * (n - 1) < params + 1)
		return -1;
	// Fold f holds out the points i with i % folds == f; with folds = n that is one point
	// each (exact leave-one-out).
	const int folds = n <= kLooExactMaxPoints ? n : kCrossFolds;
	double ss = 0;
	std::vector<CalibPoint> sub;
	for (int f = 0; f < folds; ++f) {
		sub.clear();
		for (int j = 0; j < n; ++j)
			if (j % folds != f)
				sub.push_back(pts[j]);
		CalibCamera c;
		std::string err;
		if (!fitCamera(sub, view, width, height, terms, &c, &err))
			return std::numeric_limits<double>::infinity();
		for (int i = f; i < n; i += folds) {
			const double d = residualDistance(c, pts[i], view);
			ss += d * d;
		}
	}
	return std::sqrt(ss / n);
}

bool calibrateStereo(const std::vector<CalibPoint> &pts, int width, int height, const FitOptions &opt,
		     Calibration *cal, StereoFitReport *rep, std::string *err)
{
	if (width <= 0 || height <= 0) {
		*err = "image size unknown or invalid";
		return false;
	}
	if (!checkPointSet(pts, err))
		return false;
	*rep = StereoFitReport{};
	// Spread in 3D.
	Eigen::MatrixXd C(pts.size(), 3);
	for (size_t i = 0; i < pts.size(); ++i)
		C.row(i) << pts[i].X[0], pts[i].X[1], pts[i].X[2];
	for (int k = 0; k < 3; ++k)
		rep->extentMm[k] = C.col(k).maxCoeff() - C.col(k).minCoeff();
	C.rowwise() -= C.colwise().mean();
	const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::MatrixXd>(C).singularValues();
	rep->flatness = sv(2) / sv(0);
	if (rep->flatness < 0.1)
		rep->advice.push_back("the points are nearly planar (flatness " + fmt("%.3f", rep->flatness) +
				      "): add points at other depths for a stable DLT");
	if (pts.size() < 12)
		rep->advice.push_back("only " + std::to_string(pts.size()) +
				      " points: 12 or more spread through the working volume give "
				      "a stabler calibration and allow lens distortion to be fitted");

	for (int view = 0; view < 2; ++view) {
		CameraFitReport &cr = rep->cam[view];
		CalibCamera &c = cal->cam[view];
		if (!fitCamera(pts, view, width, height, 0, &c, err))
			return false;
		std::vector<Pixel> obs;
		double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
		for (const auto &p : pts) {
			const Pixel q = p.obs[view];
			obs.push_back(q);
			umin = std::min(umin, q.u);
			umax = std::max(umax, q.u);
			vmin = std::min(vmin, q.v);
			vmax = std::max(vmax, q.v);
			if (q.u < -0.5 || q.v < -0.5 || q.u > width - 0.5 || q.v > height - 0.5)
				++cr.outsideImage;
		}
		const double area = double(width) * height;
		cr.bboxShare = (umax - umin) * (vmax - vmin) / area;
		cr.hullShare = hullArea(obs) / area;
		const std::string cam = std::string("camera ") + kViewName[view];
		if (cr.outsideImage > 0)
			rep->advice.push_back(cam + ": " + std::to_string(cr.outsideImage) +
					      " observation(s) outside the image: check the size and the pixel columns");
		if (cr.hullShare < 0.3)
			rep->advice.push_back(cam + ": the points cover only " + fmt("%.0f", 100 * cr.hullShare) +
					      " % of the image (convex hull); spread them across the field of view, "
					      "especially towards the corners where distortion is largest");

		if (opt.tryDistortion) {
			cr.distortionTried = true;
			for (int t = 0; t <= kMaxDistortionTerms; ++t)
				cr.looRmsPx[t] = leaveOneOutRms(pts, view, width, height, t);
			cr.looRmsNoDistortionPx = cr.looRmsPx[0];
			CalibCamera fitted[kMaxDistortionTerms + 1];
			fitted[0] = c;
			for (int t = 1; t <= kMaxDistortionTerms; ++t) {
				if (cr.looRmsPx[t] < 0)
					continue;
				if (cr.looRmsDistortionPx < 0 || cr.looRmsPx[t] < cr.looRmsDistortionPx)
					cr.looRmsDistortionPx = cr.looRmsPx[t];
				std::string e2;
				if (!fitCamera(pts, view, width, height, t, &fitted[t], &e2)) {
					cr.supportWhy[t] = "the fit failed (" + e2 + ")";
					continue;
				}
				const LensSupport ls = lensSupport(pts, view, width, height, t, fitted[t]);
				cr.supported[t] = ls.ok;
				cr.supportWhy[t] = ls.why;
			}
			int best = 0;
			for (int t = 1; t <= kMaxDistortionTerms; ++t)
				if (cr.supported[t] && cr.looRmsPx[0] >= 0 && cr.looRmsPx[t] < cr.looRmsPx[best])
					best = t;
			const std::string test = pts.size() > size_t(kLooExactMaxPoints)
							 ? std::to_string(kCrossFolds) + "-fold cross-validated"
							 : std::string("leave-one-out");
			const std::string figures = test + " RMS " + fmt("%.3f", cr.looRmsPx[0]) +
						    " px without, " + fmt("%.3f", cr.looRmsPx[1]) + " px with k1, " +
						    fmt("%.3f", cr.looRmsPx[2]) + " px with k1+k2";
			std::string support;
			for (int t = 1; t <= kMaxDistortionTerms; ++t)
				if (!cr.supportWhy[t].empty())
					support += std::string("; ") + (t == 1 ? "k1" : "k1+k2") +
						   (cr.supported[t] ? ": " : " not supported: ") + cr.supportWhy[t];
			if (cr.looRmsPx[0] < 0 || cr.looRmsDistortionPx < 0) {
				cr.decision = "distortion rejected: too few points for a held-out test (need " +
					      std::to_string(kMinCalibPoints + 2) + ")";
			} else if (best > 0) {
				c = fitted[best];
				cr.distortionKept = true;
				cr.distortionTerms = best;
				cr.decision = std::string("distortion kept (") + (best == 1 ? "k1" : "k1, k2") +
					      "): " + figures + support;
			} else {
				bool anyLooBetter = false;
				for (int t = 1; t <= kMaxDistortionTerms; ++t)
					anyLooBetter = anyLooBetter || (cr.looRmsPx[t] >= 0 && cr.looRmsPx[t] < cr.looRmsPx[0]);
				cr.decision = std::string("distortion rejected (") +
					      (anyLooBetter ? "not supported beyond the points" : "overfits") + "): " + figures +
					      support;
				if (anyLooBetter)
					rep->advice.push_back(cam + ": lens distortion not fitted, the points cannot pin it down "
								    "over the whole image; plain DLT kept. Points nearer the "
								    "image corners (a bigger object, or the box moved between "
								    "shots) would let it be fitted");
			}
		} else {
			cr.decision = "distortion not fitted (--no-distortion)";
			if (opt.leaveOneOut)
				cr.looRmsPx[0] = cr.looRmsNoDistortionPx = leaveOneOutRms(pts, view, width, height, 0);
		}
		// The per-frame geometry must accept what is written; distortion it refuses is dropped.
		{
			dsp::CameraQ q;
			std::string qe;
			if (cr.distortionTerms > 0 && !makeCameraQ(c, &q, &qe)) {
				if (!fitCamera(pts, view, width, height, 0, &c, err))
					return false;
				cr.decision += "; then dropped: the per-frame geometry refuses it (" + qe + ")";
				cr.distortionKept = false;
				cr.distortionTerms = 0;
			}
			if (!makeCameraQ(c, &q, &qe)) {
				*err = cam + ": the fitted camera cannot be used: " + qe;
				return false;
			}
		}
		c.looRmsPx = std::max(0.0, cr.looRmsPx[cr.distortionTerms]);
		for (const auto &p : pts)
			cr.residualPx.push_back(residualDistance(c, p, view));
		cr.rmsPx = c.rmsPx;
	}
	return true;
}

std::string formatReport(const std::vector<CalibPoint> &pts, const Calibration &cal,
			 const StereoFitReport &rep)
{
	std::string s;
	char buf[256];
	std::snprintf(buf, sizeof(buf), "%zu calibration points, extent %.0f x %.0f x %.0f mm, flatness %.3f\n",
		      pts.size(), rep.extentMm[0], rep.extentMm[1], rep.extentMm[2], rep.flatness);
	s += buf;
	s += "point  line   left_px  right_px\n";
	for (size_t i = 0; i < pts.size(); ++i) {
		std::snprintf(buf, sizeof(buf), "%5zu %5d %9.3f %9.3f\n", i + 1, pts[i].line,
			      rep.cam[0].residualPx[i], rep.cam[1].residualPx[i]);
		s += buf;
	}
	for (int v = 0; v < 2; ++v) {
		const auto &c = cal.cam[v];
		const auto &r = rep.cam[v];
		std::snprintf(buf, sizeof(buf),
			      "camera %s: rms %.3f px, image cover %.0f %% (hull) %.0f %% (box), k1 %.5g k2 %.5g\n",
			      c.name.c_str(), c.rmsPx, 100 * r.hullShare, 100 * r.bboxShare, c.k1, c.k2);
		s += buf;
		if (r.looRmsPx[0] >= 0) {
			if (pts.size() > size_t(kLooExactMaxPoints))
				std::snprintf(buf, sizeof(buf), "  %d-fold cross-validated rms: %.3f px without distortion",
					      kCrossFolds, r.looRmsPx[0]);
			else
				std::snprintf(buf, sizeof(buf), "  leave-one-out rms: %.3f px without distortion",
					      r.looRmsPx[0]);
			s += buf;
			if (r.looRmsPx[1] >= 0) {
				std::snprintf(buf, sizeof(buf), ", %.3f px with k1", r.looRmsPx[1]);
				s += buf;
			}
			if (r.looRmsPx[2] >= 0) {
				std::snprintf(buf, sizeof(buf), ", %.3f px with k1+k2", r.looRmsPx[2]);
				s += buf;
			}
			s += "\n";
		}
		s += "  " + r.decision + "\n";
		double C[3];
		if (cameraCentre(c, C)) {
			std::snprintf(buf, sizeof(buf), "  camera centre %.1f %.1f %.1f mm\n", C[0], C[1], C[2]);
			s += buf;
		}
	}
	for (const auto &a : rep.advice)
		s += "advice: " + a + "\n";
	return s;
}

} // namespace mocapi::fw
