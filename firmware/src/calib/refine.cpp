#include "calib/refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "calib/camera_q.hpp"
#include "calib/dlt_fit.hpp"
#include "calib/lm.hpp"

namespace mocapi::fw {

namespace {

constexpr int kCamParams = 13;
constexpr int kParams = 2 * kCamParams + kNumBones;

struct Frame {
	bool valid[6] = {};
	Pixel obs[2][6];
};

Eigen::VectorXd pack(const Calibration &c, const double bones[kNumBones])
{
	Eigen::VectorXd x(kParams);
	for (int v = 0; v < 2; ++v) {
		for (int i = 0; i < 11; ++i)
			x(v * kCamParams + i) = c.cam[v].dlt[i];
		x(v * kCamParams + 11) = c.cam[v].k1;
		x(v * kCamParams + 12) = c.cam[v].k2;
	}
	for (int b = 0; b < kNumBones; ++b)
		x(2 * kCamParams + b) = bones[b];
	return x;
}

void unpack(const Eigen::VectorXd &x, Calibration *c)
{
	for (int v = 0; v < 2; ++v) {
		for (int i = 0; i < 11; ++i)
			c->cam[v].dlt[i] = x(v * kCamParams + i);
		c->cam[v].k1 = x(v * kCamParams + 11);
		c->cam[v].k2 = x(v * kCamParams + 12);
	}
}

// Triangulates marker m of frame f and returns its residuals in both views.
bool markerResidual(const Calibration &c, const Frame &f, int m, double X[3], double r[4])
{
	if (!triangulate(c, f.obs[0][m], f.obs[1][m], X))
		return false;
	for (int v = 0; v < 2; ++v) {
		Pixel p;
		if (!project(c.cam[v], X, &p))
			return false;
		r[2 * v] = p.u - f.obs[v][m].u;
		r[2 * v + 1] = p.v - f.obs[v][m].v;
	}
	return true;
}

double calibRms(const CalibCamera &c, const std::vector<CalibPoint> &pts, int view)
{
	double ss = 0;
	for (const auto &p : pts) {
		double r[2];
		if (!pointResidual(c, p.X, p.obs[view], r, nullptr))
			return INFINITY;
		ss += r[0] * r[0] + r[1] * r[1];
	}
	return pts.empty() ? 0 : std::sqrt(ss / pts.size());
}

// Measures on a set of frames: marker RMS and the bone-length spread about each bone's mean.
void measureFrames(const Calibration &c, const std::vector<Frame> &frames, double *markerRms,
		   double *spread, double lengths[kNumBones])
{
	double ss = 0;
	int n = 0;
	std::vector<double> len[kNumBones];
	for (const auto &f : frames) {
		double X[6][3];
		bool ok[6] = {};
		for (int m = 0; m < 6; ++m) {
			double r[4];
			if (!f.valid[m] || !markerResidual(c, f, m, X[m], r))
				continue;
			ok[m] = true;
			ss += r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
			n += 2;
		}
		for (int b = 0; b < kNumBones; ++b) {
			const int a = kBoneEnds[b][0], e = kBoneEnds[b][1];
			if (ok[a] && ok[e])
				len[b].push_back(std::hypot(X[a][0] - X[e][0], X[a][1] - X[e][1], X[a][2] - X[e][2]));
		}
	}
	*markerRms = n ? std::sqrt(ss / n) : 0;
	double sd = 0;
	int nd = 0;
	for (int b = 0; b < kNumBones; ++b) {
		double mean = 0;
		for (double l : len[b])
			mean += l;
		mean = len[b].empty() ? 0 : mean / len[b].size();
		lengths[b] = mean;
		for (double l : len[b])
			sd += (l - mean) * (l - mean);
		nd += static_cast<int>(len[b].size());
	}
	*spread = nd ? std::sqrt(sd / nd) : 0;
}

RefineMeasures measure(const Calibration &c, const std::vector<CalibPoint> &pts,
		       const std::vector<Frame> &train, const std::vector<Frame> &held)
{
	RefineMeasures m;
	for (int v = 0; v < 2; ++v)
		m.calibRmsPx[v] = calibRms(c.cam[v], pts, v);
	double spread, lengths[kNumBones];
	measureFrames(c, train, &m.markerRmsPx, &spread, lengths);
	measureFrames(c, held, &m.heldOutMarkerRmsPx, &m.heldOutBoneSpreadMm, m.boneLengthMm);
	return m;
}

std::string fmt(const char *f, double v)
{
	char buf[64];
	std::snprintf(buf, sizeof(buf), f, v);
	return buf;
}

// Minimises the refinement cost from `start` with the calibration points `pts` and the
// training frames; false when the start is infeasible (a marker behind a camera).
bool solve(const Calibration &start, const std::vector<CalibPoint> &pts, const std::vector<Frame> &train,
	   const RefineOptions &opt, int maxIterations, Calibration *out, int *iterations)
{
	// Starting bone lengths: means over the training frames.
	double bones[kNumBones], rmsDummy, spreadDummy;
	measureFrames(start, train, &rmsDummy, &spreadDummy, bones);

	// Residual count.
	int nRes = 4 * static_cast<int>(pts.size());
	for (const auto &f : train) {
		for (int m = 0; m < 6; ++m)
			nRes += 4 * f.valid[m];
		for (const auto &be : kBoneEnds)
			nRes += f.valid[be[0]] && f.valid[be[1]];
	}
	const int nCalRes = 4 * static_cast<int>(pts.size());
	const double wCal = opt.calibPointWeight > 0
				    ? opt.calibPointWeight
				    : std::max(1.0, std::sqrt(double(nRes - nCalRes) / std::max(nCalRes, 1)));
	Calibration work = start;
	auto residuals = [&](const Eigen::VectorXd &x, Eigen::VectorXd *r) {
		unpack(x, &work);
		r->resize(nRes);
		int k = 0;
		for (int v = 0; v < 2; ++v) {
			for (const auto &p : pts) {
				double rr[2];
				if (!pointResidual(work.cam[v], p.X, p.obs[v], rr, nullptr))
					return false;
				(*r)(k++) = wCal * rr[0];
				(*r)(k++) = wCal * rr[1];
			}
		}
		for (const auto &f : train) {
			double X[6][3];
			for (int m = 0; m < 6; ++m) {
				if (!f.valid[m])
					continue;
				double rr[4];
				if (!markerResidual(work, f, m, X[m], rr))
					return false;
				for (double q : rr)
					(*r)(k++) = q;
			}
			for (int b = 0; b < kNumBones; ++b) {
				const int a = kBoneEnds[b][0], e = kBoneEnds[b][1];
				if (!f.valid[a] || !f.valid[e])
					continue;
				const double len = std::hypot(X[a][0] - X[e][0], X[a][1] - X[e][1], X[a][2] - X[e][2]);
				(*r)(k++) = opt.boneWeightPxPerMm * (len - x(2 * kCamParams + b));
			}
		}
		return true;
	};
	// Central-difference steps: about 1e-4 px of calibration-point motion per step.
	Eigen::VectorXd step(kParams);
	for (int v = 0; v < 2; ++v) {
		double rms[kCamParams] = {};
		for (const auto &p : pts) {
			double rr[2], J[2][13];
			if (pointResidual(start.cam[v], p.X, p.obs[v], rr, J))
				for (int j = 0; j < kCamParams; ++j)
					rms[j] += J[0][j] * J[0][j] + J[1][j] * J[1][j];
		}
		for (int j = 0; j < kCamParams; ++j) {
			const double s = std::sqrt(rms[j] / (2.0 * std::max<size_t>(pts.size(), 1)));
			step(v * kCamParams + j) = s > 0 ? 1e-4 / s : 1e-8;
		}
	}
	for (int b = 0; b < kNumBones; ++b)
		step(2 * kCamParams + b) = 1e-3;
	lm::Function fn = [&](const Eigen::VectorXd &x, Eigen::VectorXd *r, Eigen::MatrixXd *J) {
		if (!residuals(x, r))
			return false;
		if (!J)
			return true;
		J->resize(nRes, kParams);
		Eigen::VectorXd rp, rm;
		Eigen::VectorXd xp = x;
		for (int j = 0; j < kParams; ++j) {
			const bool fixedK = !opt.refineDistortion && j < 2 * kCamParams && j % kCamParams >= 11;
			if (fixedK) {
				J->col(j).setZero();
				continue;
			}
			const double h = step(j);
			xp(j) = x(j) + h;
			const bool okp = residuals(xp, &rp);
			xp(j) = x(j) - h;
			const bool okm = residuals(xp, &rm);
			xp(j) = x(j);
			if (okp && okm)
				J->col(j) = (rp - rm) / (2 * h);
			else
				J->col(j).setZero();
		}
		residuals(x, r);  // restore `work` to x
		return true;
	};
	Eigen::VectorXd x = pack(start, bones);
	const lm::Result res = lm::minimise(fn, &x, maxIterations);
	*iterations = res.iterations;
	if (!res.ok)
		return false;
	*out = start;
	unpack(x, out);
	return true;
}

} // namespace

bool refineCalibration(const Calibration &cal, const std::vector<CalibPoint> &pts,
		       const std::vector<MarkerObservationFrame> &frames, Calibration *out,
		       RefineReport *report, const RefineOptions &opt)
{
	*out = cal;
	*report = RefineReport{};
	// Gate the observations with the starting calibration; keep frames with a bone seen.
	std::vector<Frame> usable;
	for (const auto &mf : frames) {
		Frame f;
		for (int m = 0; m < 6; ++m) {
			if (!mf.valid[m])
				continue;
			f.obs[0][m] = mf.left[m];
			f.obs[1][m] = mf.right[m];
			double X[3], r[4];
			if (markerResidual(cal, f, m, X, r) && std::fabs(r[0]) < opt.gatePx &&
			    std::fabs(r[1]) < opt.gatePx && std::fabs(r[2]) < opt.gatePx &&
			    std::fabs(r[3]) < opt.gatePx)
				f.valid[m] = true;
			else
				++report->gated;
		}
		bool bone = false;
		for (const auto &be : kBoneEnds)
			bone = bone || (f.valid[be[0]] && f.valid[be[1]]);
		if (bone)
			usable.push_back(f);
	}
	if (usable.size() < 20) {
		report->reason = "too few usable frames (" + std::to_string(usable.size()) +
				 " with a bone seen in both views; need 20)";
		return false;
	}
	// Spread the frames used over the whole take; alternate training and held out.
	std::vector<Frame> train, held;
	const size_t want = std::min(usable.size(), static_cast<size_t>(std::max(opt.maxFrames, 20)));
	for (size_t i = 0; i < want; ++i) {
		const Frame &f = usable[i * usable.size() / want];
		(i % 2 == 0 ? train : held).push_back(f);
		for (int m = 0; m < 6; ++m)
			report->observations += f.valid[m];
	}
	report->framesTraining = static_cast<int>(train.size());
	report->framesHeldOut = static_cast<int>(held.size());
	report->before = measure(cal, pts, train, held);

	Calibration refined;
	if (!solve(cal, pts, train, opt, opt.maxIterations, &refined, &report->iterations)) {
		report->reason = "the starting calibration puts a marker behind a camera";
		return false;
	}
	report->after = measure(refined, pts, train, held);
	// Calibration-point leave-one-out: the plain fit's (from scratch without point i, the
	// distortion terms of the input) against the refinement's (refined again without point i,
	// from the refined calibration; the markers hold it near its minimum).
	const int terms = cal.cam[0].k2 != 0 || cal.cam[1].k2 != 0 ? 2 : (cal.cam[0].k1 != 0 || cal.cam[1].k1 != 0 ? 1 : 0);
	for (int v = 0; v < 2; ++v)
		report->before.calibLooRmsPx[v] =
			leaveOneOutRms(pts, v, cal.cam[v].width, cal.cam[v].height, terms);
	if (pts.size() > static_cast<size_t>(kMinCalibPoints)) {
		double ss[2] = {};
		std::vector<CalibPoint> sub;
		for (size_t i = 0; i < pts.size(); ++i) {
			sub.clear();
			for (size_t j = 0; j < pts.size(); ++j)
				if (j != i)
					sub.push_back(pts[j]);
			Calibration c;
			int it = 0;
			if (!solve(refined, sub, train, opt, opt.leaveOneOutIterations, &c, &it))
				c = refined;
			for (int v = 0; v < 2; ++v) {
				double rr[2];
				if (pointResidual(c.cam[v], pts[i].X, pts[i].obs[v], rr, nullptr))
					ss[v] += rr[0] * rr[0] + rr[1] * rr[1];
				else
					ss[v] += 1e6;
			}
		}
		for (int v = 0; v < 2; ++v)
			report->after.calibLooRmsPx[v] = std::sqrt(ss[v] / pts.size());
	}
	for (int v = 0; v < 2; ++v) {
		refined.cam[v].rmsPx = report->after.calibRmsPx[v];
		if (report->after.calibLooRmsPx[v] >= 0)
			refined.cam[v].looRmsPx = report->after.calibLooRmsPx[v];
	}
	report->candidate = refined;
	const RefineMeasures &b = report->before, &a = report->after;
	// Accept rules: both refined cameras load in replay with the margin calibrate keeps (a
	// lens map monotone and bounded over the whole image, lensMapSound and makeCameraQ),
	// held-out bone spread must drop, held-out reprojection must not grow by more than
	// 5 % + 0.02 px, and the calibration points' leave-one-out RMS over both views must drop
	// (the held-out check of the world frame: biased marker centroids can lower both marker
	// figures while dragging the cameras away from the true world).
	std::string why;
	for (int v = 0; v < 2 && why.empty(); ++v) {
		std::string e;
		dsp::CameraQ q;
		if (!lensMapSound(refined.cam[v], &e) || !makeCameraQ(refined.cam[v], &q, &e))
			why = "camera " + refined.cam[v].name + ": " + e;
	}
	const auto both = [](const double v[2]) { return std::sqrt((v[0] * v[0] + v[1] * v[1]) / 2); };
	if (why.empty()) {
		if (!(a.heldOutBoneSpreadMm < b.heldOutBoneSpreadMm))
			why = "held-out bone-length spread did not drop (" + fmt("%.2f", b.heldOutBoneSpreadMm) +
			      " -> " + fmt("%.2f", a.heldOutBoneSpreadMm) + " mm)";
		else if (!(a.heldOutMarkerRmsPx <= 1.05 * b.heldOutMarkerRmsPx + 0.02))
			why = "held-out marker reprojection grew (" + fmt("%.3f", b.heldOutMarkerRmsPx) + " -> " +
			      fmt("%.3f", a.heldOutMarkerRmsPx) + " px)";
		else if (b.calibLooRmsPx[0] < 0 || a.calibLooRmsPx[0] < 0)
			why = "too few calibration points for the leave-one-out check (need " +
			      std::to_string(kMinCalibPoints + 1) + ")";
		else if (!(both(a.calibLooRmsPx) < both(b.calibLooRmsPx)))
			why = "calibration-point leave-one-out RMS did not drop (" + fmt("%.3f", both(b.calibLooRmsPx)) +
			      " -> " + fmt("%.3f", both(a.calibLooRmsPx)) + " px)";
	}
	if (!why.empty()) {
		report->reason = "refinement rejected: " + why;
		return true;
	}
	*out = refined;
	report->accepted = true;
	report->reason = "refinement accepted: held-out bone-length spread " + fmt("%.2f", b.heldOutBoneSpreadMm) +
			 " -> " + fmt("%.2f", a.heldOutBoneSpreadMm) + " mm, calibration-point leave-one-out " +
			 fmt("%.3f", both(b.calibLooRmsPx)) + " -> " + fmt("%.3f", both(a.calibLooRmsPx)) + " px";
	return true;
}

std::string formatRefineReport(const RefineReport &r)
{
	std::string s;
	char buf[256];
	std::snprintf(buf, sizeof(buf),
		      "refine: %d training + %d held-out frames, %d marker observations (%d gated out), %d iterations\n",
		      r.framesTraining, r.framesHeldOut, r.observations, r.gated, r.iterations);
	s += buf;
	const RefineMeasures *m[2] = {&r.before, &r.after};
	const char *name[2] = {"before", "after "};
	for (int i = 0; i < 2; ++i) {
		std::snprintf(buf, sizeof(buf),
			      "  %s: calib points %.3f / %.3f px (leave-one-out %.3f / %.3f), markers %.3f px, "
			      "held-out markers %.3f px, held-out bone spread %.2f mm, bones %.1f %.1f %.1f %.1f mm\n",
			      name[i], m[i]->calibRmsPx[0], m[i]->calibRmsPx[1], m[i]->calibLooRmsPx[0],
			      m[i]->calibLooRmsPx[1], m[i]->markerRmsPx,
			      m[i]->heldOutMarkerRmsPx, m[i]->heldOutBoneSpreadMm, m[i]->boneLengthMm[0],
			      m[i]->boneLengthMm[1], m[i]->boneLengthMm[2], m[i]->boneLengthMm[3]);
		s += buf;
	}
	s += "  " + r.reason + "\n";
	return s;
}

} // namespace mocapi::fw
