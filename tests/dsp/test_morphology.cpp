// Word-parallel 3x3 erosion/dilation/open-close must equal the per-pixel reference
// bit for bit, borders and padded strides included.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "dsp/morphology.hpp"

using namespace mocapi::dsp;

namespace {

constexpr uint64_t kPadSentinel = 0xA5A5'5A5A'DEAD'BEEFull;

// A plane with its own storage; padding words past wordsPerRow hold a sentinel
// that no kernel may touch.
struct Plane {
	std::vector<uint64_t> store;
	BitPlane p;
	Plane(int32_t w, int32_t h, int32_t padWords)
	{
		p.width = w;
		p.height = h;
		p.strideWords = wordsPerRow(w) + padWords;
		store.assign(size_t(p.strideWords) * size_t(h > 0 ? h : 1), 0);
		p.words = store.data();
		for (int32_t y = 0; y < h; y++)
			for (int32_t i = wordsPerRow(w); i < p.strideWords; i++)
				p.row(y)[i] = kPadSentinel;
	}
	void fillRandom(std::mt19937 &rng, uint32_t permille)
	{
		std::uniform_int_distribution<uint32_t> d(0, 999);
		for (int32_t y = 0; y < p.height; y++)
			for (int32_t x = 0; x < p.width; x++)
				p.set(x, y, d(rng) < permille);
	}
	// Blobby mask: a few random filled rectangles plus salt noise, so that
	// erosion does not simply empty it.
	void fillBlobby(std::mt19937 &rng)
	{
		fillRandom(rng, 20);
		std::uniform_int_distribution<int32_t> dx(0, p.width - 1), dy(0, p.height - 1);
		std::uniform_int_distribution<int32_t> ds(1, 12);
		for (int k = 0; k < 8; k++) {
			const int32_t x0 = dx(rng), y0 = dy(rng), sw = ds(rng), sh = ds(rng);
			for (int32_t y = y0; y < y0 + sh && y < p.height; y++)
				for (int32_t x = x0; x < x0 + sw && x < p.width; x++)
					p.set(x, y, (x * 7 + y * 3) % 23 != 0);  // pin holes for closing
		}
	}
	// Mostly empty rows: a few rectangles and isolated single pixels, no salt (the empty-row
	// shortcut of the fast paths).
	void fillSparse(std::mt19937 &rng)
	{
		fillAll(false);
		std::uniform_int_distribution<int32_t> dx(0, p.width - 1), dy(0, p.height - 1);
		std::uniform_int_distribution<int32_t> ds(1, 9);
		for (int k = 0; k < 3; k++) {
			const int32_t x0 = dx(rng), y0 = dy(rng), sw = ds(rng), sh = ds(rng);
			for (int32_t y = y0; y < y0 + sh && y < p.height; y++)
				for (int32_t x = x0; x < x0 + sw && x < p.width; x++)
					p.set(x, y, true);
			p.set(dx(rng), dy(rng), true);
		}
	}
	void fillAll(bool v)
	{
		for (int32_t y = 0; y < p.height; y++)
			for (int32_t x = 0; x < p.width; x++)
				p.set(x, y, v);
	}
	void copyFrom(const Plane &o)
	{
		for (int32_t y = 0; y < p.height; y++)
			for (int32_t x = 0; x < p.width; x++)
				p.set(x, y, o.p.get(x, y));
	}
};

// Pixels equal, the last-word invariant holds and the padding is untouched.
::testing::AssertionResult samePlane(const Plane &a, const Plane &b)
{
	const int32_t n = wordsPerRow(a.p.width);
	for (int32_t y = 0; y < a.p.height; y++) {
		for (int32_t x = 0; x < a.p.width; x++)
			if (a.p.get(x, y) != b.p.get(x, y))
				return ::testing::AssertionFailure() << "pixel (" << x << "," << y << ") differs";
		for (const Plane *q : {&a, &b}) {
			const int32_t rem = q->p.width & 63;
			if (rem != 0 && (q->p.row(y)[n - 1] >> rem) != 0)
				return ::testing::AssertionFailure() << "bits past width set in row " << y;
			for (int32_t i = n; i < q->p.strideWords; i++)
				if (q->p.row(y)[i] != kPadSentinel)
					return ::testing::AssertionFailure() << "padding written in row " << y;
		}
	}
	return ::testing::AssertionSuccess();
}

const int32_t kWidths[] = {1, 2, 63, 64, 65, 127, 128, 129, 641};
const int32_t kHeights[] = {1, 2, 3, 480};

} // namespace

TEST(Morphology, ErodeDilateMatchReferenceAllSizes)
{
	std::mt19937 rng(1234);
	for (int32_t w : kWidths) {
		for (int32_t h : kHeights) {
			for (int32_t pad : {0, 1, 3}) {
				for (int variant = 0; variant < 5; variant++) {
					SCOPED_TRACE(::testing::Message() << "w=" << w << " h=" << h << " pad=" << pad
									  << " variant=" << variant);
					Plane src(w, h, pad), fast(w, h, pad + 1), ref(w, h, pad);
					switch (variant) {
					case 0: src.fillRandom(rng, 500); break;
					case 1: src.fillRandom(rng, 900); break;
					case 2: src.fillRandom(rng, 80); break;
					case 3: src.fillBlobby(rng); break;
					default:
						src.fillSparse(rng);
						fast.fillAll(true);  // stale output: empty rows must be cleared
						break;
					}
					erode3x3(src.p, fast.p);
					erode3x3Reference(src.p, ref.p);
					ASSERT_TRUE(samePlane(fast, ref)) << "erode";
					if (variant == 4)
						fast.fillAll(true);
					dilate3x3(src.p, fast.p);
					dilate3x3Reference(src.p, ref.p);
					ASSERT_TRUE(samePlane(fast, ref)) << "dilate";
				}
			}
		}
	}
}

// The row-skipping paths: an output without padding (cleared as one run of words) holding
// stale bits, sparse rows at the 64-row boundaries of the row bits and at both borders,
// and a plane taller than the tracked height (every row gets the word loop).
TEST(Morphology, SparseRowsContiguousOutputAndTallPlanes)
{
	std::mt19937 rng(77);
	for (int32_t h : {63, 64, 65, 129, 200, 32800}) {
		for (int32_t w : {3, 65, 130}) {
			if (h == 32800 && w != 3)
				continue;
			SCOPED_TRACE(::testing::Message() << "w=" << w << " h=" << h);
			Plane src(w, h, 0), fast(w, h, 0), ref(w, h, 0);
			src.fillAll(false);
			std::uniform_int_distribution<int32_t> dx(0, w - 1);
			for (int32_t y : {0, 1, 62, 63, 64, 65, 127, 128, h - 2, h - 1}) {
				if (y < 0 || y >= h)
					continue;
				const int32_t x = dx(rng);
				src.p.set(x, y, true);
				if (y + 1 < h)
					src.p.set(x, y + 1, true);
				if (x + 1 < w)
					src.p.set(x + 1, y, true);
			}
			for (int pass = 0; pass < 2; pass++) {
				fast.fillAll(true);  // stale output
				if (pass == 0) {
					erode3x3(src.p, fast.p);
					erode3x3Reference(src.p, ref.p);
				} else {
					dilate3x3(src.p, fast.p);
					dilate3x3Reference(src.p, ref.p);
				}
				ASSERT_TRUE(samePlane(fast, ref)) << (pass == 0 ? "erode" : "dilate");
			}
			// A solid band: erosion keeps its inside rows, including across 64-row words.
			src.fillAll(false);
			for (int32_t y = h / 3; y < h / 3 + 70 && y < h; y++)
				for (int32_t x = 0; x < w; x++)
					src.p.set(x, y, true);
			fast.fillAll(true);
			erode3x3(src.p, fast.p);
			erode3x3Reference(src.p, ref.p);
			ASSERT_TRUE(samePlane(fast, ref)) << "erode band";
		}
	}
}

TEST(Morphology, FullAndEmptyPlanesKeepBorders)
{
	for (int32_t w : kWidths) {
		for (int32_t h : kHeights) {
			SCOPED_TRACE(::testing::Message() << "w=" << w << " h=" << h);
			Plane full(w, h, 1), empty(w, h, 2), out(w, h, 0);
			full.fillAll(true);
			// Border rule: outside counts as set for erosion, so a full plane survives.
			erode3x3(full.p, out.p);
			ASSERT_TRUE(samePlane(out, full));
			dilate3x3(full.p, out.p);
			ASSERT_TRUE(samePlane(out, full));
			// And outside counts as clear for dilation: nothing appears from nowhere.
			dilate3x3(empty.p, out.p);
			ASSERT_TRUE(samePlane(out, empty));
			erode3x3(empty.p, out.p);
			ASSERT_TRUE(samePlane(out, empty));
			Plane scratch(w, h, 0);
			openClose(full.p, scratch.p, 3, 3);
			Plane fullCopy(w, h, 1);
			fullCopy.fillAll(true);
			ASSERT_TRUE(samePlane(full, fullCopy));
		}
	}
}

TEST(Morphology, SinglePixelAndLines)
{
	// One pixel dilates to a 3x3 block (clipped at borders), and erodes away.
	const int32_t w = 129, h = 7;
	for (int32_t px : {0, 1, 62, 63, 64, 65, 127, 128}) {
		for (int32_t py : {0, 3, 6}) {
			Plane src(w, h, 0), out(w, h, 0);
			src.p.set(px, py, true);
			dilate3x3(src.p, out.p);
			for (int32_t y = 0; y < h; y++)
				for (int32_t x = 0; x < w; x++) {
					const bool expect = x >= px - 1 && x <= px + 1 && y >= py - 1 && y <= py + 1;
					ASSERT_EQ(out.p.get(x, y), expect) << px << "," << py << " at " << x << "," << y;
				}
			erode3x3(src.p, out.p);
			for (int32_t y = 0; y < h; y++)
				for (int32_t x = 0; x < w; x++)
					ASSERT_FALSE(out.p.get(x, y));
		}
	}
	// 1-px lines: opening removes them, closing keeps them; matches reference.
	for (int32_t lw : {1, 64, 65, 641}) {
		for (int32_t lh : {1, 2, 3, 480}) {
			Plane a(lw, lh, 1), b(lw, lh, 0), sa(lw, lh, 0), sb(lw, lh, 2);
			for (int32_t x = 0; x < lw; x++)
				a.p.set(x, lh / 2, true);  // horizontal line
			for (int32_t y = 0; y < lh; y++)
				a.p.set(lw / 2, y, true);  // vertical line
			b.copyFrom(a);
			openClose(a.p, sa.p, 1, 1);
			openCloseReference(b.p, sb.p, 1, 1);
			ASSERT_TRUE(samePlane(a, b)) << lw << "x" << lh;
			Plane c(lw, lh, 0), d(lw, lh, 0);
			for (int32_t x = 0; x < lw; x++)
				c.p.set(x, lh / 2, true);
			d.copyFrom(c);
			Plane e(lw, lh, 0);
			e.copyFrom(c);
			openClose(c.p, sa.p, 0, 2);
			openCloseReference(d.p, sb.p, 0, 2);
			ASSERT_TRUE(samePlane(c, d)) << lw << "x" << lh;
			// Closing a full-width line far from the top/bottom: dilation grows it,
			// erosion (outside = set at the left/right ends) shrinks it back exactly.
			if (lh == 480) {
				ASSERT_TRUE(samePlane(c, e)) << lw << "x" << lh;
			}
		}
	}
}

TEST(Morphology, OpenCloseIterationsMatchReference)
{
	std::mt19937 rng(99);
	struct Size {
		int32_t w, h;
	};
	// Every iteration pair on the small and odd sizes; the big frame gets a few pairs.
	std::vector<Size> sizes;
	for (int32_t w : kWidths)
		for (int32_t h : {1, 2, 3})
			sizes.push_back({w, h});
	sizes.push_back({65, 37});
	sizes.push_back({129, 50});
	for (const Size s : sizes) {
		for (int32_t o = 0; o <= 3; o++) {
			for (int32_t c = 0; c <= 3; c++) {
				SCOPED_TRACE(::testing::Message() << s.w << "x" << s.h << " open=" << o << " close=" << c);
				Plane fast(s.w, s.h, 1), ref(s.w, s.h, 0), sf(s.w, s.h, 2), sr(s.w, s.h, 0);
				fast.fillBlobby(rng);
				ref.copyFrom(fast);
				openClose(fast.p, sf.p, o, c);
				openCloseReference(ref.p, sr.p, o, c);
				ASSERT_TRUE(samePlane(fast, ref));
			}
		}
	}
	const int32_t pairs[][2] = {{1, 1}, {2, 3}, {0, 1}};
	for (const auto &pc : pairs) {
		Plane fast(641, 480, 3), ref(641, 480, 0), sf(641, 480, 0), sr(641, 480, 1);
		fast.fillBlobby(rng);
		ref.copyFrom(fast);
		openClose(fast.p, sf.p, pc[0], pc[1]);
		openCloseReference(ref.p, sr.p, pc[0], pc[1]);
		ASSERT_TRUE(samePlane(fast, ref)) << "641x480 open=" << pc[0] << " close=" << pc[1];
	}
}

TEST(Morphology, ZeroIterationsIsIdentity)
{
	std::mt19937 rng(5);
	Plane a(127, 9, 1), b(127, 9, 0), s(127, 9, 0);
	a.fillRandom(rng, 500);
	b.copyFrom(a);
	openClose(a.p, s.p, 0, 0);
	EXPECT_TRUE(samePlane(a, b));
}
