#include "calib/refine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

	// Starting bone lengths: means over the training frames.
	double bones[kNumBones], rmsDummy, spreadDummy;
	measureFrames(cal, train, &rmsDummy, &spreadDummy, bones);

	// Residual count.
	int nRes = 4 * static_cast<int>(pts.size());
	for (const auto &f : train) {
		for (int m = 0; m < 6; ++m)
			nRes += 4 * f.valid[m];
		for (const auto &be : kBoneEnds)
			nRes += f.valid[be[0]] && f.valid[be[1]];
	}
	Calibration work = cal;
	auto residuals = [&](const Eigen::VectorXd &x, Eigen::VectorXd *r) {
		unpack(x, &work);
		r->resize(nRes);
		int k = 0;
		for (int v = 0; v < 2; ++v) {
			for (const auto &p : pts) {
				double rr[2];
				if (!pointResidual(work.cam[v], p.X, p.obs[v], rr, nullptr))
					return false;
				(*r)(k++) = rr[0];
				(*r)(k++) = rr[1];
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
			if (pointResidual(cal.cam[v], p.X, p.obs[v], rr, J))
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
	Eigen::VectorXd x = pack(cal, bones);
	const lm::Result res = lm::minimise(fn, &x, opt.maxIterations);
	report->iterations = res.iterations;
	if (!res.ok) {
		report->reason = "the starting calibration puts a marker behind a camera";
		return false;
	}
	Calibration refined = cal;
	unpack(x, &refined);
	report->after = measure(refined, pts, train, held);
	const RefineMeasures &b = report->before, &a = report->after;
	// Accept rules: held-out bone spread must drop, held-out reprojection must not grow by
	// more than 5 % + 0.02 px, and the calibration points must fit no worse than the
	// original calibration predicts unseen points (its leave-one-out RMS) or, when that is
	// unknown or smaller, than 1.25 x their original RMS + 0.05 px. (With thousands of
	// marker residuals against a few points, the points' residual after refinement is close
	// to a held-out figure; an in-sample fit of 8 points is far below the noise level.)
	std::string why;
	if (!(a.heldOutBoneSpreadMm < b.heldOutBoneSpreadMm))
		why = "held-out bone-length spread did not drop (" + fmt("%.2f", b.heldOutBoneSpreadMm) +
		      " -> " + fmt("%.2f", a.heldOutBoneSpreadMm) + " mm)";
	else if (!(a.heldOutMarkerRmsPx <= 1.05 * b.heldOutMarkerRmsPx + 0.02))
		why = "held-out marker reprojection grew (" + fmt("%.3f", b.heldOutMarkerRmsPx) + " -> " +
		      fmt("%.3f", a.heldOutMarkerRmsPx) + " px)";
	else
		for (int v = 0; v < 2 && why.empty(); ++v) {
			const double limit = std::max(cal.cam[v].looRmsPx, 1.25 * b.calibRmsPx[v] + 0.05);
			if (!(a.calibRmsPx[v] <= limit))
				why = std::string("calibration points' residual in the ") + (v ? "right" : "left") +
				      " camera grew (" + fmt("%.3f", b.calibRmsPx[v]) + " -> " +
				      fmt("%.3f", a.calibRmsPx[v]) + " px, limit " + fmt("%.3f", limit) + " px)";
		}
	if (!why.empty()) {
		report->reason = "refinement rejected: " + why;
		return true;
	}
	for (int v = 0; v < 2; ++v)
		refined.cam[v].rmsPx = a.calibRmsPx[v];
	*out = refined;
	report->accepted = true;
	report->reason = "refinement accepted: held-out bone-length spread " + fmt("%.2f", b.heldOutBoneSpreadMm) +
			 " -> " + fmt("%.2f", a.heldOutBoneSpreadMm) + " mm";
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
			      "  %s: calib points %.3f / %.3f px, markers %.3f px, held-out markers %.3f px, "
			      "held-out bone spread %.2f mm, bones %.1f %.1f %.1f %.1f mm\n",
			      name[i], m[i]->calibRmsPx[0], m[i]->calibRmsPx[1], m[i]->markerRmsPx,
			      m[i]->heldOutMarkerRmsPx, m[i]->heldOutBoneSpreadMm, m[i]->boneLengthMm[0],
			      m[i]->boneLengthMm[1], m[i]->boneLengthMm[2], m[i]->boneLengthMm[3]);
		s += buf;
	}
	s += "  " + r.reason + "\n";
	return s;
}

} // namespace mocapi::fw
