// The rim circle fit (dsp/rim.hpp): fitRim against a real-number Kasa fit with the same
// trimming rule (rim_reference.hpp) on random arcs, and its degenerate inputs (too few, too
// many or too large outlines, straight and nearly straight ones, small blocks and octants).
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

TEST(RimFit, MatchesRealNumberReference)
{
	// fitRim must equal one outcome the real-number reference allows (refSearch): fit or no
	// fit alike; centre, radius and rms within 0.005 px for well-conditioned fits (rounding
	// bound <= 0.005 px), 0.02 px plus twice the bound for ill-conditioned ones (short arcs
	// of few points); the same inlier count, exactly (the ambiguity is in which outcome, not
	// in the count: each branch of the trimming is an outcome of its own); octants
	// consistent. A walk cut short before a match is "given up": fewer than 2 % of cases.
	constexpr double kWellSens = 0.005, kWellTol = 0.005;
	std::mt19937 rng(31337);
	double worstC = 0, worstR = 0, worstRms = 0, worstIll = 0, givenUpSens = 0;
	int cases = 0, compared = 0, givenUp = 0, givenUpWell = 0, refused = 0, illConditioned = 0, flipped = 0;
	int maxFlips = 0, maxStates = 0;
	long totalStates = 0;
	auto check = [&](const std::vector<RimPoint> &p, const char *what) {
		cases++;
		const RimCircle got = fit(p);
		SCOPED_TRACE(::testing::Message() << what << " n=" << p.size());
		const bool gotOk = got.rQ16 > 0;
		auto errors = [&](const RefFit &f, double *ec, double *er, double *erms) {
			*ec = std::max(std::abs(q16(got.cxQ16) - f.cx), std::abs(q16(got.cyQ16) - f.cy));
			*er = std::abs(q16(got.rQ16) - f.r);
			*erms = std::abs(q16(got.rmsQ16) - f.rms);
		};
		auto matches = [&](const RefFit &f) {
			if (f.ok != gotOk || got.points != p.size())
				return false;
			if (!f.ok)
				return got.cxQ16 == 0 && got.cyQ16 == 0 && got.rmsQ16 == 0 && got.inliers == 0 && got.octants == 0;
			const double tol = f.sensPx <= kWellSens ? kWellTol : 0.02 + 2 * f.sensPx;
			double ec, er, erms;
			errors(f, &ec, &er, &erms);
			return ec < tol && er < tol && erms < tol && got.inliers == f.inliers &&
			       (got.octants & f.surelyOct) == f.surelyOct && (got.octants & ~f.maybeOct) == 0;
		};
		const RefSearch s = refSearch(p, matches);
		totalStates += s.states;
		if (!s.accepted) {
			if (!s.complete) {
				givenUp++;
				givenUpWell += s.worstSens <= kWellSens;
				givenUpSens = std::max(givenUpSens, s.worstSens);
				return;
			}
			// Every allowed outcome was tried and none matches: show the nearest.
			const RefFit *near = nullptr;
			double nearE = 1e30;
			for (const RefFit &f : s.outs) {
				const double e = f.ok != gotOk ? 1e20 : f.ok ? std::hypot(q16(got.cxQ16) - f.cx, q16(got.cyQ16) - f.cy) : 0;
				if (e < nearE) {
					nearE = e;
					near = &f;
				}
			}
			ASSERT_NE(near, nullptr);
			ADD_FAILURE() << "fitRim (" << q16(got.cxQ16) << ", " << q16(got.cyQ16) << ") r " << q16(got.rQ16) << " rms "
				      << q16(got.rmsQ16) << ", " << got.inliers << " of " << got.points << " inliers, octants "
				      << std::hex << int(got.octants) << std::dec << " matches none of " << s.outs.size()
				      << " reference outcomes; nearest: ok " << near->ok << " (" << near->cx << ", " << near->cy
				      << ") r " << near->r << " rms " << near->rms << ", " << near->inliers << " inliers, octants sure "
				      << std::hex << int(near->surelyOct) << " maybe " << int(near->maybeOct) << std::dec
				      << ", rounding bound " << near->sensPx << " px";
			return;
		}
		const RefFit &best = s.outs.back();
		maxStates = std::max(maxStates, s.states);
		flipped += s.flips > 0;
		maxFlips = std::max(maxFlips, s.flips);
		if (!best.ok) {
			refused++;
			return;
		}
		double ec, er, erms;
		errors(best, &ec, &er, &erms);
		if (best.sensPx <= kWellSens) {
			compared++;
			worstC = std::max(worstC, ec);
			worstR = std::max(worstR, er);
			worstRms = std::max(worstRms, erms);
		} else {
			illConditioned++;
			worstIll = std::max(worstIll, ec);
		}
	};
	for (int t = 0; t < 3000; t++)
		check(randomArc(rng), "arc");
	// rimOutline output of random bitten discs.
	std::uniform_real_distribution<double> u(0, 1);
	for (int t = 0; t < 300; t++) {
		const double R = 3 + u(rng) * 60;
		const int32_t w = int32_t(2 * R) + 10 + int32_t(rng() % 5), h = int32_t(2 * R) + 10 + int32_t(rng() % 5);
		Plane pl(w, h, 0);
		const double cx = w / 2.0 + u(rng) - 0.5, cy = h / 2.0 + u(rng) - 0.5;
		const double b = u(rng) * 2 * kPi, depth = (u(rng) - 0.3) * R;
		for (int32_t y = 0; y < h; y++)
			for (int32_t x = 0; x < w; x++) {
				const double dx = x - cx, dy = y - cy;
				if (dx * dx + dy * dy < R * R && dx * std::cos(b) + dy * std::sin(b) < depth + R * 0.2)
					pl.set(x, y);
			}
		const RimBox box = boundingBox(pl.p);
		check(fastOutline(pl.p, box), "blob");
	}
	// Extreme spans: full 256 px squares and 128 px circles at far-off coordinates
	// (the largest moments rim.hpp's overflow budget allows).
	for (int t = 0; t < 40; t++) {
		std::vector<RimPoint> p;
		const int32_t X0 = 2 * int32_t(rng() % 32000), Y0 = 2 * int32_t(rng() % 32000);
		if (t & 1) {
			for (int32_t i = 0; i < 256; i++) {
				p.push_back({X0 + 2 * i, Y0 - 1});
				p.push_back({X0 + 2 * i, Y0 + 511});
				p.push_back({X0 - 1, Y0 + 2 * i});
				p.push_back({X0 + 511, Y0 + 2 * i});
			}
			if (t & 2)
				p.resize(size_t(kRimMaxPoints - int(rng() % 300)));
		} else {
			const int n = kRimMaxPoints - int(rng() % 200);
			for (int i = 0; i < n; i++) {
				const double a = u(rng) * 2 * kPi;
				p.push_back({X0 + int32_t(std::lround(256 * std::cos(a))), Y0 + int32_t(std::lround(256 * std::sin(a)))});
			}
		}
		check(p, "extreme");
	}
	mocapi::test::report("fitRim vs real-number reference, %d cases: %d well-conditioned fits matched (worst |dc| %.5f px, "
		    "|dr| %.5f px, |drms| %.5f px), %d ill-conditioned (worst |dc| %.4f px), %d refused by both; "
		    "%d matched only past a flipped threshold point (at most %d flips), at most %d fits to a match, "
		    "%ld in all; %d given up (%.2f %%, %d of them well-conditioned, worst rounding bound %.4f px)\n",
		    cases, compared, worstC, worstR, worstRms, illConditioned, worstIll, refused, flipped, maxFlips,
		    maxStates, totalStates, givenUp, 100.0 * givenUp / cases, givenUpWell, givenUpSens);
	EXPECT_GT(compared, 3000);
	EXPECT_LT(givenUp * 50, cases);  // < 2 %
	EXPECT_LT(worstC, kWellTol);  // measured 0.0025: the q12 centre and the rounded moments
	EXPECT_LT(worstR, kWellTol);
}


// ---------------------------------------------------------------------------
// Degenerate inputs
// ---------------------------------------------------------------------------

namespace {

std::vector<RimPoint> circlePoints(int n, double cxHalf, double cyHalf, double rHalf, double a0 = 0.1,
				   double extent = 2 * kPi)
{
	std::vector<RimPoint> p;
	for (int i = 0; i < n; i++) {
		const double a = a0 + extent * i / n;
		p.push_back({int32_t(std::lround(cxHalf + rHalf * std::cos(a))), int32_t(std::lround(cyHalf + rHalf * std::sin(a)))});
	}
	return p;
}

void expectNoFit(const RimCircle &c)
{
	EXPECT_EQ(c.rQ16, 0);
	EXPECT_EQ(c.cxQ16, 0);
	EXPECT_EQ(c.cyQ16, 0);
	EXPECT_EQ(c.inliers, 0);
	EXPECT_EQ(c.octants, 0);
}

} // namespace

TEST(RimFit, TooFewTooManyAndTooLarge)
{
	// 7 points: refused; 8 on the same circle (r = 10 px at (50, 60) px): fitted.
	const std::vector<RimPoint> eight = circlePoints(8, 100, 120, 20);
	expectNoFit(fit(std::vector<RimPoint>(eight.begin(), eight.begin() + kRimMinPoints - 1)));
	const RimCircle c8 = fit(eight);
	EXPECT_NEAR(q16(c8.cxQ16), 50, 0.15);
	EXPECT_NEAR(q16(c8.cyQ16), 60, 0.15);
	EXPECT_NEAR(q16(c8.rQ16), 10, 0.15);
	EXPECT_EQ(c8.points, 8);
	EXPECT_EQ(c8.inliers, 8);
	EXPECT_EQ(c8.octants, 0xff);  // one point per octant (angles 0.1 + k pi/4)

	// Trimming that leaves fewer than kRimMinPoints: 7 points on a 20 px circle and 30 on a
	// 5 px one inside it. The first fit (rms radius ~9.8 px) drops the inner 30; the 7 left
	// cannot be fitted, so there is no rim (rather than the first, wrong, circle).
	std::vector<RimPoint> trimmed = circlePoints(7, 400, 400, 40);
	for (const RimPoint &q : circlePoints(30, 400, 400, 10))
		trimmed.push_back(q);
	ASSERT_FALSE(refFits(trimmed).empty());
	EXPECT_FALSE(refFits(trimmed)[0].ok);
	expectNoFit(fit(trimmed));

	// kRimMaxPoints points: fitted; one more: refused.
	std::vector<RimPoint> many = circlePoints(kRimMaxPoints, 1000, 2000, 200);
	const RimCircle cm = fit(many);
	EXPECT_NEAR(q16(cm.cxQ16), 500, 0.01);
	EXPECT_NEAR(q16(cm.cyQ16), 1000, 0.01);
	EXPECT_NEAR(q16(cm.rQ16), 100, 0.01);
	EXPECT_EQ(cm.inliers, kRimMaxPoints);
	many.push_back(many[0]);
	expectNoFit(fit(many));

	// Points spanning more than a 256 px box plus its edges (514 half px): refused;
	// a 128 px circle (span 512 half px) is fitted.
	const std::vector<RimPoint> p128 = circlePoints(400, 3000, 3000, 256, 0);
	const RimCircle c128 = fit(p128);
	const std::vector<RefFit> r128 = refFits(p128);
	ASSERT_EQ(r128.size(), 1u);
	EXPECT_NEAR(q16(c128.rQ16), r128[0].r, 0.005);  // 127.968: the rounded points' rms radius
	EXPECT_NEAR(q16(c128.rQ16), 128, 0.05);
	EXPECT_NEAR(q16(c128.cxQ16), 1500, 0.01);
	expectNoFit(fit(circlePoints(400, 3000, 3000, 258, 0)));
	EXPECT_EQ(fit(circlePoints(400, 3000, 3000, 258, 0)).points, 400);  // offered, though too wide to fit
}

TEST(RimFit, StraightAndNearlyStraightOutlines)
{
	// All points on one line (horizontal, vertical, diagonal): the moment matrix is singular.
	std::vector<RimPoint> h, v, d;
	for (int32_t i = 0; i < 40; i++) {
		h.push_back({100 + 3 * i, 77});
		v.push_back({55, 10 + 5 * i});
		d.push_back({200 + 2 * i, 300 - 2 * i});
	}
	expectNoFit(fit(h));
	expectNoFit(fit(v));
	expectNoFit(fit(d));
	// Two parallel lines one half pixel apart (a thin bar, 58.5 x 1 px) are not singular, but
	// no ball either: Kasa puts the centre mid-bar, trimming keeps only the ends, and the
	// refit (same centre, larger radius) keeps fewer ends again: 80 -> 36 -> 20 -> 12 -> 8
	// -> 6 points, never settling. Four fits would stop at 12 inliers (a "circle" with
	// octants 0x99 that consumers would have to reject); six fits reach 6 points, fewer than
	// kRimMinPoints, so there is no rim at all (the 0.75 px tolerance plays no part: 1 px
	// trims the same points here). The real-number rule ends the same way. (The bar is
	// symmetric, so the 8-point fit has distance ties at the threshold; keeping the tied
	// pair would converge on 8 inliers: a second outcome the reference allows, by flips.)
	std::vector<RimPoint> two = h;
	for (int32_t i = 0; i < 40; i++)
		two.push_back({101 + 3 * i, 78});
	const RimCircle bar = fit(two);
	expectNoFit(bar);
	EXPECT_EQ(bar.points, 80);
	const std::vector<RefFit> barRef = refFits(two);
	ASSERT_FALSE(barRef.empty());
	EXPECT_FALSE(barRef[0].ok) << "reference r " << barRef[0].r << ", " << barRef[0].inliers << " inliers";
	// A nearly straight arc: 250 px of a 5000 px circle (sagitta 1.6 px). Its centre lies
	// beyond 4 kRimMaxSpanPx half px of the points: refused as a straight edge.
	auto arc = [](double R) {
		std::vector<RimPoint> pts;
		for (int i = 0; i < 200; i++) {
			const double x = -125 + 250.0 * i / 199;
			pts.push_back({int32_t(std::lround(2 * (400 + x))), int32_t(std::lround(2 * (R - std::sqrt(R * R - x * x))))});
		}
		return pts;
	};
	const std::vector<RimPoint> flat = arc(5000);
	expectNoFit(fit(flat));
	EXPECT_EQ(fit(flat).points, 200);
	// The same chord on a 400 px circle (sagitta 20 px, centre ~390 px from the points' box
	// centre, inside the 512 px limit) is fitted: the refusal above is the straightness.
	const std::vector<RimPoint> bent = arc(400);
	const RimCircle cb = fit(bent);
	const std::vector<RefFit> bentRef = refFits(bent);
	ASSERT_FALSE(bentRef.empty());
	ASSERT_TRUE(bentRef[0].ok);
	mocapi::test::report("250 px chord of a 400 px circle: centre (%.3f, %.3f) r %.3f, %d of %d inliers; reference (%.3f, "
		    "%.3f) r %.3f, rounding bound %.4f px\n",
		    q16(cb.cxQ16), q16(cb.cyQ16), q16(cb.rQ16), cb.inliers, cb.points, bentRef[0].cx, bentRef[0].cy,
		    bentRef[0].r, bentRef[0].sensPx);
	ASSERT_GT(cb.rQ16, 0);
	const double tolBent = 0.02 + 2 * bentRef[0].sensPx;
	EXPECT_NEAR(q16(cb.cxQ16), bentRef[0].cx, tolBent);
	EXPECT_NEAR(q16(cb.cyQ16), bentRef[0].cy, tolBent);
	EXPECT_NEAR(q16(cb.rQ16), bentRef[0].r, tolBent);
	EXPECT_NEAR(q16(cb.cxQ16), 400, 1.0);
	EXPECT_NEAR(q16(cb.cyQ16), 400, 1.0);
	EXPECT_NEAR(q16(cb.rQ16), 400, 1.0);
	EXPECT_EQ(cb.inliers, 200);  // all on the circle: nothing trimmed
}

TEST(RimFit, SmallBlocksAndOctants)
{
	// A single pixel: 4 edge points, too few.
	Plane one(9, 9);
	one.set(4, 4);
	EXPECT_EQ(fastOutline(one.p, {4, 4, 4, 4}).size(), 4u);
	expectNoFit(fit(fastOutline(one.p, {4, 4, 4, 4})));

	// A 2x2 block: 8 edge points, all sqrt(5) half px from the block centre, so the circle
	// is exact: centre (x0 + 0.5, y0 + 0.5), r = sqrt(5) / 2 px, no residual.
	Plane two(70, 9);
	for (int32_t y = 3; y <= 4; y++)
		for (int32_t x = 63; x <= 64; x++)  // across a word boundary
			two.set(x, y);
	const RimCircle c2 = fit(fastOutline(two.p, {63, 3, 64, 4}));
	EXPECT_EQ(c2.cxQ16, int32_t(63.5 * 65536));
	EXPECT_EQ(c2.cyQ16, int32_t(3.5 * 65536));
	EXPECT_NEAR(q16(c2.rQ16), std::sqrt(5.0) / 2, 2e-4);
	EXPECT_LE(c2.rmsQ16, 8);  // q12 half pixels -> one unit is 8 in q16
	EXPECT_EQ(c2.inliers, 8);

	// Symmetric square blocks: the centre is exactly the block centre; the side midpoints
	// are more than 1 px inside the corners' circle and are trimmed (as the reference does).
	// The 256 px square is the largest input (1024 points at the ends of the span).
	for (int32_t s : {3, 4, 17, 64, 255, 256}) {
		Plane pl(300, 300, 1);
		for (int32_t y = 20; y < 20 + s; y++)
			for (int32_t x = 30; x < 30 + s; x++)
				pl.set(x, y);
		const RimBox b{30, 20, 30 + s - 1, 20 + s - 1};
		const std::vector<RimPoint> pts = fastOutline(pl.p, b);
		ASSERT_EQ(int(pts.size()), 4 * s);
		const RimCircle c = fit(pts);
		SCOPED_TRACE(::testing::Message() << "square " << s);
		ASSERT_GT(c.rQ16, 0);
		EXPECT_EQ(int64_t(c.cxQ16) * 2, int64_t(30 + 30 + s - 1) * 65536);
		EXPECT_EQ(int64_t(c.cyQ16) * 2, int64_t(20 + 20 + s - 1) * 65536);
		EXPECT_EQ(c.octants, 0xff);
		const std::vector<RefFit> ref = refFits(pts);
		ASSERT_FALSE(ref.empty());
		EXPECT_NEAR(q16(c.rQ16), ref[0].r, 0.005);
		EXPECT_EQ(c.inliers, ref[0].inliers);
		if (s >= 17) {
			EXPECT_LT(c.inliers, c.points);
		}
	}

	// Octants: a whole disc covers all eight. A half disc (rows above the centre) has the
	// four of the upper half (k = 4..7: dy < 0 in image coordinates) and, because the ends
	// of its straight cut are inliers lying a hair below the fitted centre, usually
	// octants 0 and 3 as well (0xf9 seen): 4 to 6 bits, never 1 or 2 (the lower middle).
	std::mt19937 rng(8);
	std::uniform_real_distribution<double> u(0, 1);
	int halfBits = 0;
	for (int t = 0; t < 50; t++) {
		const double R = 4 + u(rng) * 30;
		const int32_t w = int32_t(2 * R) + 9;
		const double cx = w / 2.0 + u(rng) - 0.5, cy = w / 2.0 + u(rng) - 0.5;
		Plane whole(w, w), half(w, w);
		for (int32_t y = 0; y < w; y++)
			for (int32_t x = 0; x < w; x++)
				if (inDisc(x, y, cx, cy, R)) {
					whole.set(x, y);
					if (y < cy)
						half.set(x, y);
				}
		SCOPED_TRACE(::testing::Message() << "R " << R);
		const RimCircle cw = fit(fastOutline(whole.p, boundingBox(whole.p)));
		EXPECT_EQ(cw.octants, 0xff);
		EXPECT_EQ(rimOctantCount(cw.octants), 8);
		const RimCircle ch = fit(fastOutline(half.p, boundingBox(half.p)));
		ASSERT_GT(ch.rQ16, 0);
		EXPECT_EQ(ch.octants & 0xf0, 0xf0) << std::hex << int(ch.octants);
		EXPECT_GE(rimOctantCount(ch.octants), 4);
		EXPECT_LE(rimOctantCount(ch.octants), 6) << std::hex << int(ch.octants);
		EXPECT_EQ(ch.octants & 0x06, 0) << std::hex << int(ch.octants);
		halfBits += rimOctantCount(ch.octants);
		EXPECT_LT(ch.inliers, ch.points);  // the straight cut was trimmed
	}
	mocapi::test::report("half discs: %.2f octant bits on average\n", halfBits / 50.0);
}
