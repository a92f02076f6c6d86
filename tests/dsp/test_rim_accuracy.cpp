// Accuracy of the rim centre on rasterised whole, bitten, hollowed and border-clipped discs,
// against the plain centroid (a table is printed with MOCAPI_TEST_REPORT=1).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "dsp/rim.hpp"
#include "dsp/tracker.hpp"
#include "rim_reference.hpp"
#include "yuv_frames.hpp"
#include "support/colour.hpp"
#include "support/report.hpp"

using namespace mocapi::dsp;
using namespace mocapi::dsp::rim_test;

namespace {

struct Stats {
	std::string name;
	int n = 0, failed = 0;
	double rimSum = 0, rimWorst = 0, cenSum = 0, cenWorst = 0, radSum = 0, radWorst = 0;
	int big = 0;              // samples whose centroid is more than 2 px off
	double rimWorstBig = 0;   // worst rim error among those
	double cenMinBig = 1e9;   // smallest centroid error among them (> 2 by definition)
	void add(double rimErr, double cenErr, double radErr)
	{
		n++;
		rimSum += rimErr;
		rimWorst = std::max(rimWorst, rimErr);
		cenSum += cenErr;
		cenWorst = std::max(cenWorst, cenErr);
		radSum += std::abs(radErr);
		radWorst = std::max(radWorst, std::abs(radErr));
		if (cenErr > 2.0) {
			big++;
			rimWorstBig = std::max(rimWorstBig, rimErr);
		}
	}
	double rimMean() const { return rimSum / std::max(n, 1); }
	double cenMean() const { return cenSum / std::max(n, 1); }
	double radMean() const { return radSum / std::max(n, 1); }
};

void printHeader()
{
	mocapi::test::report("%-22s %5s %4s | %-15s | %-15s | %-15s | %s\n", "case (px)", "n", "fail", "rim centre mean/max",
		    "centroid mean/max", "radius err mean/max", "centroid>2px: n, rim max");
}

void printRow(const Stats &s)
{
	mocapi::test::report("%-22s %5d %4d | %6.3f %7.3f | %6.3f %7.3f | %6.3f %7.3f | %4d %6.3f\n", s.name.c_str(), s.n, s.failed,
		    s.rimMean(), s.rimWorst, s.cenMean(), s.cenWorst, s.radMean(), s.radWorst, s.big, s.rimWorstBig);
}

// One sample: a plane w x h whose pixel (x, y) is set when inside(x, y); the true circle
// (cx, cy, R). Adds the rim and centroid errors to st; returns false when there is no fit.
template <typename Inside>
bool measure(Stats &st, int32_t w, int32_t h, int32_t pad, double cx, double cy, double R, Inside inside)
{
	Plane pl(w, h, pad);
	double sx = 0, sy = 0, area = 0;
	for (int32_t y = 0; y < h; y++)
		for (int32_t x = 0; x < w; x++)
			if (inside(double(x), double(y))) {
				pl.set(x, y);
				sx += x;
				sy += y;
				area++;
			}
	if (area == 0) {
		st.failed++;
		return false;
	}
	const RimBox box = boundingBox(pl.p);
	const std::vector<RimPoint> pts = fastOutline(pl.p, box);
	const RimCircle c = fit(pts);
	if (c.rQ16 <= 0) {
		st.failed++;
		return false;
	}
	const double rimErr = std::hypot(q16(c.cxQ16) - cx, q16(c.cyQ16) - cy);
	const double cenErr = std::hypot(sx / area - cx, sy / area - cy);
	st.add(rimErr, cenErr, q16(c.rQ16) - R);
	return true;
}

// Area fraction of a disc beyond a chord at distance d (0 <= d <= R) from its centre.
double capFraction(double dOverR)
{
	return (std::acos(dOverR) - dOverR * std::sqrt(1 - dOverR * dOverR)) / kPi;
}

} // namespace

TEST(RimAccuracy, WholeDiscs)
{
	std::mt19937 rng(1001);
	std::uniform_real_distribution<double> u(0, 1);
	const double bands[][2] = {{3, 6}, {6, 12}, {12, 25}, {25, 40}};
	const char *names[] = {"whole R 3-6", "whole R 6-12", "whole R 12-25", "whole R 25-40"};
	std::vector<Stats> all;
	printHeader();
	for (int b = 0; b < 4; b++) {
		Stats st{names[b]};
		for (int t = 0; t < 300; t++) {
			const double R = bands[b][0] + u(rng) * (bands[b][1] - bands[b][0]);
			const int32_t w = int32_t(2 * R) + 8 + int32_t(rng() % 7), h = int32_t(2 * R) + 8 + int32_t(rng() % 7);
			const double cx = w / 2.0 + u(rng) - 0.5, cy = h / 2.0 + u(rng) - 0.5;
			measure(st, w, h, int32_t(rng() % 2), cx, cy, R,
				[&](double x, double y) { return inDisc(x, y, cx, cy, R); });
		}
		printRow(st);
		all.push_back(st);
	}
	// Measured worst (mean) rim centre errors: 0.30 (0.082), 0.18 (0.060), 0.145 (0.042),
	// 0.11 (0.031) px; the binary mask's own digitisation limits it (the centroid of the
	// same pixels does no better). Radius to the pixel edges within 0.18 px of the true one.
	const double worst[] = {0.35, 0.21, 0.17, 0.13}, mean[] = {0.10, 0.07, 0.05, 0.037},
		     radius[] = {0.20, 0.21, 0.10, 0.08};
	for (size_t b = 0; b < all.size(); b++) {
		const Stats &st = all[b];
		SCOPED_TRACE(st.name);
		EXPECT_EQ(st.failed, 0);
		EXPECT_LT(st.rimWorst, worst[b]);
		EXPECT_LT(st.rimMean(), mean[b]);
		EXPECT_LT(st.radWorst, radius[b]);
	}
}

namespace {

enum class Bite { kStrip, kHalfPlane, kRingArm, kBorder, kCorner };

// One bitten disc of radius R at a random sub-pixel centre, measured into st.
void biteSample(Bite kind, double R, std::mt19937 &rng, Stats &st)
{
	std::uniform_real_distribution<double> u(0, 1);
	const int32_t w = int32_t(2 * R) + 8 + int32_t(rng() % 7), h = int32_t(2 * R) + 8 + int32_t(rng() % 7);
	const int32_t pad = int32_t(rng() % 2);
	double cx = w / 2.0 + u(rng) - 0.5, cy = h / 2.0 + u(rng) - 0.5;
	const double th = u(rng) * 2 * kPi, ux = std::cos(th), uy = std::sin(th);
	switch (kind) {
	case Bite::kStrip: {
		// A limb entering from one side toward the centre: a rotated strip of width
		// 0.3-0.8 R, offset sideways up to 0.3 R, ending between 0.5 R short of the
		// centre and 0.2 R past it.
		const double width = (0.3 + 0.5 * u(rng)) * R, off = (u(rng) - 0.5) * 0.6 * R;
		const double end = (u(rng) * 0.7 - 0.5) * R;
		measure(st, w, h, pad, cx, cy, R, [&](double x, double y) {
			const double dx = x - cx, dy = y - cy;
			const double along = dx * ux + dy * uy, across = -dx * uy + dy * ux;
			return inDisc(x, y, cx, cy, R) && !(along > -end && std::abs(across - off) < width / 2);
		});
		break;
	}
	case Bite::kHalfPlane: {
		// A straight cut removing 5-45 % of the area (chord distance by bisection).
		const double frac = 0.05 + 0.40 * u(rng);
		double lo = 0, hi = 1;  // capFraction falls from 0.5 at 0 to 0 at 1
		for (int i = 0; i < 60; i++) {
			const double mid = (lo + hi) / 2;
			(capFraction(mid) > frac ? lo : hi) = mid;
		}
		const double d = lo * R;
		measure(st, w, h, pad, cx, cy, R, [&](double x, double y) {
			return inDisc(x, y, cx, cy, R) && (x - cx) * ux + (y - cy) * uy < d;
		});
		break;
	}
	case Bite::kRingArm: {
		// An arm pointing at the camera: an inner disc (0.35-0.6 R, off centre by up to
		// 0.15 R) and the upper arm, a strip as wide as 0.6-1 of the inner disc from its
		// centre out past the rim.
		const double ri = (0.35 + 0.25 * u(rng)) * R, oa = u(rng) * 2 * kPi, od = u(rng) * 0.15 * R;
		const double ix = cx + od * std::cos(oa), iy = cy + od * std::sin(oa);
		const double width = 2 * ri * (0.6 + 0.4 * u(rng));
		measure(st, w, h, pad, cx, cy, R, [&](double x, double y) {
			const double dx = x - ix, dy = y - iy;
			const double along = dx * ux + dy * uy, across = -dx * uy + dy * ux;
			const bool arm = along > 0 && std::abs(across) < width / 2;
			return inDisc(x, y, cx, cy, R) && !inDisc(x, y, ix, iy, ri) && !arm;
		});
		break;
	}
	case Bite::kBorder:
	case Bite::kCorner: {
		// The centre 0-0.8 R inside one border (from the outer edge of the border
		// pixels, -0.5), or inside two (a corner: a quarter to ~0.8 of the disc shows).
		const int side = int(rng() % 4);
		const double in = -0.5 + u(rng) * 0.8 * R;
		(side & 1 ? cy : cx) = side & 2 ? (side & 1 ? h : w) - 1 - in : in;
		if (kind == Bite::kCorner)
			(side & 1 ? cx : cy) = -0.5 + u(rng) * 0.8 * R;
		measure(st, w, h, pad, cx, cy, R, [&](double x, double y) { return inDisc(x, y, cx, cy, R); });
		break;
	}
	}
}

} // namespace

// Partly hidden discs: the rim centre against the plain centroid of what is left.
TEST(RimAccuracy, BittenDiscs)
{
	std::mt19937 rng(2002);
	std::uniform_real_distribution<double> u(0, 1);
	struct Case {
		Bite kind;
		const char *name;
	};
	const Case cases[] = {{Bite::kStrip, "strip"}, {Bite::kHalfPlane, "cut 5-45%"}, {Bite::kRingArm, "ring+arm"},
			      {Bite::kBorder, "border"}, {Bite::kCorner, "corner"}};
	const double bands[][2] = {{8, 16}, {16, 40}};
	std::vector<Stats> all;
	printHeader();
	for (const Case &cs : cases)
		for (const auto &band : bands) {
			char name[64];
			std::snprintf(name, sizeof(name), "%s R %g-%g", cs.name, band[0], band[1]);
			Stats st{name};
			for (int t = 0; t < 200; t++)
				biteSample(cs.kind, band[0] + u(rng) * (band[1] - band[0]), rng, st);
			printRow(st);
			all.push_back(st);
		}
	// Bounds: measured worst rim error + ~15 %, and where the centroid is off by more
	// than 2 px. Strips, rings and single-border clips stay within 0.5 px everywhere;
	// a straight cut on small discs and corner clips (a quarter of the rim left) do not.
	// Measured worst with six fits and a 0.75 px trim (four fits and 1 px before):
	// strip 0.159, 0.084 (0.159, 0.088); cut 0.553, 0.222 (0.646, 0.344); ring 0.171,
	// 0.126, border 0.445, 0.273, corner 1.086, 1.193 (all as before).
	const double worst[] = {0.185, 0.10, 0.64, 0.26, 0.20, 0.15, 0.52, 0.32, 1.25, 1.37};
	ASSERT_EQ(all.size(), std::size(worst));
	for (size_t k = 0; k < all.size(); k++) {
		const Stats &s = all[k];
		SCOPED_TRACE(s.name);
		EXPECT_EQ(s.failed, 0);
		EXPECT_GT(s.big, 0);  // the case does pull the centroid away
		EXPECT_LT(s.rimWorst, worst[k]);
		EXPECT_LT(s.rimMean() * 10, s.cenMean());  // at least 10x better on average
		if (k < 8 && k != 2) {
			EXPECT_LT(s.rimWorstBig, 0.5);
		}
	}
}
