// DLT + distortion fit: recovery from exact and noisy synthetic projections, degenerate
// point sets, and the leave-one-out distortion decision.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "calib/camera_q.hpp"
#include "calib/dlt_fit.hpp"
#include "synth.hpp"
#include "support/report.hpp"

namespace mocapi::fw {
namespace {

using test::makeBoxPoints;
using test::makePoints;
using test::makeRig;
using test::Rig;

double dist3(const double a[3], const double b[3])
{
	return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// Mean and max 3D error of held-out points triangulated from noisy observations.
void heldOutError(const Calibration &cal, const std::vector<CalibPoint> &held, double *mean, double *max)
{
	*mean = *max = 0;
	for (const auto &p : held) {
		double X[3];
		ASSERT_TRUE(triangulate(cal, p.obs[0], p.obs[1], X));
		const double e = dist3(X, p.X);
		*mean += e / held.size();
		*max = std::max(*max, e);
	}
}

// RMS reprojection error (pixels) of held-out points at their true positions.
double heldOutReprojRms(const Calibration &cal, const std::vector<CalibPoint> &held)
{
	double ss = 0;
	for (const auto &p : held) {
		for (int v = 0; v < 2; ++v) {
			Pixel q;
			EXPECT_TRUE(project(cal.cam[v], p.X, &q));
			ss += std::pow(q.u - p.obs[v].u, 2) + std::pow(q.v - p.obs[v].v, 2);
		}
	}
	return std::sqrt(ss / (2 * held.size()));
}

TEST(CalibDlt, ExactProjectionsRecoverTheCamera)
{
	const Rig rig = makeRig();
	const auto pts = makePoints(rig, 12, 0.0, 1);
	const auto fresh = makePoints(rig, 100, 0.0, 2);
	for (int v = 0; v < 2; ++v) {
		CalibCamera c;
		std::string err;
		ASSERT_TRUE(fitCamera(pts, v, 640, 480, 0, &c, &err)) << err;
		EXPECT_LT(c.rmsPx, 1e-7);
		double worst = 0;
		for (const auto &p : fresh) {
			Pixel q;
			ASSERT_TRUE(project(c, p.X, &q));
			worst = std::max(worst, std::hypot(q.u - p.obs[v].u, q.v - p.obs[v].v));
		}
		EXPECT_LT(worst, 1e-6) << "view " << v;
		double C[3];
		ASSERT_TRUE(cameraCentre(c, C));
		EXPECT_LT(dist3(C, rig.cam[v].eye), 1e-4) << "view " << v;
		for (int i = 0; i < 11; ++i)
			EXPECT_NEAR(c.dlt[i], rig.cam[v].cal.dlt[i], 1e-9 * (1 + std::fabs(rig.cam[v].cal.dlt[i])));
	}
	// The linear solution alone is already exact.
	std::array<double, 11> L;
	std::string err;
	ASSERT_TRUE(fitDltLinear(pts, 0, &L, &err)) << err;
	for (int i = 0; i < 11; ++i)
		EXPECT_NEAR(L[i], rig.cam[0].cal.dlt[i], 1e-8 * (1 + std::fabs(rig.cam[0].cal.dlt[i])));
}

void noisyCase(int n, double maxRms, double maxMeanMm, double maxMaxMm)
{
	const Rig rig = makeRig();
	const auto pts = makePoints(rig, n, 0.3, 10 + n);
	const auto held = makePoints(rig, 200, 0.3, 99);
	Calibration cal;
	StereoFitReport rep;
	std::string err;
	ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &cal, &rep, &err)) << err;
	double mean, max;
	heldOutError(cal, held, &mean, &max);
	Calibration truth = rig.truth();
	double meanTruth, maxTruth;
	heldOutError(truth, held, &meanTruth, &maxTruth);
	mocapi::test::report("[ numbers  ] %d points, 0.3 px noise: rms %.3f / %.3f px, LOO %.3f / %.3f px (no dist), "
		    "held-out 3D error mean %.2f max %.2f mm (truth calibration: %.2f / %.2f), distortion %d %d\n",
		    n, cal.cam[0].rmsPx, cal.cam[1].rmsPx, rep.cam[0].looRmsNoDistortionPx,
		    rep.cam[1].looRmsNoDistortionPx, mean, max, meanTruth, maxTruth, rep.cam[0].distortionKept,
		    rep.cam[1].distortionKept);
	for (int v = 0; v < 2; ++v) {
		// Residual near the noise level: E|r|^2 = 2 sigma^2 (2N - p) / 2N.
		EXPECT_LT(cal.cam[v].rmsPx, maxRms);
		EXPECT_GT(cal.cam[v].rmsPx, 0.05);
		EXPECT_EQ(static_cast<int>(rep.cam[v].residualPx.size()), n);
		double C[3];
		ASSERT_TRUE(cameraCentre(cal.cam[v], C));
		EXPECT_LT(dist3(C, rig.cam[v].eye), n < 10 ? 80.0 : 30.0);
	}
	EXPECT_LT(mean, maxMeanMm);
	EXPECT_LT(max, maxMaxMm);
}

// Bounds: the held-out observations carry the same 0.3 px noise, which alone gives about
// 2 mm mean and 8 mm worst error with the true calibration (printed alongside).
TEST(CalibDlt, NoisyEightPoints) { noisyCase(8, 0.45, 8.0, 25.0); }
TEST(CalibDlt, NoisyTwentyFourPoints) { noisyCase(24, 0.5, 4.0, 12.0); }

std::string fitError(const std::vector<CalibPoint> &pts)
{
	Calibration cal;
	StereoFitReport rep;
	std::string err;
	EXPECT_FALSE(calibrateStereo(pts, 640, 480, FitOptions{}, &cal, &rep, &err));
	return err;
}

TEST(CalibDlt, RejectsFivePoints)
{
	const Rig rig = makeRig();
	const std::string err = fitError(makePoints(rig, 5, 0.0, 3));
	EXPECT_NE(err.find("at least 6"), std::string::npos) << err;
	EXPECT_NE(err.find("got 5"), std::string::npos) << err;
}

TEST(CalibDlt, RejectsCoplanarPoints)
{
	const Rig rig = makeRig();
	auto pts = makePoints(rig, 12, 0.0, 4, 700, 500, 0.0);  // all at z = 0
	const std::string err = fitError(pts);
	EXPECT_NE(err.find("coplanar"), std::string::npos) << err;
	// A tilted plane is as bad as an axis-aligned one.
	for (auto &p : pts) {
		p.X[2] = 0.3 * p.X[0] - 0.2 * p.X[1] + 50;
		for (int v = 0; v < 2; ++v)
			ASSERT_TRUE(project(rig.cam[v].cal, p.X, &p.obs[v]));
	}
	EXPECT_NE(fitError(pts).find("coplanar"), std::string::npos);
}

TEST(CalibDlt, RejectsPointsOnTwoSkewLinesAsNearSingular)
{
	// Not coplanar (the 3D cloud has full rank), yet the DLT is not determined: the
	// system's null space has more than one dimension.
	const Rig rig = makeRig();
	std::vector<CalibPoint> pts;
	for (int line = 0; line < 2; ++line) {
		for (int i = 0; i < 4; ++i) {
			CalibPoint p;
			const double t = -300 + 200 * i;
			p.X[0] = line == 0 ? t : 0;
			p.X[1] = line == 0 ? 0 : t;
			p.X[2] = line == 0 ? -200 : 200;
			for (int v = 0; v < 2; ++v)
				ASSERT_TRUE(project(rig.cam[v].cal, p.X, &p.obs[v]));
			pts.push_back(p);
		}
	}
	std::string err;
	EXPECT_TRUE(checkPointSet(pts, &err)) << err;
	err = fitError(pts);
	EXPECT_NE(err.find("near-singular"), std::string::npos) << err;
	EXPECT_NE(err.find("camera left"), std::string::npos) << err;
}

TEST(CalibDlt, RejectsDuplicatedPoints)
{
	const Rig rig = makeRig();
	auto pts = makePoints(rig, 10, 0.0, 5);
	pts[7] = pts[2];
	const std::string err = fitError(pts);
	EXPECT_NE(err.find("duplicated"), std::string::npos) << err;
	EXPECT_NE(err.find("point 3"), std::string::npos) << err;
	EXPECT_NE(err.find("point 8"), std::string::npos) << err;
}

TEST(CalibDlt, RejectsPointBehindCamera)
{
	const Rig rig = makeRig();
	auto pts = makePoints(rig, 12, 0.0, 6);
	// A point behind the left camera (beyond its centre, away from the origin), with the
	// pixels its pinhole equations give: consistent with the fit, but on the wrong side.
	CalibPoint &p = pts[4];
	for (int k = 0; k < 3; ++k)
		p.X[k] = rig.cam[0].eye[k] * 1.3 + (k == 0 ? 40.0 : 0.0);
	const auto &L = rig.cam[0].cal.dlt;
	const double w = L[8] * p.X[0] + L[9] * p.X[1] + L[10] * p.X[2] + 1;
	ASSERT_LT(w, 0);
	p.obs[0] = {(L[0] * p.X[0] + L[1] * p.X[1] + L[2] * p.X[2] + L[3]) / w,
		    (L[4] * p.X[0] + L[5] * p.X[1] + L[6] * p.X[2] + L[7]) / w};
	const std::string err = fitError(pts);
	EXPECT_NE(err.find("camera left"), std::string::npos) << err;
	EXPECT_NE(err.find("point 5"), std::string::npos) << err;
	EXPECT_NE(err.find("behind the camera"), std::string::npos) << err;
}

TEST(CalibDlt, AdvisesOnPoorSpread)
{
	const Rig rig = makeRig();
	const auto pts = makePoints(rig, 12, 0.1, 7, 200, 150, 150);
	Calibration cal;
	StereoFitReport rep;
	std::string err;
	ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &cal, &rep, &err)) << err;
	EXPECT_LT(rep.cam[0].hullShare, 0.3);
	EXPECT_GT(rep.cam[0].hullShare, 0.0);
	EXPECT_LE(rep.cam[0].hullShare, rep.cam[0].bboxShare);
	bool advised = false;
	for (const auto &a : rep.advice)
		advised = advised || a.find("cover only") != std::string::npos;
	EXPECT_TRUE(advised);
	EXPECT_GT(rep.extentMm[0], 250);
	EXPECT_LE(rep.extentMm[0], 400);
	const std::string text = formatReport(pts, cal, rep);
	EXPECT_NE(text.find("advice:"), std::string::npos);
	EXPECT_NE(text.find("camera left: rms"), std::string::npos);
}

// The model kept is the one with the lowest leave-one-out RMS among no distortion and the
// distortion models the points support (lensSupport).
void expectDecisionFollowsLoo(const CameraFitReport &r, const CalibCamera &c)
{
	ASSERT_GE(r.looRmsPx[0], 0);
	int best = 0;
	for (int t = 1; t <= kMaxDistortionTerms; ++t)
		if (r.supported[t] && r.looRmsPx[t] >= 0 && r.looRmsPx[t] < r.looRmsPx[best])
			best = t;
	EXPECT_EQ(r.distortionTerms, best) << r.decision;
	EXPECT_EQ(r.distortionKept, best > 0) << r.decision;
	EXPECT_EQ(c.k1 != 0.0, best > 0);
	EXPECT_EQ(c.k2 != 0.0, best > 1);
	EXPECT_DOUBLE_EQ(c.looRmsPx, r.looRmsPx[best]);
	EXPECT_NE(r.decision.find(best > 0 ? "kept" : "rejected"), std::string::npos) << r.decision;
}

TEST(CalibDistortion, KeptWithTwentyFourPointsAndReducesHeldOutError)
{
	// k1 = -0.006 (s = W/2 = 320): the image corner (r = 400 px = 1.25 s) moves
	// 400 * 0.006 * 1.5625 = 3.75 px, like tools/synth's default (k1 = -0.02 with s = f).
	const Rig rig = makeRig(-0.006, 0.0);
	{
		const Pixel d = distort(rig.cam[0].cal, Pixel{0, 0});
		EXPECT_NEAR(std::hypot(d.u, d.v), 3.75, 0.05);
	}
	const auto heldExact = makePoints(rig, 300, 0.0, 22, 800, 600, 400);
	const auto heldNoisy = makePoints(rig, 300, 0.3, 23, 800, 600, 400);
	int kept = 0;
	double reprojK = 0, reproj0 = 0, errK = 0, err0 = 0;
	const int kSeeds = 4;
	for (unsigned seed = 1; seed <= kSeeds; ++seed) {
		const auto pts = makePoints(rig, 24, 0.3, seed, 800, 600, 400);
		Calibration withK, withoutK;
		StereoFitReport rep, rep0;
		std::string err;
		ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &withK, &rep, &err)) << err;
		FitOptions none;
		none.tryDistortion = false;
		ASSERT_TRUE(calibrateStereo(pts, 640, 480, none, &withoutK, &rep0, &err)) << err;
		for (int v = 0; v < 2; ++v) {
			mocapi::test::report("[ numbers  ] 24 points seed %u view %d: %s\n", seed, v, rep.cam[v].decision.c_str());
			expectDecisionFollowsLoo(rep.cam[v], withK.cam[v]);
			kept += rep.cam[v].distortionKept;
			if (rep.cam[v].distortionTerms == 1) {
				EXPECT_NEAR(withK.cam[v].k1, rig.cam[v].cal.k1, 0.004);
			}
			EXPECT_EQ(withoutK.cam[v].k1, 0.0);
			EXPECT_NEAR(rep0.cam[v].looRmsPx[0], rep.cam[v].looRmsPx[0], 1e-12);
		}
		const double rk = heldOutReprojRms(withK, heldExact), r0 = heldOutReprojRms(withoutK, heldExact);
		double meanK, maxK, mean0, max0;
		heldOutError(withK, heldNoisy, &meanK, &maxK);
		heldOutError(withoutK, heldNoisy, &mean0, &max0);
		mocapi::test::report("[ numbers  ] 24 points seed %u: LOO left %.3f/%.3f/%.3f right %.3f/%.3f/%.3f px "
			    "(none/k1/k1k2) -> terms %d %d; held-out model error %.3f vs %.3f px, "
			    "3D mean %.2f vs %.2f mm (chosen vs no distortion)\n",
			    seed, rep.cam[0].looRmsPx[0], rep.cam[0].looRmsPx[1], rep.cam[0].looRmsPx[2],
			    rep.cam[1].looRmsPx[0], rep.cam[1].looRmsPx[1], rep.cam[1].looRmsPx[2],
			    rep.cam[0].distortionTerms, rep.cam[1].distortionTerms, rk, r0, meanK, mean0);
		reprojK += rk / kSeeds;
		reproj0 += r0 / kSeeds;
		errK += meanK / kSeeds;
		err0 += mean0 / kSeeds;
	}
	EXPECT_GE(kept, 6);  // of 8 decisions
	EXPECT_LT(reprojK, reproj0);
	EXPECT_LT(errK, err0);
}

TEST(CalibDistortion, EightPointsDecisionFollowsLeaveOneOut)
{
	const Rig rig = makeRig(-0.006, 0.0);
	int rejected = 0;
	for (unsigned seed = 30; seed < 34; ++seed) {
		const auto pts = makePoints(rig, 8, 0.3, seed, 800, 600, 400);
		Calibration cal;
		StereoFitReport rep;
		std::string err;
		ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &cal, &rep, &err)) << err;
		for (int v = 0; v < 2; ++v) {
			const auto &r = rep.cam[v];
			mocapi::test::report("[ numbers  ] 8 points seed %u view %d: LOO %.3f/%.3f/%.3f px (none/k1/k1k2) -> %s\n",
				    seed, v, r.looRmsPx[0], r.looRmsPx[1], r.looRmsPx[2], r.decision.c_str());
			ASSERT_GE(r.looRmsPx[1], 0);
			ASSERT_GE(r.looRmsPx[2], 0);
			expectDecisionFollowsLoo(r, cal.cam[v]);
			rejected += !r.distortionKept;
		}
	}
	// 8 points leave 3 to 5 degrees of freedom: overfitting should be the rule.
	EXPECT_GE(rejected, 4);
}

// 3D RMS (mm) of held-out points triangulated from their noisy observations.
double heldOutRms(const Calibration &cal, const std::vector<CalibPoint> &held)
{
	double ss = 0;
	for (const auto &p : held) {
		double X[3];
		if (!triangulate(cal, p.obs[0], p.obs[1], X))
			return 1e9;
		ss += std::pow(dist3(X, p.X), 2);
	}
	return std::sqrt(ss / held.size());
}

// What the leave-one-out rule alone would keep (the lowest LOO among none, k1, k1+k2).
Calibration looOnly(const std::vector<CalibPoint> &pts, const StereoFitReport &rep)
{
	Calibration cal;
	for (int v = 0; v < 2; ++v) {
		int best = 0;
		for (int t = 1; t <= kMaxDistortionTerms; ++t)
			if (rep.cam[v].looRmsPx[t] >= 0 && rep.cam[v].looRmsPx[t] < rep.cam[v].looRmsPx[best])
				best = t;
		std::string err;
		EXPECT_TRUE(fitCamera(pts, v, 640, 480, best, &cal.cam[v], &err)) << err;
	}
	return cal;
}

// Compact covers (a 900 x 700 x 400 mm box, 24 or 8 points, about 20 % of each image) with
// strong barrel lenses: what is written must load (makeCameraQ), keep no pincushion k1, and
// triangulate points spread over the whole working volume no worse than plain DLT.
void compactCase(int n, double k1, double k2, unsigned seeds, int *looFolds, int *keptViews)
{
	Rig rig = makeRig(k1, k2);
	const auto held = makePoints(rig, 300, 0.3, 99, 800, 600, 400);
	for (unsigned seed = 1; seed <= seeds; ++seed) {
		const auto pts = makeBoxPoints(rig, n, 0.3, seed);
		ASSERT_EQ(pts.size(), static_cast<size_t>(n));
		Calibration cal, plain;
		StereoFitReport rep, rep0;
		std::string err;
		ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &cal, &rep, &err)) << err;
		FitOptions none;
		none.tryDistortion = false;
		ASSERT_TRUE(calibrateStereo(pts, 640, 480, none, &plain, &rep0, &err)) << err;
		const Calibration loo = looOnly(pts, rep);
		for (int v = 0; v < 2; ++v) {
			dsp::CameraQ q;
			EXPECT_TRUE(makeCameraQ(cal.cam[v], &q, &err)) << err;
			std::string why;
			EXPECT_TRUE(lensMapSound(cal.cam[v], &why)) << why;
			EXPECT_LE(cal.cam[v].k1, 0.0) << "pincushion kept for a barrel lens: " << rep.cam[v].decision;
			*looFolds += !makeCameraQ(loo.cam[v], &q, &err);
			*keptViews += rep.cam[v].distortionKept;
			if (n < kMinDistortionPoints) {
				EXPECT_EQ(rep.cam[v].distortionTerms, 0) << rep.cam[v].decision;
			}
			if (std::getenv("CALIB_VERBOSE"))
				mocapi::test::report("    view %d: %s\n", v, rep.cam[v].decision.c_str());
			expectDecisionFollowsLoo(rep.cam[v], cal.cam[v]);
		}
		const double e = heldOutRms(cal, held), e0 = heldOutRms(plain, held), el = heldOutRms(loo, held);
		mocapi::test::report("[ numbers  ] box %d k1 %.3f k2 %.3f seed %u: cover %.0f/%.0f %%, terms %d %d (LOO alone %d %d), "
			    "held-out 3D RMS %.2f mm (plain DLT %.2f, LOO alone %.2f)\n",
			    n, k1, k2, seed, 100 * rep.cam[0].hullShare, 100 * rep.cam[1].hullShare,
			    rep.cam[0].distortionTerms, rep.cam[1].distortionTerms, loo.cam[0].k1 != 0 ? (loo.cam[0].k2 != 0 ? 2 : 1) : 0,
			    loo.cam[1].k1 != 0 ? (loo.cam[1].k2 != 0 ? 2 : 1) : 0, e, e0, el);
		EXPECT_LE(e, e0 * 1.02 + 0.05) << "worse than plain DLT";
	}
}

TEST(CalibDistortion, CompactCoverStrongBarrelNeverFoldsAndBeatsPlainDlt)
{
	// k1 with s = W/2: -0.05 is tools/synth's k1 = -0.15 (s = f = 550), 40 px at the corners.
	int looFolds = 0, kept = 0;
	for (double k1 : {-0.02, -0.035, -0.05, -0.065})
		compactCase(24, k1, k1 == -0.05 ? 0.004 : 0.0, 3, &looFolds, &kept);
	mocapi::test::report("[ numbers  ] 24-point box: LOO alone would write %d camera(s) replay refuses; kept distortion "
		    "in %d of 24 views\n", looFolds, kept);
}

TEST(CalibDistortion, EightPointBoxKeepsPlainDlt)
{
	int looFolds = 0, kept = 0;
	for (double k1 : {-0.02, -0.05})
		compactCase(8, k1, 0.0, 3, &looFolds, &kept);
	EXPECT_EQ(kept, 0);
	mocapi::test::report("[ numbers  ] 8-point box: LOO alone would write %d camera(s) replay refuses\n", looFolds);
}

TEST(CalibDistortion, SixPointsCannotTestDistortion)
{
	const Rig rig = makeRig();
	const auto pts = makePoints(rig, 6, 0.2, 40);
	Calibration cal;
	StereoFitReport rep;
	std::string err;
	ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &cal, &rep, &err)) << err;
	EXPECT_FALSE(rep.cam[0].distortionKept);
	EXPECT_NE(rep.cam[0].decision.find("too few points"), std::string::npos) << rep.cam[0].decision;
	EXPECT_LT(rep.cam[0].looRmsPx[1], 0);
	EXPECT_LT(rep.cam[0].looRmsPx[2], 0);
	EXPECT_LT(rep.cam[0].looRmsPx[0], 0);  // 5 points left cannot fit 11 parameters

}

} // namespace
} // namespace mocapi::fw
