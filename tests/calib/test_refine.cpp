// Refinement of a calibration from an actor's markers with constant bone lengths.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "calib/camera_q.hpp"
#include "calib/dlt_fit.hpp"
#include "calib/refine.hpp"
#include "synth.hpp"
#include "support/report.hpp"

namespace mocapi::fw {
namespace {

using test::Rig;

// A seated actor: shoulders near chest height, arms moving at random (but within both
// views), bone lengths constant: l upper 290, l fore 260, r upper 300, r fore 255 mm.
std::vector<MarkerObservationFrame> makeTake(const Rig &rig, int frames, double sigma, unsigned seed,
					     std::vector<std::array<double, 18>> *truth = nullptr)
{
	std::mt19937 rng(seed);
	std::uniform_real_distribution<double> uni(-1.0, 1.0);
	std::normal_distribution<double> noise(0.0, sigma);
	const double lengths[4] = {290, 260, 300, 255};
	std::vector<MarkerObservationFrame> out;
	while (static_cast<int>(out.size()) < frames) {
		double X[6][3];
		const double sway[3] = {30 * uni(rng), 20 * uni(rng), 40 * uni(rng)};
		for (int side = 0; side < 2; ++side) {
			double *s = X[3 * side];
			s[0] = (side == 0 ? 190 : -190) + sway[0];
			s[1] = 250 + sway[1];
			s[2] = sway[2];
			for (int seg = 0; seg < 2; ++seg) {
				// A random direction, mostly down and forward (towards the cameras, +z).
				double d[3] = {uni(rng), -0.3 + uni(rng), 0.5 + 0.5 * uni(rng)};
				const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
				const double *a = X[3 * side + seg];
				double *b = X[3 * side + seg + 1];
				for (int k = 0; k < 3; ++k)
					b[k] = a[k] + lengths[2 * side + seg] * d[k] / n;
			}
		}
		MarkerObservationFrame f;
		int seen = 0;
		for (int m = 0; m < 6; ++m) {
			bool ok = true;
			Pixel p[2];
			for (int v = 0; v < 2 && ok; ++v)
				ok = project(rig.cam[v].cal, X[m], &p[v]) && test::inImage(p[v]);
			if (!ok)
				continue;
			f.valid[m] = true;
			f.left[m] = {p[0].u + noise(rng), p[0].v + noise(rng)};
			f.right[m] = {p[1].u + noise(rng), p[1].v + noise(rng)};
			++seen;
		}
		if (seen == 0)
			continue;
		if (truth) {
			std::array<double, 18> t;
			for (int m = 0; m < 6; ++m)
				for (int k = 0; k < 3; ++k)
					t[3 * m + k] = X[m][k];
			truth->push_back(t);
		}
		out.push_back(f);
	}
	return out;
}

// Mean 3D error of exact observations of fresh points triangulated with `cal`.
double modelError3d(const Calibration &cal, const std::vector<CalibPoint> &fresh)
{
	double sum = 0;
	for (const auto &p : fresh) {
		double X[3];
		EXPECT_TRUE(triangulate(cal, p.obs[0], p.obs[1], X));
		sum += std::hypot(X[0] - p.X[0], X[1] - p.X[1], X[2] - p.X[2]);
	}
	return sum / fresh.size();
}

TEST(CalibRefine, RecoversAPoorCalibrationFromBoneLengths)
{
	const Rig rig = test::makeRig(-0.006, 0.0);
	// The starting point: 8 noisy calibration points, as in the seed paper (distortion
	// cannot be fitted from so few, so the lens is left uncorrected).
	const auto pts = test::makePoints(rig, 8, 0.3, 31, 800, 600, 400);
	Calibration start;
	StereoFitReport fit;
	std::string err;
	ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &start, &fit, &err)) << err;
	const auto frames = makeTake(rig, 240, 0.3, 5);
	const auto fresh = test::makePoints(rig, 300, 0.0, 77, 700, 500, 400);

	Calibration refined;
	RefineReport rep;
	ASSERT_TRUE(refineCalibration(start, pts, frames, &refined, &rep)) << rep.reason;
	for (int v = 0; v < 2; ++v)
		mocapi::test::report("[ numbers  ] start %s: rms %.3f px, LOO %.3f px, %s\n", start.cam[v].name.c_str(),
			    start.cam[v].rmsPx, start.cam[v].looRmsPx, fit.cam[v].decision.c_str());
	mocapi::test::report("%s", formatRefineReport(rep).c_str());
	const double before = modelError3d(start, fresh), after = modelError3d(refined, fresh);
	mocapi::test::report("[ numbers  ] fresh-point 3D error %.2f -> %.2f mm (true calibration 0); k1 %.4f %.4f "
		    "(truth %.4f %.4f)\n",
		    before, after, refined.cam[0].k1, refined.cam[1].k1, rig.cam[0].cal.k1, rig.cam[1].cal.k1);
	EXPECT_TRUE(rep.accepted) << rep.reason;
	for (int v = 0; v < 2; ++v) {  // what is accepted loads in replay
		dsp::CameraQ q;
		std::string e;
		EXPECT_TRUE(makeCameraQ(refined.cam[v], &q, &e)) << e;
		EXPECT_TRUE(lensMapSound(refined.cam[v], &e)) << e;
	}
	EXPECT_GT(rep.framesTraining, 100);
	EXPECT_GT(rep.framesHeldOut, 100);
	EXPECT_LT(rep.after.heldOutBoneSpreadMm, rep.before.heldOutBoneSpreadMm);
	EXPECT_LT(rep.after.heldOutBoneSpreadMm, 2.0);
	EXPECT_LT(rep.after.heldOutMarkerRmsPx, rep.before.heldOutMarkerRmsPx);
	EXPECT_LT(after, 0.5 * before);
	const double trueLengths[4] = {290, 260, 300, 255};
	for (int b = 0; b < kNumBones; ++b)
		EXPECT_NEAR(rep.after.boneLengthMm[b], trueLengths[b], 3.0) << b;
	// The lens: k1 and k2 trade off with each other and with the DLT's focal length over
	// the radii the markers cover, so judge the whole model by its reprojection of fresh
	// points (exact observations: pure model error) and check the distortion's sign and size.
	for (int v = 0; v < 2; ++v) {
		const CalibCamera &t = rig.cam[v].cal, &r = refined.cam[v];
		double ssBefore = 0, ssAfter = 0;
		for (const auto &p : fresh) {
			Pixel qb, qa;
			ASSERT_TRUE(project(start.cam[v], p.X, &qb));
			ASSERT_TRUE(project(r, p.X, &qa));
			ssBefore += std::pow(qb.u - p.obs[v].u, 2) + std::pow(qb.v - p.obs[v].v, 2);
			ssAfter += std::pow(qa.u - p.obs[v].u, 2) + std::pow(qa.v - p.obs[v].v, 2);
		}
		const double rb = std::sqrt(ssBefore / fresh.size()), ra = std::sqrt(ssAfter / fresh.size());
		const Pixel p{t.cx + 250 * 0.6, t.cy + 250 * 0.8};
		const Pixel dt = distort(t, p), dr = distort(r, p);
		const double mt = std::hypot(dt.u - p.u, dt.v - p.v), mr = std::hypot(dr.u - p.u, dr.v - p.v);
		mocapi::test::report("[ numbers  ] %s: fresh-point model error %.3f -> %.3f px; k1 %.4f k2 %.4f, "
			    "displacement at 250 px %.3f px (truth %.3f)\n",
			    r.name.c_str(), rb, ra, r.k1, r.k2, mr, mt);
		EXPECT_LT(ra, 0.6 * rb) << v;  // fresh points reach beyond the arms' reach
		EXPECT_LT(ra, 0.35) << v;
		EXPECT_GT(mr, 0.5 * mt) << v;
		EXPECT_LT(mr, 2.0 * mt) << v;
		EXPECT_LT(dr.u - p.u, 0) << v;  // barrel: pulled towards the centre
	}
}

TEST(CalibRefine, GatesGrossOutliersAndNeedsEnoughFrames)
{
	const Rig rig = test::makeRig(-0.006, 0.0);
	const auto pts = test::makePoints(rig, 24, 0.3, 3, 800, 600, 400);
	Calibration start;
	StereoFitReport fit;
	std::string err;
	ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &start, &fit, &err)) << err;
	auto frames = makeTake(rig, 60, 0.3, 6);
	// Swap the two hands in the right view of every fifth frame (an identity error).
	int swapped = 0;
	for (size_t i = 0; i < frames.size(); i += 5) {
		auto &f = frames[i];
		if (f.valid[2] && f.valid[5]) {
			std::swap(f.right[2], f.right[5]);
			++swapped;
		}
	}
	ASSERT_GT(swapped, 3);
	Calibration out;
	RefineReport rep;
	RefineOptions opt;
	opt.maxIterations = 10;
	opt.leaveOneOutIterations = 4;  // keeps the test quick under qemu
	ASSERT_TRUE(refineCalibration(start, pts, frames, &out, &rep, opt)) << rep.reason;
	EXPECT_GE(rep.gated, 2 * swapped);
	if (!rep.accepted) {
		for (int v = 0; v < 2; ++v)
			EXPECT_EQ(out.cam[v].dlt, start.cam[v].dlt);  // rejected: the input comes back
	}
	// Too few frames: nothing to refine with.
	const std::vector<MarkerObservationFrame> few(frames.begin(), frames.begin() + 10);
	EXPECT_FALSE(refineCalibration(start, pts, few, &out, &rep, opt));
	EXPECT_NE(rep.reason.find("too few usable frames"), std::string::npos) << rep.reason;
	EXPECT_EQ(out.cam[0].dlt, start.cam[0].dlt);
}

TEST(CalibRefine, RejectsWhenBiasedMarkersDragTheWorldFrame)
{
	// A good 24-point calibration and marker centroids biased away from the image centre
	// by 2 % of their radius in the left view (a blob-centroid bias the pipeline might
	// have): fitting the markers lowers their residuals but breaks the world frame, which
	// the calibration-point leave-one-out check must catch.
	const Rig rig = test::makeRig(-0.006, 0.0);
	const auto pts = test::makePoints(rig, 24, 0.3, 3, 800, 600, 400);
	Calibration start;
	StereoFitReport fit;
	std::string err;
	ASSERT_TRUE(calibrateStereo(pts, 640, 480, FitOptions{}, &start, &fit, &err)) << err;
	auto frames = makeTake(rig, 120, 0.3, 8);
	for (auto &f : frames)
		for (auto &p : f.left) {
			p.u += 0.02 * (p.u - 319.5);
			p.v += 0.02 * (p.v - 239.5);
		}
	Calibration out;
	RefineReport rep;
	RefineOptions opt;
	opt.leaveOneOutIterations = 4;  // keeps the test quick under qemu
	ASSERT_TRUE(refineCalibration(start, pts, frames, &out, &rep, opt)) << rep.reason;
	mocapi::test::report("%s", formatRefineReport(rep).c_str());
	EXPECT_FALSE(rep.accepted);
	EXPECT_NE(rep.reason.find("rejected"), std::string::npos) << rep.reason;
	EXPECT_LT(rep.after.markerRmsPx, rep.before.markerRmsPx);  // the markers alone would say "better"
	for (int v = 0; v < 2; ++v)
		EXPECT_EQ(out.cam[v].dlt, start.cam[v].dlt);
}

} // namespace
} // namespace mocapi::fw
