// The rim circle fit (dsp/rim.hpp): rimOutline (points and sides) against a per-pixel
// reference scan, keepOutline's sampling, fitRim against a real-number Kasa fit with the
// same trimming rule (threshold-ambiguous trimming decisions branch; fitRim must equal one
// branch's outcome, found by a bounded best-first walk), accuracy on rasterised whole,
// bitten, hollowed and border-clipped discs (rim centre against the plain centroid; a table
// is printed), degenerate inputs, and the Detector's Blob::rim and Blob::outline
// (background marks, overlapping boxes, a stray component inside a box:
// RimDetector.StrayComponentInsideTheBoxIsNotTrusted).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "dsp/rim.hpp"
#include "dsp/tracker.hpp"
#include "yuv_frames.hpp"
#include "support/colour.hpp"
#include "support/report.hpp"

using namespace mocapi::dsp;

namespace {

constexpr double kPi = 3.14159265358979323846;

static_assert(rimOctantCount(0) == 0);
static_assert(rimOctantCount(0xff) == 8);
static_assert(rimOctantCount(0x81) == 2);
static_assert(rimPointsMax(RimBox{0, 0, 0, 0}) == 4);
static_assert(rimPointsMax(RimBox{10, 20, 19, 24}) == 2 * (10 + 5));

// A bit plane with padding words full of garbage (the scan must never read them).
struct Plane {
	std::vector<uint64_t> store;
	BitPlane p;
	Plane(int32_t w, int32_t h, int32_t padWords = 1)
	{
		p.width = w;
		p.height = h;
		p.strideWords = wordsPerRow(w) + padWords;
		store.assign(size_t(p.strideWords) * size_t(h), 0);
		p.words = store.data();
		for (int32_t y = 0; y < h; y++)
			for (int32_t i = wordsPerRow(w); i < p.strideWords; i++)
				p.row(y)[i] = ~uint64_t{0};
	}
	void set(int32_t x, int32_t y, bool v = true) { p.set(x, y, v); }
	bool get(int32_t x, int32_t y) const { return p.get(x, y); }
};

bool lessPoint(const RimPoint &a, const RimPoint &b)
{
	if (a.xHalf != b.xHalf)
		return a.xHalf < b.xHalf;
	return a.yHalf != b.yHalf ? a.yHalf < b.yHalf : a.side < b.side;
}
bool operator==(const RimPoint &a, const RimPoint &b)
{
	return a.xHalf == b.xHalf && a.yHalf == b.yHalf && a.side == b.side;
}

// ---- slow obvious outline reference ----

std::vector<RimPoint> refOutline(const BitPlane &p, const RimBox &b)
{
	std::vector<RimPoint> out;
	if (b.x0 < 0 || b.y0 < 0 || b.x1 >= p.width || b.y1 >= p.height || b.x1 < b.x0 || b.y1 < b.y0)
		return out;
	if (b.x1 - b.x0 + 1 > kRimMaxSpanPx || b.y1 - b.y0 + 1 > kRimMaxSpanPx)
		return out;
	for (int32_t y = b.y0; y <= b.y1; y++) {
		int32_t l = -1, r = -1;
		for (int32_t x = b.x0; x <= b.x1; x++)
			if (p.get(x, y)) {
				if (l < 0)
					l = x;
				r = x;
			}
		if (l < 0)
			continue;
		if (l > 0)
			out.push_back({2 * l - 1, 2 * y, kRimLeft});
		if (r < p.width - 1)
			out.push_back({2 * r + 1, 2 * y, kRimRight});
	}
	for (int32_t x = b.x0; x <= b.x1; x++) {
		int32_t t = -1, bo = -1;
		for (int32_t y = b.y0; y <= b.y1; y++)
			if (p.get(x, y)) {
				if (t < 0)
					t = y;
				bo = y;
			}
		if (t < 0)
			continue;
		if (t > 0)
			out.push_back({2 * x, 2 * t - 1, kRimTop});
		if (bo < p.height - 1)
			out.push_back({2 * x, 2 * bo + 1, kRimBottom});
	}
	return out;
}

std::vector<RimPoint> fastOutline(const BitPlane &p, const RimBox &b, int maxPoints = kRimMaxPoints)
{
	std::vector<RimPoint> buf(size_t(std::max(maxPoints, 0)) + 16, RimPoint{-7777, -7777, kRimLeft});
	const int n = rimOutline(p, b, buf.data(), maxPoints);
	EXPECT_GE(n, 0);
	EXPECT_LE(n, std::max(maxPoints, 0));
	for (size_t i = size_t(n); i < buf.size(); i++)
		EXPECT_EQ(buf[i].xHalf, -7777) << "written past the returned count at " << i;
	buf.resize(size_t(n));
	return buf;
}

::testing::AssertionResult sameMultiset(std::vector<RimPoint> a, std::vector<RimPoint> b)
{
	std::sort(a.begin(), a.end(), lessPoint);
	std::sort(b.begin(), b.end(), lessPoint);
	if (a.size() != b.size())
		return ::testing::AssertionFailure() << "sizes " << a.size() << " vs " << b.size();
	for (size_t i = 0; i < a.size(); i++)
		if (!(a[i] == b[i]))
			return ::testing::AssertionFailure() << "sorted point " << i << ": (" << a[i].xHalf << ","
							     << a[i].yHalf << " side " << int(a[i].side) << ") vs ("
							     << b[i].xHalf << "," << b[i].yHalf << " side " << int(b[i].side) << ")";
	return ::testing::AssertionSuccess();
}

// Random structure: a few discs and rectangles plus salt.
void fillRandom(Plane &pl, std::mt19937 &rng, double salt)
{
	const int32_t w = pl.p.width, h = pl.p.height;
	std::uniform_real_distribution<double> u(0, 1);
	const int shapes = 1 + int(rng() % 5);
	for (int s = 0; s < shapes; s++) {
		const double cx = u(rng) * w, cy = u(rng) * h, r = 1 + u(rng) * std::max(w, h) * 0.3;
		const bool rect = rng() & 1;
		for (int32_t y = 0; y < h; y++)
			for (int32_t x = 0; x < w; x++) {
				const bool in = rect ? std::abs(x - cx) < r && std::abs(y - cy) < r * 0.6
						     : (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r;
				if (in)
					pl.set(x, y);
			}
	}
	for (int32_t y = 0; y < h; y++)
		for (int32_t x = 0; x < w; x++)
			if (u(rng) < salt)
				pl.set(x, y, !pl.get(x, y));
}

bool inDisc(double x, double y, double cx, double cy, double R)
{
	return (x - cx) * (x - cx) + (y - cy) * (y - cy) < R * R;
}

RimBox boundingBox(const BitPlane &p)
{
	RimBox b{p.width, p.height, -1, -1};
	for (int32_t y = 0; y < p.height; y++)
		for (int32_t x = 0; x < p.width; x++)
			if (p.get(x, y)) {
				b.x0 = std::min(b.x0, x);
				b.y0 = std::min(b.y0, y);
				b.x1 = std::max(b.x1, x);
				b.y1 = std::max(b.y1, y);
			}
	return b;
}

} // namespace

// ---------------------------------------------------------------------------
// 1. rimOutline against the per-pixel reference
// ---------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------
// 2. fitRim against a real-number Kasa fit with the same trimming
// ---------------------------------------------------------------------------

namespace {

struct RefFit {
	bool ok = false;
	double cx = 0, cy = 0, r = 0, rms = 0;  // px
	int inliers = 0;
	uint8_t surelyOct = 0, maybeOct = 0;
	double sensPx = 0;  // bound on the centre shift from rounding the moments (below)
};

// Real-number reference: Kasa fit in centred coordinates, trimming as rim.hpp states
// (fit, r = rms distance of the inliers, keep the points with d >= r - kRimInsideTolQ16,
// refit; at most kRimIterations fits, stop when the set is unchanged).
//
// A point whose distance lies within the rounding margin of the threshold can go either
// way in fixed point, so the trimming is a tree: a state is (fit number, inlier set), and
// each threshold-ambiguous point doubles a state's children. refSearch walks the distinct
// states best-first by the number of such points decided against the real-number rule
// ("flips"), so the plain real-number trajectory comes first, and offers every outcome it
// reaches to `accept`; it stops at the first accepted outcome. The walk is bounded: at most
// kRefMaxStates fits, and a state with more than kRefMaxAmbiguous ambiguous points gets only
// its children with up to two flips. A walk cut short by either is incomplete: when nothing
// was accepted it proves neither a match nor a mismatch (the caller counts it as given up).
constexpr int kRefMaxStates = 1000;
constexpr size_t kRefMaxAmbiguous = 10;

struct RefCtx {
	std::vector<double> x, y;  // px
	double ox = 0, oy = 0;     // the points' box centre, px (fitRim's origin)
};

struct RefKasa {
	bool ok = false;
	double cx = 0, cy = 0, r = 0, sens = 0;
};

// One Kasa fit over the points whose mask byte is 1.
RefKasa refKasa(const RefCtx &c, const std::string &mask)
{
	const size_t n = mask.size();
	RefKasa f;
	double cnt = 0, mx = 0, my = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i]) {
			cnt++;
			mx += c.x[i];
			my += c.y[i];
		}
	if (cnt < kRimMinPoints)
		return f;
	mx /= cnt;
	my /= cnt;
	double suu = 0, suv = 0, svv = 0, suz = 0, svz = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i]) {
			const double u = c.x[i] - mx, v = c.y[i] - my, z = u * u + v * v;
			suu += u * u;
			suv += u * v;
			svv += v * v;
			suz += u * z;
			svz += v * z;
		}
	const double det = suu * svv - suv * suv;
	if (det <= 1e-9 * (suu * svv + 1))
		return f;
	f.cx = mx + (suz * svv - svz * suv) / (2 * det);
	f.cy = my + (svz * suu - suz * suv) / (2 * det);
	if (std::abs(f.cx - c.ox) > 2 * kRimMaxSpanPx || std::abs(f.cy - c.oy) > 2 * kRimMaxSpanPx)
		return f;
	// Conditioning: fitRim rounds each centred moment (half-pixel units, relative to the
	// box centre) to an integer, an error up to 1/2 each. The centre then moves by at most
	// |M^-1| (|db| / 2 + |dM| |c|) half px, M the 2x2 moment matrix (half px^2 = 4 px^2),
	// |dM| <= 1, |db| <= 0.71, c the centre from the origin in half px. Short arcs of few
	// points make M nearly singular: the fit is ill-conditioned. Only this fit's own
	// rounding matters for its centre: earlier fits chose the mask, which is given here.
	const double tr = 4 * (suu + svv), d4 = 16 * det;
	const double lmin = (tr - std::sqrt(std::max(tr * tr - 4 * d4, 0.0))) / 2;
	const double cc = 2 * std::hypot(f.cx - c.ox, f.cy - c.oy);
	f.sens = (0.36 + cc) / lmin / 2;
	double ss = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i])
			ss += (c.x[i] - f.cx) * (c.x[i] - f.cx) + (c.y[i] - f.cy) * (c.y[i] - f.cy);
	f.r = std::sqrt(ss / cnt);
	f.ok = true;
	return f;
}

// The outcome of stopping with fit f over mask: rms residual, inliers, octants (sure and
// possible: an inlier within the rounding margin of an octant boundary may fall either side).
RefFit refFinish(const RefCtx &c, const std::string &mask, const RefKasa &k)
{
	RefFit f;
	double ss = 0;
	int cnt = 0;
	for (size_t i = 0; i < mask.size(); i++) {
		if (!mask[i])
			continue;
		const double dx = c.x[i] - k.cx, dy = c.y[i] - k.cy, d = std::hypot(dx, dy);
		ss += (d - k.r) * (d - k.r);
		cnt++;
		double a = std::atan2(dy, dx);
		if (a < 0)
			a += 2 * kPi;
		const int o = std::min(7, int(a / (kPi / 4)));
		const double toLo = (a - o * kPi / 4) * d, toHi = ((o + 1) * kPi / 4 - a) * d;  // px along the arc
		const double margin = 0.01 + 2 * k.sens;
		if (toLo > margin && toHi > margin)
			f.surelyOct = uint8_t(f.surelyOct | (1u << o));
		f.maybeOct = uint8_t(f.maybeOct | (1u << o));
		if (toLo <= margin)
			f.maybeOct = uint8_t(f.maybeOct | (1u << ((o + 7) & 7)));
		if (toHi <= margin)
			f.maybeOct = uint8_t(f.maybeOct | (1u << ((o + 1) & 7)));
	}
	f.ok = true;
	f.cx = k.cx;
	f.cy = k.cy;
	f.r = k.r;
	f.rms = std::sqrt(ss / cnt);
	f.inliers = cnt;
	f.sensPx = k.sens;
	return f;
}

struct RefSearch {
	std::vector<RefFit> outs;  // the distinct outcomes reached, fewest flips first
	bool complete = true;      // every state was expanded fully
	bool accepted = false;     // outs.back() was accepted
	int states = 0;            // fits made
	int flips = 0;             // flips on the way to the accepted outcome
	double worstSens = 0;      // largest rounding bound met
};

// Accept: bool(const RefFit &), true to stop.
template <typename Accept>
RefSearch refSearch(const std::vector<RimPoint> &p, Accept accept)
{
	RefSearch s;
	const int n = int(p.size());
	auto offer = [&](const RefFit &f, int flips) {
		s.outs.push_back(f);
		if (accept(f)) {
			s.accepted = true;
			s.flips = flips;
		}
		return s.accepted;
	};
	if (n < kRimMinPoints || n > kRimMaxPoints) {
		offer(RefFit{}, 0);
		return s;
	}
	int32_t minX = p[0].xHalf, maxX = minX, minY = p[0].yHalf, maxY = minY;
	for (const RimPoint &q : p) {
		minX = std::min(minX, q.xHalf);
		maxX = std::max(maxX, q.xHalf);
		minY = std::min(minY, q.yHalf);
		maxY = std::max(maxY, q.yHalf);
	}
	if (maxX - minX > 2 * kRimMaxSpanPx + 2 || maxY - minY > 2 * kRimMaxSpanPx + 2) {
		offer(RefFit{}, 0);
		return s;
	}
	RefCtx c;
	c.ox = (minX + maxX) / 4.0;
	c.oy = (minY + maxY) / 4.0;
	for (const RimPoint &q : p) {
		c.x.push_back(q.xHalf / 2.0);
		c.y.push_back(q.yHalf / 2.0);
	}
	const double thrIn = kRimInsideTolQ16 / 65536.0;  // px
	// buckets[k]: states first reached with k flips: (fit number, mask) to fit, or (-1, mask)
	// for a trimming that left the mask as it was (an outcome, taken in its turn so that
	// outcomes come fewest flips first).
	std::vector<std::vector<std::pair<int, std::string>>> buckets(1);
	std::unordered_set<std::string> seen, outSeen;  // state keys; final masks ("" = no fit)
	auto push = [&](size_t flips, int it, const std::string &mask) {
		if (!seen.insert(mask + char('A' + it)).second)
			return;
		if (buckets.size() <= flips)
			buckets.resize(flips + 1);
		buckets[flips].emplace_back(it, mask);
	};
	auto leaf = [&](const std::string &mask, const RefKasa *k, int flips) {
		if (!outSeen.insert(k ? mask : std::string()).second)
			return false;
		return offer(k ? refFinish(c, mask, *k) : RefFit{}, flips);
	};
	push(0, 0, std::string(size_t(n), 1));
	for (size_t cost = 0; cost < buckets.size(); cost++)
		for (size_t q = 0; q < buckets[cost].size(); q++) {
			if (s.states >= kRefMaxStates) {
				s.complete = false;
				return s;
			}
			s.states++;
			const int it = buckets[cost][q].first;
			const std::string mask = buckets[cost][q].second;  // a copy: push may grow the bucket
			const RefKasa k = refKasa(c, mask);
			if (it < 0) {  // converged
				if (leaf(mask, &k, int(cost)))
					return s;
				continue;
			}
			if (!k.ok) {
				if (leaf(mask, nullptr, int(cost)))
					return s;
				continue;
			}
			s.worstSens = std::max(s.worstSens, k.sens);
			if (it == kRimIterations - 1) {  // the last fit: its trimming is not used
				if (leaf(mask, &k, int(cost)))
					return s;
				continue;
			}
			std::string next(size_t(n), 0);
			std::vector<size_t> amb;
			const double margin = 5e-4 + 3 * k.sens;
			for (size_t i = 0; i < size_t(n); i++) {
				const double d = std::hypot(c.x[i] - k.cx, c.y[i] - k.cy);
				next[i] = d >= k.r - thrIn;
				if (std::abs(d - (k.r - thrIn)) < margin)
					amb.push_back(i);
			}
			// The flip sets: all subsets, or (too many points) those of up to two.
			std::vector<std::vector<size_t>> flipSets;
			if (amb.size() <= kRefMaxAmbiguous) {
				for (uint32_t bits = 0; bits < (1u << amb.size()); bits++) {
					std::vector<size_t> f;
					for (size_t j = 0; j < amb.size(); j++)
						if ((bits >> j) & 1)
							f.push_back(amb[j]);
					flipSets.push_back(f);
				}
			} else {
				s.complete = false;
				flipSets.push_back({});
				for (size_t a = 0; a < amb.size(); a++) {
					flipSets.push_back({amb[a]});
					for (size_t b = a + 1; b < amb.size(); b++)
						flipSets.push_back({amb[a], amb[b]});
				}
			}
			std::sort(flipSets.begin(), flipSets.end(),
				  [](const auto &a, const auto &b) { return a.size() < b.size(); });
			for (const std::vector<size_t> &f : flipSets) {
				std::string nx = next;
				for (size_t i : f)
					nx[i] ^= 1;
				push(cost + f.size(), nx == mask ? -1 : it + 1, nx);
			}
		}
	return s;
}

// Every outcome the real-number fit allows, fewest flips first (so [0] follows the
// real-number rule throughout); empty when the walk was cut short.
std::vector<RefFit> refFits(const std::vector<RimPoint> &p)
{
	RefSearch s = refSearch(p, [](const RefFit &) { return false; });
	if (!s.complete)
		return {};
	return s.outs;
}

RimCircle fit(const std::vector<RimPoint> &p)
{
	RimCircle c;
	c.cxQ16 = 12345;  // fitRim must overwrite everything
	c.octants = 0x5a;
	fitRim(p.data(), int(p.size()), &c);
	return c;
}

double q16(int32_t v) { return v / 65536.0; }

// Points of a noisy arc (half pixels), optionally with occluder edges inside it.
std::vector<RimPoint> randomArc(std::mt19937 &rng)
{
	std::uniform_real_distribution<double> u(0, 1);
	std::normal_distribution<double> g(0, 1);
	const double R = 1.5 + std::pow(u(rng), 2) * 126;
	const double cx = 2 * R + 2 + u(rng) * 30000, cy = 2 * R + 2 + u(rng) * 30000;  // px
	const double sigma = std::array<double, 4>{0.0, 0.25, 0.5, 1.0}[rng() % 4];
	const double a0 = u(rng) * 2 * kPi, extent = (0.25 + 0.75 * u(rng)) * 2 * kPi;
	const int n = kRimMinPoints + int(rng() % 500);
	std::vector<RimPoint> p;
	for (int i = 0; i < n; i++) {
		const double a = a0 + extent * u(rng), rr = R + sigma * g(rng);
		p.push_back({int32_t(std::lround(2 * (cx + rr * std::cos(a)))), int32_t(std::lround(2 * (cy + rr * std::sin(a))))});
	}
	if (rng() & 1) {
		// A chord-like occluder edge well inside the circle.
		const int m = int(rng() % uint32_t(n / 2 + 1));
		const double b = u(rng) * 2 * kPi, depth = 0.2 + 0.6 * u(rng);
		for (int i = 0; i < m; i++) {
			const double t = (u(rng) - 0.5) * R;
			const double px = cx + depth * R * std::cos(b) - t * std::sin(b);
			const double py = cy + depth * R * std::sin(b) + t * std::cos(b);
			p.push_back({int32_t(std::lround(2 * px)), int32_t(std::lround(2 * py))});
		}
	}
	std::shuffle(p.begin(), p.end(), rng);
	if (p.size() > size_t(kRimMaxPoints))
		p.resize(size_t(kRimMaxPoints));
	return p;
}

} // namespace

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
// 3. Accuracy on rasterised discs: whole, bitten, hollowed, clipped
// ---------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------
// 4. Degenerate inputs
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

// ---------------------------------------------------------------------------
// 5. The Detector fills Blob::rim
// ---------------------------------------------------------------------------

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
