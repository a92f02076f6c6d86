// The Detector's Blob::rim and Blob::outline (dsp/detect.hpp, rim.hpp): whole and bitten
// balls, overlapping boxes (no rim), outline points marked against the background, a stray
// component inside a box (RimDetector.StrayComponentInsideTheBoxIsNotTrusted).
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

struct Ball {
	double cx, cy, r;
};
struct Bar {
	double x0, y0, x1, y1;  // axis-aligned, px
	double r = 120, g = 118, b = 112;  // grey, as the wall, unless given
};

// A light-blue ball scene on a grey wall, grey bars drawn over the balls; 8x8
// supersampled real-number YUV (BT.601 limited), packed as I420 with padded strides.
testframes::Frame ballFrame(int32_t w, int32_t h, const std::vector<Ball> &balls, const std::vector<Bar> &bars,
			    std::mt19937 &rng)
{
	const auto yuv = mocapi::test::bt601Yuv;
	double wy, wu, wv, by, bu, bv;
	yuv(120, 118, 112, &wy, &wu, &wv);  // wall and bars: grey
	yuv(90, 190, 255, &by, &bu, &bv);   // light blue marker
	std::vector<double> Y(size_t(w) * size_t(h)), U(Y.size()), V(Y.size());
	for (int32_t py = 0; py < h; py++)
		for (int32_t px = 0; px < w; px++) {
			const size_t i = size_t(py) * size_t(w) + size_t(px);
			Y[i] = U[i] = V[i] = 0;
			for (int sy = 0; sy < 8; sy++)
				for (int sx = 0; sx < 8; sx++) {
					const double x = px - 0.5 + (sx + 0.5) / 8, y = py - 0.5 + (sy + 0.5) / 8;
					double sy8 = wy, su8 = wu, sv8 = wv;
					for (const Ball &b : balls)
						if (inDisc(x, y, b.cx, b.cy, b.r)) {
							sy8 = by;
							su8 = bu;
							sv8 = bv;
						}
					for (const Bar &r : bars)
						if (x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1)
							yuv(r.r, r.g, r.b, &sy8, &su8, &sv8);
					Y[i] += sy8 / 64;
					U[i] += su8 / 64;
					V[i] += sv8 / 64;
				}
		}
	testframes::Logical l = testframes::makeLogical(w, h, true);
	auto q8 = [](double x) { return uint8_t(std::clamp(std::lround(x), 0L, 255L)); };
	for (size_t i = 0; i < Y.size(); i++)
		l.y[i] = q8(Y[i]);
	for (int32_t r = 0; r < l.ch; r++)
		for (int32_t c = 0; c < l.cw; c++) {
			double su = 0, sv = 0;
			int n = 0;
			for (int32_t dy = 0; dy < 2; dy++)
				for (int32_t dx = 0; dx < 2; dx++) {
					const int32_t x = 2 * c + dx, y = 2 * r + dy;
					if (x < w && y < h) {
						su += U[size_t(y) * size_t(w) + size_t(x)];
						sv += V[size_t(y) * size_t(w) + size_t(x)];
						n++;
					}
				}
			l.u[size_t(r) * size_t(l.cw) + size_t(c)] = q8(su / n);
			l.v[size_t(r) * size_t(l.cw) + size_t(c)] = q8(sv / n);
		}
	return testframes::pack(l, PixelFormat::kI420, 5, rng);
}

struct OneClassDetector {
	ClassTableQ table;
	DetectConfig cfg;
	std::vector<uint8_t> mem;
	Detector d;
	OneClassDetector(int32_t w, int32_t h, bool background = false)
	{
		cfg.useBackground = background;
		const ColourBoxDeg box{185, 220, 35, 100, 30, 100};  // light blue, as test_detect.cpp
		EXPECT_TRUE(makeClassTable(&box, 1, YuvRange::kLimited, &table).ok());
		cfg.width = w;
		cfg.height = h;
		cfg.format = PixelFormat::kI420;
		cfg.table = &table;
		// One opening and one closing (the product opens none, DetectConfig): the radius bounds
		// below are those of an opened disc, whose corner pixels the opening removed.
		cfg.openIterations = 1;
		cfg.closeIterations = 1;
		cfg.minBlobArea = 8;
		mem.assign(detectorBytes(cfg) + 8, 0);
		EXPECT_TRUE(d.init(cfg, mem.data(), mem.size()).ok());
	}
};

} // namespace

TEST(RimDetector, WholeAndBittenBall)
{
	const int32_t w = 161, h = 120;
	const Ball whole{45.3, 60.7, 16.4}, bitten{112.6, 58.2, 18.3};
	// A grey bar 10 px wide from the right edge of the frame to 2 px past the centre.
	const std::vector<Bar> bars = {{bitten.cx - 2, bitten.cy - 3, double(w), bitten.cy + 7}};
	std::mt19937 rng(12);
	const testframes::Frame f = ballFrame(w, h, {whole, bitten}, bars, rng);
	OneClassDetector od(w, h);
	DetectResult res;
	ASSERT_EQ(od.d.detect(f.view, &res), kStatusOk);
	ASSERT_EQ(res.cls[0].count, 2);
	for (int k = 0; k < 2; k++) {
		const Blob &b = res.cls[0].blob[k];
		SCOPED_TRACE(::testing::Message() << "blob " << k);
		ASSERT_GT(b.rim.rQ16, 0);
		// Exactly what rimOutline + fitRim give on the class plane and the blob's box.
		const RimCircle again = fit(fastOutline(od.d.plane(0), {b.x0, b.y0, b.x1, b.y1}));
		EXPECT_EQ(b.rim.cxQ16, again.cxQ16);
		EXPECT_EQ(b.rim.cyQ16, again.cyQ16);
		EXPECT_EQ(b.rim.rQ16, again.rQ16);
		EXPECT_EQ(b.rim.rmsQ16, again.rmsQ16);
		EXPECT_EQ(b.rim.points, again.points);
		EXPECT_EQ(b.rim.inliers, again.inliers);
		EXPECT_EQ(b.rim.octants, again.octants);
		// The kept outline: keepOutline of the same points; no background model, so the
		// flags are the sides only.
		const std::vector<RimPoint> pts = fastOutline(od.d.plane(0), {b.x0, b.y0, b.x1, b.y1});
		RimOutlineKept kept;
		keepOutline(pts.data(), int(pts.size()), {b.x0, b.y0, b.x1, b.y1}, &kept);
		ASSERT_EQ(b.outline.count, kRimOutlineKept);
		for (int i = 0; i < kept.count; i++) {
			EXPECT_EQ(b.outline.xHalf[i], kept.xHalf[i]);
			EXPECT_EQ(b.outline.yHalf[i], kept.yHalf[i]);
			EXPECT_EQ(b.outline.flags[i], kept.flags[i]);
		}
		const Ball &truth = q16(b.cxQ16) < 80 ? whole : bitten;
		const double rimErr = std::hypot(q16(b.rim.cxQ16) - truth.cx, q16(b.rim.cyQ16) - truth.cy);
		const double cenErr = std::hypot(q16(b.cxQ16) - truth.cx, q16(b.cyQ16) - truth.cy);
		mocapi::test::report("detector %s ball: rim centre error %.3f px (r %.2f vs %.2f, %d of %d points, octants "
			    "%02x), centroid error %.3f px\n",
			    &truth == &whole ? "whole" : "bitten", rimErr, q16(b.rim.rQ16), truth.r, b.rim.inliers,
			    b.rim.points, b.rim.octants, cenErr);
		EXPECT_NEAR(q16(b.rim.rQ16), truth.r, 0.5);
		if (&truth == &whole) {
			EXPECT_LT(rimErr, 0.25);
			EXPECT_EQ(b.rim.octants, 0xff);
		} else {
			// 4:2:0 chroma puts the mask's edges on a 2 px grid: the rim is within 0.35 px
			// (as good as the whole balls' centroids in the next test), the centroid 2.25 px off.
			EXPECT_GT(cenErr, 2.0);  // the bar does pull the centroid away
			EXPECT_LT(rimErr, 0.5);
			EXPECT_LT(rimErr * 4, cenErr);
			EXPECT_LT(b.rim.inliers, b.rim.points);  // the bar's edges were trimmed
		}
	}
}

TEST(RimDetector, OverlappingBoxesGetNoRim)
{
	// Two balls of one class, diagonal neighbours: 7 px apart, but their boxes overlap.
	const int32_t w = 130, h = 110;
	const Ball a{40.2, 40.6, 14.1}, b{66.7, 64.3, 14.3};
	std::mt19937 rng(13);
	OneClassDetector od(w, h);
	DetectResult res;
	ASSERT_EQ(od.d.detect(ballFrame(w, h, {a, b}, {}, rng).view, &res), kStatusOk);
	ASSERT_EQ(res.cls[0].count, 2);
	const Blob &p = res.cls[0].blob[0], &q = res.cls[0].blob[1];
	ASSERT_TRUE(p.x0 <= q.x1 && q.x0 <= p.x1 && p.y0 <= q.y1 && q.y0 <= p.y1);  // boxes overlap
	EXPECT_EQ(p.rim.rQ16, 0);
	EXPECT_EQ(q.rim.rQ16, 0);
	EXPECT_EQ(p.rim.points, 0);
	EXPECT_EQ(q.rim.points, 0);
	EXPECT_EQ(p.outline.count, 0);
	EXPECT_EQ(q.outline.count, 0);

	// The same balls moved apart (boxes disjoint): both fitted.
	const Ball c{90.0, 80.4, 14.3};
	ASSERT_EQ(od.d.detect(ballFrame(w, h, {a, c}, {}, rng).view, &res), kStatusOk);
	ASSERT_EQ(res.cls[0].count, 2);
	for (int k = 0; k < 2; k++) {
		const Blob &bl = res.cls[0].blob[k];
		const Ball &t = q16(bl.cxQ16) < 65 ? a : c;
		EXPECT_GT(bl.rim.rQ16, 0);
		const double rimErr = std::hypot(q16(bl.rim.cxQ16) - t.cx, q16(bl.rim.cyQ16) - t.cy);
		const double cenErr = std::hypot(q16(bl.cxQ16) - t.cx, q16(bl.cyQ16) - t.cy);
		mocapi::test::report("detector, disjoint boxes: rim centre error %.3f px, centroid error %.3f px\n", rimErr, cenErr);
		EXPECT_LT(rimErr, 0.5);
	}
}

TEST(RimDetector, OutlineMarksTheTrueRimAgainstTheBackground)
{
	// With the empty scene learned, a kept outline point whose outside (2 px out) is the
	// wall is the ball's true rim; one whose outside is the occluding arm (a skin-coloured
	// bar, not in the empty scene) is not.
	const int32_t w = 161, h = 120;
	const Ball ball{80.4, 60.3, 20.2};
	Bar arm{ball.cx - 3, ball.cy - 4, double(w), ball.cy + 6};
	arm.r = 210;
	arm.g = 160;
	arm.b = 130;
	std::mt19937 rng(21);
	OneClassDetector od(w, h, true);
	for (int k = 0; k < 3; k++)
		ASSERT_TRUE(od.d.background().accumulate(ballFrame(w, h, {}, {}, rng).view).ok());
	ASSERT_TRUE(od.d.background().finish().ok());
	DetectResult res;
	ASSERT_EQ(od.d.detect(ballFrame(w, h, {ball}, {arm}, rng).view, &res), kStatusOk);
	ASSERT_EQ(res.cls[0].count, 1);
	const Blob &b = res.cls[0].blob[0];
	ASSERT_EQ(b.outline.count, kRimOutlineKept);
	const std::vector<RimPoint> pts = fastOutline(od.d.plane(0), {b.x0, b.y0, b.x1, b.y1});
	RimOutlineKept kept;
	keepOutline(pts.data(), int(pts.size()), {b.x0, b.y0, b.x1, b.y1}, &kept);
	int rim = 0, rimMarked = 0, armEdge = 0, armMarked = 0;
	for (int i = 0; i < b.outline.count; i++) {
		EXPECT_EQ(b.outline.flags[i] & kRimSideMask, kept.flags[i]);  // the side is kept
		EXPECT_EQ(b.outline.flags[i] & ~(kRimSideMask | kRimBeyondIsBackground), 0);
		const double x = (2 * b.x0 + b.outline.xHalf[i]) / 2.0, y = (2 * b.y0 + b.outline.yHalf[i]) / 2.0;
		const double d = std::hypot(x - ball.cx, y - ball.cy);
		const double toArm = std::hypot(std::max({arm.x0 - x, 0.0, x - arm.x1}), std::max({arm.y0 - y, 0.0, y - arm.y1}));
		const bool marked = b.outline.flags[i] & kRimBeyondIsBackground;
		if (std::abs(d - ball.r) < 1.0 && toArm > 3) {
			rim++;
			rimMarked += marked;
		} else if (toArm < 1.0 && d < ball.r - 2) {
			armEdge++;
			armMarked += marked;
		}
	}
	mocapi::test::report("outline vs background: %d/%d true-rim points marked, %d/%d arm-edge points marked\n", rimMarked,
		    rim, armMarked, armEdge);
	// Never a false mark on the arm's edge. The true rim is marked only where the pixel 2 px
	// out has its own chroma: in 4:2:0 it shares a 2x2 chroma sample with the pixel 1 px
	// out (half ball) on every other row or column, and is foreground then. Measured 13 of
	// 26 marked; 3 px out would avoid the shared sample.
	EXPECT_GT(rim, 20);
	EXPECT_GE(armEdge, 1);
	EXPECT_EQ(armMarked, 0);
	EXPECT_GE(rimMarked * 3, rim);
	// The rim fit itself ignores the flags: still near the true centre.
	EXPECT_LT(std::hypot(q16(b.rim.cxQ16) - ball.cx, q16(b.rim.cyQ16) - ball.cy), 0.5);
}

// Detector::labelStage (detect.cpp) checks every component of the class for overlap with a
// kept blob's box, not only the two kept ones: a dropped third component inside a kept
// ball's box (a speck, a fragment) would otherwise enter its outline. Its pixels
// lie outside the circle, where trimming cannot drop them; the fit grows and shifts and
// may then trim the true rim instead. With a 30 px ball and a 3 px speck in a box corner
// the rim would land 5.5 px off with an rms of 0.69-0.71 px and 6 octants, passing the tracker's
// gates (rms <= 0.75 px, >= 3 octants; radius 35.2 vs 30.1 is within its 25 %). Right
// behaviour: no rim (rQ16 == 0) when any other component's box overlaps the blob's box (or
// an outline of the blob's own pixels only), so: either no rim, or a residual failing the
// tracker's gate, or a centre within 0.5 px.
TEST(RimDetector, StrayComponentInsideTheBoxIsNotTrusted)
{
	const int32_t w = 160, h = 120;
	struct Case {
		Ball ball;
		int corner;  // bit 0: right, bit 1: bottom
		double speckR;
	};
	const Case cases[] = {{{60.3, 58.6, 30.1}, 1, 3.2}, {{60.3, 58.6, 30.1}, 3, 3.2}, {{50.3, 50.6, 25.2}, 0, 2.5}};
	const Ball other{135.4, 60.2, 12.3};
	std::mt19937 rng(31);
	OneClassDetector od(w, h);
	for (const Case &cs : cases) {
		const Ball &a = cs.ball;
		const double bx0 = std::ceil(a.cx - a.r), by0 = std::ceil(a.cy - a.r);
		const double bx1 = std::floor(a.cx + a.r), by1 = std::floor(a.cy + a.r);
		// The speck: a small disc of the same colour 1.5 px inside a corner of the ball's box.
		const Ball speck{cs.corner & 1 ? bx1 - 1.5 : bx0 + 1.5, cs.corner & 2 ? by1 - 1.5 : by0 + 1.5, cs.speckR};
		SCOPED_TRACE(::testing::Message() << "ball r " << a.r << " speck r " << speck.r << " corner " << cs.corner);
		DetectResult res;
		ASSERT_EQ(od.d.detect(ballFrame(w, h, {a, other, speck}, {}, rng).view, &res), kStatusOk);
		ASSERT_EQ(res.cls[0].count, 2);
		ASSERT_EQ(res.cls[0].components, 3u);  // the speck is a component of its own, dropped
		const Blob &big = res.cls[0].blob[0];
		ASSERT_LT(big.x0, 100);  // the ball, not the other one
		ASSERT_TRUE(big.x0 <= speck.cx && speck.cx <= big.x1 && big.y0 <= speck.cy && speck.cy <= big.y1);
		const double err = std::hypot(q16(big.rim.cxQ16) - a.cx, q16(big.rim.cyQ16) - a.cy);
		mocapi::test::report("stray component in the box: rim r %.2f (true %.2f), centre error %.3f px, rms %.3f px, "
			    "octants %02x, %d of %d points; centroid error %.3f px\n",
			    q16(big.rim.rQ16), a.r, err, q16(big.rim.rmsQ16), big.rim.octants, big.rim.inliers,
			    big.rim.points, std::hypot(q16(big.cxQ16) - a.cx, q16(big.cyQ16) - a.cy));
		const bool trusted = big.rim.rQ16 > 0 && big.rim.rmsQ16 <= kTrackRimMaxRmsPxQ16 &&
				     rimOctantCount(big.rim.octants) >= kTrackRimMinOctants;
		EXPECT_TRUE(!trusted || err < 0.5) << "a rim " << err << " px off passes the tracker's gates";
	}
}
