// Run-based union-find labelling against a flood-fill reference: every component's
// area, bounding box and moments, the two-largest selection, centroids, capacity
// overflow behaviour and memory bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <tuple>
#include <vector>

#include "dsp/label.hpp"
#include "plane_reference.hpp"

using namespace mocapi::dsp;
using namespace mocapi::dsp::plane_ref;

namespace {

int32_t centroidQ16(uint64_t sum, uint32_t area)
{
	// round(sum * 2^16 / area), half up (values are non-negative).
	return int32_t((sum * 65536u * 2u + area) / (2u * uint64_t(area)));
}

// A labeller whose memory sits between canaries.
struct Harness {
	LabelConfig cfg;
	std::vector<uint8_t> mem;
	Labeller lab;
	static constexpr size_t kCanary = 64;
	static constexpr size_t kMisalign = 3;
	explicit Harness(LabelConfig c) : cfg(c)
	{
		const size_t n = labellerBytes(cfg);
		mem.assign(n + 2 * kCanary + kMisalign, 0xCD);
		EXPECT_FALSE(lab.init(cfg, mem.data() + kCanary + kMisalign, n - 1).ok());
		EXPECT_TRUE(lab.init(cfg, mem.data() + kCanary + kMisalign, n).ok());
	}
	bool canariesIntact() const
	{
		const size_t n = labellerBytes(cfg);
		for (size_t i = 0; i < kCanary + kMisalign; i++)
			if (mem[i] != 0xCD)
				return false;
		for (size_t i = kCanary + kMisalign + n; i < mem.size(); i++)
			if (mem[i] != 0xCD)
				return false;
		return true;
	}
};

// Full comparison of the labeller against flood fill on one plane.
void checkAgainstFloodFill(Harness &h, const BitPlane &p)
{
	ClassBlobs out;
	const Status st = h.lab.label(p, &out);
	ASSERT_EQ(st, kStatusOk);
	std::vector<Comp> ref = floodFill(p);
	std::erase_if(ref, [&](const Comp &c) { return c.area < h.cfg.minArea; });

	std::vector<LabelStats> got;
	h.lab.forEachComponent([&](const LabelStats &s) { got.push_back(s); });
	ASSERT_EQ(got.size(), ref.size());
	ASSERT_EQ(out.components, ref.size());
	for (size_t i = 0; i < ref.size(); i++) {
		SCOPED_TRACE(::testing::Message() << "component " << i);
		EXPECT_EQ(got[i].area, ref[i].area);
		EXPECT_EQ(got[i].sumX, ref[i].sumX);
		EXPECT_EQ(got[i].sumY, ref[i].sumY);
		EXPECT_EQ(got[i].x0, ref[i].x0);
		EXPECT_EQ(got[i].y0, ref[i].y0);
		EXPECT_EQ(got[i].x1, ref[i].x1);
		EXPECT_EQ(got[i].y1, ref[i].y1);
	}

	// Two largest by ball-like area (label.hpp: min(area, 326 * t^2 / 2^7), t = area / longer
	// side, in q8 and truncated), then area desc, then (y0, x0), then raster order.
	const auto ball = [](const Comp &c) {
		const int64_t side = std::max<int64_t>(c.x1 - c.x0 + 1, c.y1 - c.y0 + 1);
		const int64_t t = (int64_t{c.area} << 8) / side;
		return std::min<int64_t>(c.area, (t * t * 326) >> 23);
	};
	std::vector<Comp> sorted = ref;
	// Descending keys negated, so one lexicographic tuple order states the whole ranking.
	const auto rankKey = [&](const Comp &c) {
		return std::make_tuple(-ball(c), -int64_t{c.area}, c.y0, c.x0, c.order);
	};
	std::stable_sort(sorted.begin(), sorted.end(),
			 [&](const Comp &a, const Comp &b) { return rankKey(a) < rankKey(b); });
	const size_t keep = std::min<size_t>(2, sorted.size());
	ASSERT_EQ(out.count, keep);
	for (size_t k = 0; k < keep; k++) {
		const Blob &b = out.blob[k];
		const Comp &c = sorted[k];
		EXPECT_EQ(b.area, c.area);
		EXPECT_EQ(b.x0, c.x0);
		EXPECT_EQ(b.y0, c.y0);
		EXPECT_EQ(b.x1, c.x1);
		EXPECT_EQ(b.y1, c.y1);
		EXPECT_EQ(b.cxQ16, centroidQ16(c.sumX, c.area));
		EXPECT_EQ(b.cyQ16, centroidQ16(c.sumY, c.area));
	}
	ASSERT_TRUE(h.canariesIntact());
}

LabelConfig cfgFor(int32_t w, int32_t h, uint32_t minArea = 1)
{
	LabelConfig c;
	c.width = w;
	c.height = h;
	c.maxLabels = std::max(16, w * h / 2 + 2); // enough for any mask
	c.maxRuns = w * h + 1;
	c.minArea = minArea;
	return c;
}

} // namespace

TEST(Label, RandomMasksMatchFloodFill)
{
	std::mt19937 rng(2024);
	std::uniform_int_distribution<uint32_t> d(0, 999);
	for (int32_t w : {1, 2, 3, 63, 64, 65, 127, 128, 129, 641}) {
		for (int32_t h : {1, 2, 3, 50}) {
			for (uint32_t permille : {100u, 400u, 550u, 800u}) {
				for (uint32_t minArea : {1u, 4u}) {
					SCOPED_TRACE(::testing::Message()
						     << w << "x" << h << " density=" << permille
						     << " minArea=" << minArea);
					Harness hs(cfgFor(w, h, minArea));
					Plane pl(w, h, int32_t(d(rng) % 3));
					for (int32_t y = 0; y < h; y++)
						for (int32_t x = 0; x < w; x++)
							pl.set(x, y, d(rng) < permille);
					checkAgainstFloodFill(hs, pl.p);
				}
			}
		}
	}
}

TEST(Label, RandomBlobsAtVgaMatchFloodFill)
{
	std::mt19937 rng(7);
	for (int trial = 0; trial < 4; trial++) {
		Harness hs(cfgFor(640, 480, 4));
		Plane pl(640, 480, 2);
		std::uniform_int_distribution<int32_t> cx(-20, 660), cy(-20, 500), rad(1, 40);
		for (int k = 0; k < 40; k++) {
			const int32_t x0 = cx(rng), y0 = cy(rng), r = rad(rng);
			for (int32_t y = y0 - r; y <= y0 + r; y++)
				for (int32_t x = x0 - r; x <= x0 + r; x++)
					if (x >= 0 && y >= 0 && x < 640 && y < 480 &&
					    (x - x0) * (x - x0) + (y - y0) * (y - y0) <= r * r)
						pl.set(x, y);
		}
		checkAgainstFloodFill(hs, pl.p);
	}
}

TEST(Label, EmptyAndFullPlanes)
{
	for (int32_t w : {1, 63, 64, 65, 641}) {
		for (int32_t h : {1, 2, 480}) {
			SCOPED_TRACE(::testing::Message() << w << "x" << h);
			LabelConfig c = cfgFor(w, h, 1);
			c.maxLabels = 4;
			Harness hs(c);
			Plane pl(w, h);
			ClassBlobs out;
			ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
			EXPECT_EQ(out.count, 0);
			EXPECT_EQ(out.components, 0u);
			for (int32_t y = 0; y < h; y++)
				for (int32_t x = 0; x < w; x++)
					pl.set(x, y);
			ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
			ASSERT_EQ(out.count, 1);
			EXPECT_EQ(out.components, 1u);
			EXPECT_EQ(out.blob[0].area, uint32_t(w * h));
			// Mean of 0..w-1 is (w - 1) / 2: in q16 that is (w - 1) << 15.
			EXPECT_EQ(out.blob[0].cxQ16, (w - 1) << 15);
			EXPECT_EQ(out.blob[0].cyQ16, (h - 1) << 15);
			EXPECT_EQ(out.blob[0].x0, 0);
			EXPECT_EQ(out.blob[0].y0, 0);
			EXPECT_EQ(out.blob[0].x1, w - 1);
			EXPECT_EQ(out.blob[0].y1, h - 1);
			EXPECT_TRUE(hs.canariesIntact());
		}
	}
}

// A long thin stroke (the mixed pixels along a sleeve in front of a backdrop of a marker's
// colour) has more pixels than a ball but is not one: the ball and the smaller ball rank first.
TEST(Label, StrokesRankAfterBalls)
{
	const int32_t w = 96, h = 40;
	Harness hs(cfgFor(w, h));
	Plane pl(w, h);
	for (int32_t x = 2; x < 92; x++) // 90 x 3 stroke: 270 px
		for (int32_t y = 2; y < 5; y++)
			pl.set(x, y);
	for (int32_t y = 0; y < h; y++) // discs of radius 7 (149 px) and 5
		for (int32_t x = 0; x < w; x++) {
			if ((x - 20) * (x - 20) + (y - 20) * (y - 20) <= 49)
				pl.set(x, y);
			if ((x - 60) * (x - 60) + (y - 25) * (y - 25) <= 25)
				pl.set(x, y);
		}
	checkAgainstFloodFill(hs, pl.p);
	ClassBlobs out;
	ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
	EXPECT_EQ(out.components, 3u);
	ASSERT_EQ(out.count, 2);
	EXPECT_EQ(out.blob[0].x0, 13);
	EXPECT_EQ(out.blob[1].x0, 55);
}

TEST(Label, BlobsTouchingEveryBorder)
{
	for (int32_t w : {64, 65, 129}) {
		const int32_t h = 20;
		Harness hs(cfgFor(w, h));
		Plane pl(w, h);
		// Four corner blocks and mid-edge bars, each separate.
		for (int32_t y = 0; y < 3; y++)
			for (int32_t x = 0; x < 3; x++) {
				pl.set(x, y);
				pl.set(w - 1 - x, y);
				pl.set(x, h - 1 - y);
				pl.set(w - 1 - x, h - 1 - y);
			}
		for (int32_t x = 10; x < w - 10; x++) {
			pl.set(x, 0);
			pl.set(x, h - 1);
		}
		for (int32_t y = 7; y < 13; y++) {
			pl.set(0, y);
			pl.set(w - 1, y);
		}
		checkAgainstFloodFill(hs, pl.p);
		ClassBlobs out;
		ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
		EXPECT_EQ(out.components, 8u);
		// A ring along the whole border is one component.
		Plane ring(w, h);
		for (int32_t x = 0; x < w; x++) {
			ring.set(x, 0);
			ring.set(x, h - 1);
		}
		for (int32_t y = 0; y < h; y++) {
			ring.set(0, y);
			ring.set(w - 1, y);
		}
		ASSERT_EQ(hs.lab.label(ring.p, &out), kStatusOk);
		EXPECT_EQ(out.components, 1u);
		EXPECT_EQ(out.blob[0].area, uint32_t(2 * w + 2 * h - 4));
		checkAgainstFloodFill(hs, ring.p);
	}
}

TEST(Label, OnePixelLinesAndDiagonals)
{
	const int32_t w = 131, h = 70;
	Harness hs(cfgFor(w, h));
	{
		Plane pl(w, h);
		for (int32_t x = 0; x < w; x++)
			pl.set(x, 5); // horizontal across word boundaries
		for (int32_t y = 10; y < h; y++)
			pl.set(64, y); // vertical on a word's first bit
		for (int32_t k = 0; k < 60; k++)
			pl.set(k, 10 + k); // diagonal, touches only corners
		checkAgainstFloodFill(hs, pl.p);
		ClassBlobs out;
		ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
		EXPECT_EQ(out.components, 3u);
	}
	{
		// Checkerboard: with 8-connectivity all set pixels form one component.
		Plane pl(w, h);
		for (int32_t y = 0; y < h; y++)
			for (int32_t x = 0; x < w; x++)
				if (((x + y) & 1) == 0)
					pl.set(x, y);
		ClassBlobs out;
		ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
		EXPECT_EQ(out.components, 1u);
		EXPECT_EQ(out.blob[0].area, uint32_t((w * h + 1) / 2));
		checkAgainstFloodFill(hs, pl.p);
	}
	{
		// Anti-diagonal staircase going up-right: each row's run touches the previous
		// row's run only at a corner on the other side.
		Plane pl(w, h);
		for (int32_t k = 0; k < 60; k++)
			pl.set(100 - k, k);
		ClassBlobs out;
		ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
		EXPECT_EQ(out.components, 1u);
		EXPECT_EQ(out.blob[0].area, 60u);
		// Gap of one pixel column is not connected.
		Plane gap(w, h);
		gap.set(10, 10);
		gap.set(12, 11);
		ASSERT_EQ(hs.lab.label(gap.p, &out), kStatusOk);
		EXPECT_EQ(out.components, 2u);
	}
}

TEST(Label, UShapesAndCombsNeedLateMerges)
{
	const int32_t w = 200, h = 60;
	Harness hs(cfgFor(w, h));
	Plane pl(w, h);
	// Comb: 20 prongs from the top, joined only by the bottom bar; the labels of
	// all prongs merge on the last row. Right-to-left joins exercise both union orders.
	for (int32_t k = 0; k < 20; k++)
		for (int32_t y = 0; y < 50; y++)
			pl.set(5 + 9 * k, y);
	for (int32_t x = 5; x <= 5 + 9 * 19; x++)
		pl.set(x, 50);
	// Inverted U joined at the top only by a diagonal pixel.
	for (int32_t y = 0; y < 40; y++) {
		pl.set(190, y + 5);
		pl.set(197, y + 5);
	}
	for (int32_t x = 191; x < 197; x++)
		pl.set(x, 4);
	// Spiral-ish: a U whose right arm is much longer, then joined from below by a hook.
	for (int32_t x = 0; x < 3; x++)
		pl.set(x, 58);
	pl.set(3, 59);
	checkAgainstFloodFill(hs, pl.p);
	ClassBlobs out;
	ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
	EXPECT_EQ(out.components, 3u);
	EXPECT_EQ(out.blob[0].area, 20u * 50u + uint32_t(9 * 19 + 1));
}

TEST(Label, TwoLargestTieBreaks)
{
	const int32_t w = 100, h = 40;
	Harness hs(cfgFor(w, h));
	Plane pl(w, h);
	auto square = [&](int32_t x0, int32_t y0, int32_t s) {
		for (int32_t y = y0; y < y0 + s; y++)
			for (int32_t x = x0; x < x0 + s; x++)
				pl.set(x, y);
	};
	square(60, 20, 4); // area 16, lower row
	square(10, 20, 4); // area 16, same row, more left -> second
	square(80, 2, 4);  // area 16, top row -> first
	square(30, 30, 3); // area 9
	ClassBlobs out;
	ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
	ASSERT_EQ(out.count, 2);
	EXPECT_EQ(out.components, 4u);
	EXPECT_EQ(out.blob[0].x0, 80);
	EXPECT_EQ(out.blob[1].x0, 10);
	EXPECT_EQ(out.blob[1].y0, 20);
	// Centroid of the 4x4 square at (10, 20): (11.5, 21.5).
	EXPECT_EQ(out.blob[1].cxQ16, 23 << 15);
	EXPECT_EQ(out.blob[1].cyQ16, 43 << 15);
	checkAgainstFloodFill(hs, pl.p);
}

TEST(Label, MinAreaIgnoresSpecks)
{
	Harness hs(cfgFor(50, 10, 5));
	Plane pl(50, 10);
	pl.set(1, 1);
	pl.set(2, 2); // area 2 speck
	for (int32_t x = 10; x < 15; x++)
		pl.set(x, 5); // area 5, kept
	ClassBlobs out;
	ASSERT_EQ(hs.lab.label(pl.p, &out), kStatusOk);
	EXPECT_EQ(out.components, 1u);
	ASSERT_EQ(out.count, 1);
	EXPECT_EQ(out.blob[0].area, 5u);
	EXPECT_EQ(out.blob[0].cxQ16, 12 << 16);
}

TEST(Label, LabelOverflowIsReportedAndBounded)
{
	const int32_t w = 129, h = 64;
	LabelConfig c = cfgFor(w, h, 1);
	c.maxLabels = 10;
	Harness hs(c);
	Plane pl(w, h);
	// 2x2 dots on a grid: 32 x 16 = 512 components, each needs one label.
	for (int32_t y = 0; y + 1 < h; y += 4)
		for (int32_t x = 0; x + 1 < w; x += 4) {
			pl.set(x, y);
			pl.set(x + 1, y);
			pl.set(x, y + 1);
			pl.set(x + 1, y + 1);
		}
	ClassBlobs out;
	const Status st = hs.lab.label(pl.p, &out);
	EXPECT_TRUE(st.warnings & kWarnLabelOverflow);
	EXPECT_FALSE(st.warnings & kWarnRunOverflow);
	EXPECT_EQ(out.components, 10u);
	ASSERT_EQ(out.count, 2);
	// The kept blobs are real, complete dots of the first row.
	for (int k = 0; k < 2; k++) {
		EXPECT_EQ(out.blob[k].area, 4u);
		EXPECT_EQ(out.blob[k].y0, 0);
		EXPECT_EQ(out.blob[k].y1, 1);
		EXPECT_EQ(out.blob[k].x1 - out.blob[k].x0, 1);
	}
	EXPECT_EQ(out.blob[0].x0, 0);
	EXPECT_EQ(out.blob[1].x0, 4);
	EXPECT_TRUE(hs.canariesIntact());
	// Random noise at every density with a tiny capacity: never out of bounds.
	std::mt19937 rng(3);
	std::uniform_int_distribution<uint32_t> d(0, 999);
	for (uint32_t permille : {50u, 300u, 500u, 700u}) {
		for (int32_t y = 0; y < h; y++)
			for (int32_t x = 0; x < w; x++)
				pl.set(x, y, d(rng) < permille);
		const Status s2 = hs.lab.label(pl.p, &out);
		EXPECT_TRUE(s2.warnings & kWarnLabelOverflow);
		EXPECT_LE(out.components, 10u);
		EXPECT_LE(out.count, 2);
		for (int k = 0; k < out.count; k++) {
			EXPECT_GE(out.blob[k].area, 1u);
			EXPECT_LE(out.blob[k].area, uint32_t(w * h));
			EXPECT_GE(out.blob[k].x0, 0);
			EXPECT_LE(out.blob[k].x1, w - 1);
			EXPECT_LE(out.blob[k].y1, h - 1);
			EXPECT_GE(out.blob[k].cxQ16, out.blob[k].x0 * 65536);
			EXPECT_LE(out.blob[k].cxQ16, out.blob[k].x1 * 65536);
		}
		EXPECT_TRUE(hs.canariesIntact());
	}
}

TEST(Label, RunOverflowStopsAndReports)
{
	const int32_t w = 64, h = 40;
	LabelConfig c = cfgFor(w, h, 1);
	c.maxRuns = 100;
	Harness hs(c);
	Plane pl(w, h);
	// Alternating columns: 32 runs per row, vertical bars are 32 components.
	for (int32_t y = 0; y < h; y++)
		for (int32_t x = 0; x < w; x += 2)
			pl.set(x, y);
	ClassBlobs out;
	const Status st = hs.lab.label(pl.p, &out);
	EXPECT_TRUE(st.warnings & kWarnRunOverflow);
	// 32 runs per row: the count passes 100 in row 3 (128 runs), rows 0..3 labelled.
	EXPECT_EQ(out.components, 32u);
	ASSERT_EQ(out.count, 2);
	EXPECT_EQ(out.blob[0].area, 4u);
	EXPECT_EQ(out.blob[0].y1, 3);
	EXPECT_TRUE(hs.canariesIntact());
}

TEST(Label, RejectsBadConfigAndPlane)
{
	LabelConfig c;
	c.width = 0;
	c.height = 10;
	std::vector<uint8_t> mem(labellerBytes(cfgFor(10, 10)) + 16);
	Labeller lab;
	EXPECT_FALSE(lab.init(c, mem.data(), mem.size()).ok());
	c.width = 40000;
	EXPECT_FALSE(lab.init(c, mem.data(), mem.size()).ok());
	ASSERT_TRUE(lab.init(cfgFor(10, 10), mem.data(), mem.size()).ok());
	Plane other(11, 10);
	ClassBlobs out;
	EXPECT_EQ(lab.label(other.p, &out), Status::error(kErrInput));
	EXPECT_EQ(out.count, 0);
}
