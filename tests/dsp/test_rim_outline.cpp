// The rim outline scan (dsp/rim.hpp): rimOutline (points and sides) against a per-pixel
// reference scan on hand-checked, random, word-straddling and border-touching planes, its span
// limit and truncation, and keepOutline's even sampling.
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

TEST(RimOutline, HandCheckedCorners)
{
	// A 3x3 block in the top-left corner of a 10x10 plane: its left and top edges are
	// the image border and are skipped; right edges at X = 2*2+1, bottom edges at Y = 5.
	Plane a(10, 10);
	for (int32_t y = 0; y < 3; y++)
		for (int32_t x = 0; x < 3; x++)
			a.set(x, y);
	const std::vector<RimPoint> expA = {{5, 0, kRimRight},  {5, 2, kRimRight},  {5, 4, kRimRight},
					    {0, 5, kRimBottom}, {2, 5, kRimBottom}, {4, 5, kRimBottom}};
	EXPECT_TRUE(sameMultiset(fastOutline(a.p, {0, 0, 9, 9}), expA));
	EXPECT_TRUE(sameMultiset(fastOutline(a.p, {0, 0, 2, 2}), expA));  // tight box, same edges

	// Bottom-right corner: left edges at X = 2*7-1 = 13, top edges at Y = 13.
	Plane b(10, 10);
	for (int32_t y = 7; y < 10; y++)
		for (int32_t x = 7; x < 10; x++)
			b.set(x, y);
	const std::vector<RimPoint> expB = {{13, 14, kRimLeft}, {13, 16, kRimLeft}, {13, 18, kRimLeft},
					    {14, 13, kRimTop},  {16, 13, kRimTop},  {18, 13, kRimTop}};
	EXPECT_TRUE(sameMultiset(fastOutline(b.p, {7, 7, 9, 9}), expB));

	// A single interior pixel: its four edges.
	Plane c(5, 5);
	c.set(2, 3);
	const std::vector<RimPoint> expC = {{3, 6, kRimLeft}, {5, 6, kRimRight}, {4, 5, kRimTop}, {4, 7, kRimBottom}};
	EXPECT_TRUE(sameMultiset(fastOutline(c.p, {2, 3, 2, 3}), expC));

	// A fully set plane: every edge is on the border -> no points.
	Plane d(61, 37);
	for (int32_t y = 0; y < 37; y++)
		for (int32_t x = 0; x < 61; x++)
			d.set(x, y);
	EXPECT_EQ(fastOutline(d.p, {0, 0, 60, 36}).size(), 0u);
	// Interior box of the full plane: edges are the box's extremes, not on the border.
	EXPECT_EQ(fastOutline(d.p, {5, 6, 14, 10}).size(), size_t(rimPointsMax({5, 6, 14, 10})));

	// Empty box -> nothing.
	Plane e(70, 20);
	EXPECT_EQ(fastOutline(e.p, {3, 3, 68, 18}).size(), 0u);
}

TEST(RimOutline, MatchesReferenceOnRandomPlanes)
{
	std::mt19937 rng(20261213);
	const int32_t widths[] = {1, 2, 61, 63, 64, 65, 127, 128, 129, 191, 300};
	const int32_t heights[] = {1, 3, 61, 129};
	size_t points = 0, boxes = 0;
	for (int32_t w : widths)
		for (int32_t h : heights)
			for (int32_t pad = 0; pad <= 2; pad++) {
				SCOPED_TRACE(::testing::Message() << w << "x" << h << " pad " << pad);
				Plane pl(w, h, pad);
				fillRandom(pl, rng, pad == 1 ? 0.02 : 0.002);
				for (int k = 0; k < 6; k++) {
					RimBox b;
					if (k == 0) {
						b = {0, 0, w - 1, h - 1};  // whole plane: touches every border
					} else {
						b.x0 = int32_t(rng() % uint32_t(w));
						b.y0 = int32_t(rng() % uint32_t(h));
						b.x1 = b.x0 + int32_t(rng() % uint32_t(w - b.x0));
						b.y1 = b.y0 + int32_t(rng() % uint32_t(h - b.y0));
					}
					SCOPED_TRACE(::testing::Message() << "box " << b.x0 << "," << b.y0 << " .. " << b.x1
									  << "," << b.y1);
					const std::vector<RimPoint> ref = refOutline(pl.p, b);
					const std::vector<RimPoint> got = fastOutline(pl.p, b);
					ASSERT_TRUE(sameMultiset(got, ref));
					EXPECT_LE(int(got.size()), rimPointsMax(b));
					for (const RimPoint &q : got) {
						EXPECT_NE(q.xHalf, -1);
						EXPECT_NE(q.yHalf, -1);
						EXPECT_NE(q.xHalf, 2 * w - 1);
						EXPECT_NE(q.yHalf, 2 * h - 1);
					}
					points += got.size();
					boxes++;
				}
			}
	EXPECT_GT(points, 20000u);  // the comparisons were not all trivially empty
	mocapi::test::report("rimOutline: %zu boxes, %zu points identical to the reference\n", boxes, points);
}

TEST(RimOutline, BoxesAcrossWordBoundaries)
{
	std::mt19937 rng(77);
	const int32_t xs[] = {0, 1, 62, 63, 64, 65, 126, 127, 128, 129, 190, 191, 192, 199};
	for (double density : {0.3, 0.01}) {
		Plane pl(200, 40, 1);
		std::uniform_real_distribution<double> u(0, 1);
		for (int32_t y = 0; y < 40; y++)
			for (int32_t x = 0; x < 200; x++)
				if (u(rng) < density)
					pl.set(x, y);
		for (int32_t x0 : xs)
			for (int32_t x1 : xs) {
				if (x1 < x0)
					continue;
				const int32_t y0 = int32_t(rng() % 20), y1 = y0 + int32_t(rng() % 20);
				const RimBox b{x0, y0, x1, y1};
				SCOPED_TRACE(::testing::Message() << "density " << density << " x " << x0 << ".." << x1);
				ASSERT_TRUE(sameMultiset(fastOutline(pl.p, b), refOutline(pl.p, b)));
			}
	}
}

TEST(RimOutline, BlobsTouchingEachBorder)
{
	// Discs centred on each border and corner of a 129x61 plane (3 words a row).
	const int32_t w = 129, h = 61;
	const double centres[][2] = {{0, 30}, {128, 30}, {64, 0}, {64, 60}, {0, 0}, {128, 60}, {128, 0}, {0, 60}};
	for (const auto &c : centres) {
		Plane pl(w, h, 2);
		for (int32_t y = 0; y < h; y++)
			for (int32_t x = 0; x < w; x++)
				if ((x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1]) < 20.3 * 20.3)
					pl.set(x, y);
		const RimBox b = boundingBox(pl.p);
		const std::vector<RimPoint> got = fastOutline(pl.p, b);
		ASSERT_TRUE(sameMultiset(got, refOutline(pl.p, b)));
		// A disc of radius 20.3 has 41 rows and 41 columns; each clipping border removes one
		// edge from each row (or column) it crosses.
		const int rows = b.y1 - b.y0 + 1, cols = b.x1 - b.x0 + 1;
		int expected = 2 * rows + 2 * cols;
		int skipped = 0;
		for (int32_t y = b.y0; y <= b.y1; y++)
			skipped += pl.get(0, y) + pl.get(w - 1, y);
		for (int32_t x = b.x0; x <= b.x1; x++)
			skipped += pl.get(x, 0) + pl.get(x, h - 1);
		EXPECT_EQ(int(got.size()), expected - skipped) << "centre " << c[0] << "," << c[1];
		EXPECT_GT(skipped, 0);
	}
}

TEST(RimOutline, SpanLimitInvalidBoxesAndTruncation)
{
	Plane pl(300, 300, 1);
	for (int32_t y = 10; y < 10 + 257; y++)
		for (int32_t x = 20; x < 20 + 257; x++)
			pl.set(x, y);
	// 257 px side -> refused; 256 px (full square inside) -> exactly kRimMaxPoints points.
	EXPECT_EQ(fastOutline(pl.p, {20, 10, 276, 266}).size(), 0u);
	EXPECT_EQ(fastOutline(pl.p, {20, 10, 276, 100}).size(), 0u);   // 257 wide
	EXPECT_EQ(fastOutline(pl.p, {20, 10, 100, 266}).size(), 0u);   // 257 tall
	const RimBox b256{20, 10, 275, 265};
	const std::vector<RimPoint> full = fastOutline(pl.p, b256);
	EXPECT_EQ(int(full.size()), kRimMaxPoints);
	EXPECT_TRUE(sameMultiset(full, refOutline(pl.p, b256)));

	// Boxes not inside the plane, or inverted.
	EXPECT_EQ(fastOutline(pl.p, {-1, 10, 100, 100}).size(), 0u);
	EXPECT_EQ(fastOutline(pl.p, {20, -1, 100, 100}).size(), 0u);
	EXPECT_EQ(fastOutline(pl.p, {200, 10, 300, 100}).size(), 0u);
	EXPECT_EQ(fastOutline(pl.p, {20, 200, 100, 300}).size(), 0u);
	EXPECT_EQ(fastOutline(pl.p, {50, 10, 49, 100}).size(), 0u);
	EXPECT_EQ(fastOutline(pl.p, {20, 50, 100, 49}).size(), 0u);

	// maxPoints: the output is the prefix of the full output, nothing written beyond it.
	std::mt19937 rng(5);
	Plane r(127, 90, 0);
	fillRandom(r, rng, 0.01);
	const RimBox rb{0, 0, 126, 89};
	const std::vector<RimPoint> all = fastOutline(r.p, rb);
	ASSERT_GT(all.size(), 100u);
	for (int m : {0, 1, 7, 63, 64, 65, int(all.size()) - 1, int(all.size()), int(all.size()) + 5}) {
		const std::vector<RimPoint> part = fastOutline(r.p, rb, m);
		ASSERT_EQ(part.size(), std::min(size_t(m), all.size())) << "maxPoints " << m;
		for (size_t i = 0; i < part.size(); i++)
			EXPECT_TRUE(part[i] == all[i]) << "maxPoints " << m << " point " << i;
	}
	EXPECT_EQ(fastOutline(r.p, rb, -3).size(), 0u);
}

TEST(RimOutline, KeepOutlineSamplesEvenly)
{
	// keepOutline: min(n, kRimOutlineKept) points, the k-th being point k n / kept, in half
	// pixels relative to (2 x0, 2 y0), flags = the side; n <= 0 -> empty.
	std::mt19937 rng(99);
	auto garbage = [] {
		RimOutlineKept k;
		k.count = 77;
		for (int i = 0; i < kRimOutlineKept; i++) {
			k.xHalf[i] = -555;
			k.yHalf[i] = -555;
			k.flags[i] = 0xee;
		}
		return k;
	};
	int checked = 0;
	for (int t = 0; t < 60; t++) {
		const int32_t w = 20 + int32_t(rng() % 200), h = 10 + int32_t(rng() % 120);
		Plane pl(w, h, int32_t(rng() % 2));
		fillRandom(pl, rng, 0.001);
		RimBox b{int32_t(rng() % uint32_t(w / 2)), int32_t(rng() % uint32_t(h / 2)), 0, 0};
		b.x1 = b.x0 + int32_t(rng() % uint32_t(w - b.x0));
		b.y1 = b.y0 + int32_t(rng() % uint32_t(h - b.y0));
		std::vector<RimPoint> pts = fastOutline(pl.p, b);
		if (t % 6 == 0)
			pts.resize(std::min(pts.size(), size_t(rng() % 40)));  // around kRimOutlineKept
		const int n = int(pts.size());
		RimOutlineKept k = garbage();
		keepOutline(pts.data(), n, b, &k);
		const int kept = std::min(n, kRimOutlineKept);
		ASSERT_EQ(k.count, kept) << "n " << n;
		for (int i = 0; i < kRimOutlineKept; i++) {
			if (i < kept) {
				const RimPoint &q = pts[size_t(int64_t(i) * n / kept)];
				EXPECT_EQ(k.xHalf[i], q.xHalf - 2 * b.x0);
				EXPECT_EQ(k.yHalf[i], q.yHalf - 2 * b.y0);
				EXPECT_EQ(k.flags[i], q.side);
				EXPECT_GE(k.xHalf[i], -1);  // an edge is at most half a pixel outside the box
				EXPECT_LE(k.xHalf[i], 2 * (b.x1 - b.x0) + 1);
				EXPECT_GE(k.yHalf[i], -1);
				EXPECT_LE(k.yHalf[i], 2 * (b.y1 - b.y0) + 1);
			} else {
				EXPECT_EQ(k.xHalf[i], 0);  // the rest is cleared
				EXPECT_EQ(k.flags[i], 0);
			}
		}
		checked += kept;
	}
	EXPECT_GT(checked, 1000);
	RimOutlineKept e = garbage();
	keepOutline(nullptr, 0, RimBox{}, &e);
	EXPECT_EQ(e.count, 0);
	EXPECT_EQ(e.xHalf[5], 0);
	EXPECT_EQ(e.flags[31], 0);

	// A full outline (rows first, then columns) sampled evenly: both halves are represented,
	// every side occurs on a disc.
	Plane d(90, 90, 1);
	for (int32_t y = 0; y < 90; y++)
		for (int32_t x = 0; x < 90; x++)
			if (inDisc(x, y, 44.3, 45.1, 30.2))
				d.set(x, y);
	const RimBox db = boundingBox(d.p);
	const std::vector<RimPoint> dp = fastOutline(d.p, db);
	RimOutlineKept dk;
	keepOutline(dp.data(), int(dp.size()), db, &dk);
	ASSERT_EQ(dk.count, kRimOutlineKept);
	int sides[4] = {};
	for (int i = 0; i < dk.count; i++)
		sides[dk.flags[i] & kRimSideMask]++;
	// Row points come first: the kept ones from the row scan are those with k n / kept below
	// their count (about half on a disc); every side well present.
	const int n = int(dp.size());
	const int rowPts = int(std::count_if(dp.begin(), dp.end(), [](const RimPoint &q) { return q.side <= kRimRight; }));
	int rowKept = 0;
	for (int k = 0; k < kRimOutlineKept; k++)
		rowKept += k * n / kRimOutlineKept < rowPts;
	EXPECT_NEAR(rowKept, kRimOutlineKept / 2, 1);
	EXPECT_EQ(sides[kRimLeft] + sides[kRimRight], rowKept);
	EXPECT_EQ(sides[kRimTop] + sides[kRimBottom], kRimOutlineKept - rowKept);
	for (int sd = 0; sd < 4; sd++)
		EXPECT_GE(sides[sd], kRimOutlineKept / 8) << "side " << sd;
}
