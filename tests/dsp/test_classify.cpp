// Colour classification: table conversion, masks versus the direct box test, and the
// fast kernel bit-exact with the per-pixel reference on every pixel format, odd widths,
// padded and negative strides, row bands, with and without background drop.
#include "dsp/classify.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "dsp/detect.hpp"
#include "yuv_frames.hpp"

namespace mocapi::dsp {
namespace {

static_assert(kClassTableCapacity == kMaxClasses, "one class table entry per detector class");

using namespace testframes;



constexpr PixelFormat kFormats[] = {PixelFormat::kYuyv, PixelFormat::kUyvy, PixelFormat::kNv12,
				    PixelFormat::kNv21, PixelFormat::kI420, PixelFormat::kI422};

// Limited-range BT.601 codes of an RGB colour (test helper, real numbers).
struct Code {
	uint8_t y, u, v;
};
Code yuvOf(int r, int g, int b) {
	const double y = 0.299 * r + 0.587 * g + 0.114 * b;
	auto q = [](double x) { return uint8_t(std::clamp(std::lround(x), 0L, 255L)); };
	return Code{q(16.0 + 219.0 * y / 255.0), q(128.0 + 224.0 * (b - y) / (1.772 * 255.0)),
		    q(128.0 + 224.0 * (r - y) / (1.402 * 255.0))};
}

// Bit planes with a padding word per row, pre-filled with a sentinel.
struct Planes {
	std::vector<std::vector<uint64_t>> store;
	std::vector<BitPlane> planes;
	Planes(int32_t w, int32_t h, int count, uint64_t sentinel = ~uint64_t{0}) {
		const int32_t stride = wordsPerRow(w) + 1;
		store.assign(size_t(count), std::vector<uint64_t>(size_t(stride) * size_t(h), sentinel));
		for (auto &s : store)
			planes.push_back(BitPlane{s.data(), stride, w, h});
	}
	const BitPlane *data() const { return planes.data(); }
	int64_t popcount(int c) const {
		int64_t n = 0;
		const BitPlane &p = planes[size_t(c)];
		for (int32_t r = 0; r < p.height; ++r)
			for (int32_t x = 0; x < p.width; ++x)
				n += p.get(x, r);
		return n;
	}
};

// Words of a row up to wordsPerRow must have no bits past width; the padding word
// of the stride must still hold the sentinel.
int countInvariantViolations(const Planes &pl, int32_t row0, int32_t row1) {
	int bad = 0;
	for (const BitPlane &p : pl.planes)
		for (int32_t r = row0; r < row1; ++r) {
			const int32_t n = wordsPerRow(p.width);
			if (p.width & 63)
				bad += (p.row(r)[n - 1] >> (p.width & 63)) != 0;
			bad += p.row(r)[n] != ~uint64_t{0};
		}
	return bad;
}

const ColourBoxDeg kBoxes[kClassTableCapacity] = {
	{350, 10, 30, 100, 20, 100},   // red, wraps
	{40, 80, 40, 100, 30, 100},    // yellow
	{180, 240, 25, 100, 20, 100},  // light blue
	{0, 360, 0, 15, 10, 100},      // greys (not black)
	{220, 320, 20, 100, 10, 100},  // overlaps light blue
	{300, 345, 20, 100, 30, 100},  // pink
	{90, 150, 50, 100, 0, 100},    // green, any value
	{0, 360, 90, 100, 90, 100},    // very saturated and bright, any hue (overlaps all)
};

ClassTableQ table(int count, YuvRange range = YuvRange::kLimited) {
	ClassTableQ t;
	EXPECT_TRUE(makeClassTable(kBoxes, count, range, &t).ok());
	return t;
}

// Expected class bit of pixel (c, r) straight from the logical planes.
bool expectedBit(const Logical &l, int ys, const ClassTableQ &t, int cls, int32_t c, int32_t r,
		 const BackgroundModel *bg) {
	const uint8_t y = l.Y(c, r), u = l.U(c, r, ys), v = l.V(c, r, ys);
	if (bg != nullptr && !bg->isForeground(c, r, y, u, v))
		return false;
	return inBox(t.box[cls], hsvFromYuv(y, u, v, t.range));
}

TEST(Classify, TableConversionAndValidation) {
	ClassTableQ t;
	ASSERT_TRUE(makeClassTable(kBoxes, 8, YuvRange::kFull, &t).ok());
	EXPECT_EQ(t.count, 8);
	EXPECT_EQ(t.range, YuvRange::kFull);
	EXPECT_EQ(t.box[0].hueLo, 1493);  // round(350 * 1536 / 360) = round(1493.3)
	EXPECT_EQ(t.box[0].hueHi, 43);    // round(10 * 1536 / 360) = round(42.7)
	EXPECT_EQ(t.box[0].satLo, 77);    // round(30 * 2.55) = round(76.5), half up
	EXPECT_EQ(t.box[0].satHi, 255);
	EXPECT_EQ(t.box[3].hueLo, 0);
	EXPECT_EQ(t.box[3].hueHi, kHueSteps - 1);
	EXPECT_EQ(t.box[3].satHi, 38);    // round(15 * 2.55) = round(38.25)
	ColourBoxDeg b{};
	EXPECT_EQ(makeClassTable(&b, 9, YuvRange::kLimited, &t), Status::error(kErrClassCount));
	EXPECT_EQ(t.count, 0);
	EXPECT_EQ(makeClassTable(&b, -1, YuvRange::kLimited, &t), Status::error(kErrClassCount));
	EXPECT_EQ(makeClassTable(nullptr, 1, YuvRange::kLimited, &t), Status::error(kErrClassCount));
	EXPECT_EQ(makeClassTable(&b, 1, YuvRange::kLimited, nullptr), Status::error(kErrMemory));
	EXPECT_TRUE(makeClassTable(nullptr, 0, YuvRange::kLimited, &t).ok());
	b = ColourBoxDeg{-1, 10, 0, 100, 0, 100};
	EXPECT_EQ(makeClassTable(&b, 1, YuvRange::kLimited, &t), Status::error(kErrHue));
	b = ColourBoxDeg{0, 361, 0, 100, 0, 100};
	EXPECT_EQ(makeClassTable(&b, 1, YuvRange::kLimited, &t), Status::error(kErrHue));
	b = ColourBoxDeg{0, 10, 60, 50, 0, 100};
	EXPECT_EQ(makeClassTable(&b, 1, YuvRange::kLimited, &t), Status::error(kErrSaturation));
	b = ColourBoxDeg{0, 10, 0, 101, 0, 100};
	EXPECT_EQ(makeClassTable(&b, 1, YuvRange::kLimited, &t), Status::error(kErrSaturation));
	b = ColourBoxDeg{0, 10, 0, 100, -5, 100};
	EXPECT_EQ(makeClassTable(&b, 1, YuvRange::kLimited, &t), Status::error(kErrValue));
	EXPECT_EQ(t.count, 0);  // a failed conversion leaves an empty table
}

TEST(Classify, MasksAgreeWithDirectBoxTest) {
	const ClassTableQ t = table(8);
	int bad = 0;
	for (int c = 0; c < 8; ++c) {
		const HsvBoxQ &b = t.box[c];
		for (int h = 0; h < kHueSteps; ++h) {
			const bool in = b.hueLo <= b.hueHi ? (h >= b.hueLo && h <= b.hueHi) : (h >= b.hueLo || h <= b.hueHi);
			bad += ((t.hueMask[h] >> c) & 1) != in;
		}
		for (int s = 0; s < 256; ++s) {
			bad += ((t.satMask[s] >> c) & 1) != (s >= b.satLo && s <= b.satHi);
			bad += ((t.valMask[s] >> c) & 1) != (s >= b.valLo && s <= b.valHi);
		}
	}
	// And the combined lookup against inBox on a random sample of HSV triples.
	std::mt19937 rng(42);
	for (int i = 0; i < 200000; ++i) {
		const Hsv p{uint16_t(rng() % kHueSteps), uint8_t(rng()), uint8_t(rng())};
		uint8_t direct = 0;
		for (int c = 0; c < 8; ++c)
			direct = uint8_t(direct | (inBox(t.box[c], p) << c));
		bad += classBits(t, p) != direct;
	}
	EXPECT_EQ(bad, 0);
	// Fewer classes: no mask bits at or above count.
	const ClassTableQ t3 = table(3);
	int high = 0;
	for (int h = 0; h < kHueSteps; ++h)
		high |= t3.hueMask[h];
	for (int s = 0; s < 256; ++s)
		high |= t3.satMask[s] | t3.valMask[s];
	EXPECT_EQ(high & ~0x7, 0);
}

// The chroma maps of the three tables the random-frame test uses, built once.
struct Maps {
	std::unique_ptr<ChromaClassMap> three, eight, full;
};
const Maps &testMaps() {
	static const Maps m = [] {
		Maps r{std::make_unique<ChromaClassMap>(), std::make_unique<ChromaClassMap>(),
		       std::make_unique<ChromaClassMap>()};
		EXPECT_TRUE(buildChromaClassMap(table(3), r.three.get()).ok());
		EXPECT_TRUE(buildChromaClassMap(table(8), r.eight.get()).ok());
		EXPECT_TRUE(buildChromaClassMap(table(8, YuvRange::kFull), r.full.get()).ok());
		return r;
	}();
	return m;
}

// The classification kernels this build has and this CPU runs.
std::vector<SimdLevel> runnableLevels() {
	std::vector<SimdLevel> l{SimdLevel::kPortable};
#if defined(__x86_64__)
	if (simdLevelBuilt(SimdLevel::kSse41) && __builtin_cpu_supports("sse4.1"))
		l.push_back(SimdLevel::kSse41);
	if (simdLevelBuilt(SimdLevel::kAvx2) && __builtin_cpu_supports("avx2"))
		l.push_back(SimdLevel::kAvx2);
#endif
	if (simdLevelBuilt(SimdLevel::kNeon))
		l.push_back(SimdLevel::kNeon);
	return l;
}

// Grey walls with sensor noise (the vector kernels' skip path), small saturated discs,
// every layout, odd widths, padded and negative strides, with and without background:
// every kernel level gives the reference's bits.
TEST(Classify, FastLevelsBitExactOnGreyScenes) {
	const Maps &maps = testMaps();
	const ClassTableQ t = table(3);
	std::mt19937 rng(31);
	std::uniform_int_distribution<int> noise(-5, 5);
	int64_t setBits = 0;
	for (PixelFormat f : kFormats) {
		const bool v420 = is420(f);
		for (int32_t w : {1, 17, 63, 65, 130, 257, 641}) {
			const int32_t h = 7;
			Logical l = makeLogical(w, h, v420);
			for (auto &x : l.y)
				x = uint8_t(110 + noise(rng));
			for (auto &x : l.u)
				x = uint8_t(128 + noise(rng));
			for (auto &x : l.v)
				x = uint8_t(128 + noise(rng));
			// A few chroma samples of each class's colour (and random ones) along the rows.
			const Code cols[4] = {yuvOf(255, 40, 30), yuvOf(240, 220, 40), yuvOf(60, 140, 255),
					      {uint8_t(rng()), uint8_t(rng()), uint8_t(rng())}};
			for (int k = 0; k < 3 * w / 8 + 1; ++k) {
				const size_t i = size_t(rng()) % l.u.size();
				const Code &c = cols[rng() % 4];
				l.u[i] = c.u;
				l.v[i] = c.v;
				const size_t yi = size_t(rng()) % l.y.size();
				l.y[yi] = c.y;
			}
			for (int variant = 0; variant < 4; ++variant) {
				const int32_t pad = (variant & 1) ? 5 : 0;
				const bool flip = variant & 2;
				const Frame base = pack(l, f, pad, rng);
				const Frame fr = flip ? flipRows(base) : base;
				std::vector<uint64_t> mem(backgroundBytes(w, h) / 8 + 1);
				BackgroundModel bg;
				Logical lb = l;
				for (size_t i = 0; i < lb.y.size(); i += 2)
					lb.y[i] = uint8_t(lb.y[i] ^ 0x80);
				Frame bf = pack(lb, f, pad, rng);
				ASSERT_TRUE(bg.init(BackgroundConfig{.width = w, .height = h}, reinterpret_cast<uint8_t *>(mem.data()), mem.size() * 8).ok());
				ASSERT_TRUE(bg.accumulate(flip ? flipRows(bf).view : bf.view).ok());
				ASSERT_TRUE(bg.finish().ok());
				for (const BackgroundModel *bgp : {static_cast<const BackgroundModel *>(nullptr),
								      static_cast<const BackgroundModel *>(&bg)}) {
					Planes ref(w, h, 3);
					classifyRowsReference(fr.view, bgp, t, ref.data(), 0, h);
					for (int c = 0; c < 3; ++c)
						setBits += ref.popcount(c);
					for (SimdLevel level : runnableLevels()) {
						Planes got(w, h, 3);
						classifyRowsFast(fr.view, bgp, t, *maps.three, got.data(), 0, h, level);
						ASSERT_EQ(got.store, ref.store) << "format " << int(f) << " w " << w << " variant "
										<< variant << " level " << int(level);
					}
				}
			}
		}
	}
	EXPECT_GT(setBits, 500);
}


// Every (y, u, v): the map's entry, read the way the kernel reads it, gives exactly
// classBits(hsvFromYuv); the candidate bits and coarse cells agree with the entries.
TEST(Classify, ChromaMapIsExactOverAllYuv) {
	const Maps &maps = testMaps();
	const struct {
		const ChromaClassMap *map;
		ClassTableQ t;
	} cases[] = {{maps.three.get(), table(3)}, {maps.eight.get(), table(8)},
		     {maps.full.get(), table(8, YuvRange::kFull)}};
	for (const auto &cs : cases) {
		const ChromaClassMap &m = *cs.map;
		int64_t wrong = 0, candidates = 0, exact = 0, coarseWrong = 0, fineWrong = 0;
		uint8_t fine[128] = {};  // the 8 x 8 cells, from the candidate bits
		for (uint32_t k = 0; k < 65536; ++k) {
			const uint8_t u = uint8_t(k >> 8), v = uint8_t(k & 255);
			const ChromaClass e = m.entry[k];
			const bool cand = (m.candidate[k >> 6] >> (k & 63)) & 1u;
			wrong += cand != (e.bits != 0);
			coarseWrong += cand && !((m.coarse[v >> 4] >> (u >> 4)) & 1u);
			if (cand)
				fine[(v >> 3) * 4 + (u >> 6)] = uint8_t(fine[(v >> 3) * 4 + (u >> 6)] | (1u << ((u >> 3) & 7)));
			candidates += cand;
			exact += e.exact;
			for (int y = 0; y < 256; ++y) {
				const uint8_t want = classBits(cs.t, hsvFromYuv(uint8_t(y), u, v, cs.t.range));
				uint8_t got = 0;
				if (cand && y >= e.yLo && y <= e.yHi)
					got = e.exact ? want : e.bits;
				wrong += got != want;
			}
		}
		EXPECT_EQ(wrong, 0);
		EXPECT_EQ(coarseWrong, 0);
		for (int i = 0; i < 128; ++i)
			fineWrong += fine[i] != m.fine[i];
		EXPECT_EQ(fineWrong, 0);
		// The free box holds no candidate and contains grey (the 8-class table has a grey
		// class, so no box).
		EXPECT_EQ(m.hasFreeBox, m.count == 3);
		if (!m.hasFreeBox)
			continue;
		EXPECT_TRUE(m.freeULo <= 128 && 128 <= m.freeUHi && m.freeVLo <= 128 && 128 <= m.freeVHi);
		int64_t inBoxCandidates = 0;
		for (int u = m.freeULo; u <= m.freeUHi; ++u)
			for (int v = m.freeVLo; v <= m.freeVHi; ++v)
				inBoxCandidates += m.entry[uint32_t(u) << 8 | uint32_t(v)].bits != 0;
		EXPECT_EQ(inBoxCandidates, 0);
		EXPECT_GT(candidates, 1000);
		EXPECT_LT(exact, candidates);
		// Every coarse cell marked holds a candidate (the prefilter is not all ones).
		for (int cv = 0; cv < 16; ++cv)
			for (int cu = 0; cu < 16; ++cu) {
				if (!((m.coarse[cv] >> cu) & 1u))
					continue;
				bool any = false;
				for (int du = 0; du < 16 && !any; ++du)
					for (int dv = 0; dv < 16 && !any; ++dv)
						any = m.entry[uint32_t(cu * 16 + du) << 8 | uint32_t(cv * 16 + dv)].bits != 0;
				EXPECT_TRUE(any) << cu << "," << cv;
			}
	}
	const ClassTableQ t3 = table(3);
	EXPECT_TRUE(chromaMapMatches(t3, *maps.three));
	EXPECT_FALSE(chromaMapMatches(t3, *maps.eight));
	EXPECT_FALSE(chromaMapMatches(table(8), *maps.full));
	ColourBoxDeg nudged[3] = {kBoxes[0], kBoxes[1], kBoxes[2]};
	nudged[1].satLoPct += 1;
	ClassTableQ tn;
	ASSERT_TRUE(makeClassTable(nudged, 3, YuvRange::kLimited, &tn).ok());
	EXPECT_FALSE(chromaMapMatches(tn, *maps.three));
}

TEST(Classify, FastBitExactWithReferenceOnRandomFrames) {
	const Maps &maps = testMaps();
	std::mt19937 rng(2024);
	int64_t setBits = 0, cases = 0, markerPixels = 0;
	for (PixelFormat f : kFormats) {
		const bool v420 = is420(f);
		const int ys = v420 ? 1 : 0;
		for (int32_t w : {1, 2, 3, 63, 64, 65, 127, 128, 641}) {
			for (int32_t h : {1, 2, 3, 6}) {
				if (w == 641 && h != 3)
					continue;
				for (int variant = 0; variant < 4; ++variant) {
					const int32_t pad = (variant & 1) ? 7 : 0;
					const bool flip = variant & 2;
					const int count = (variant == 1) ? 3 : 8;
					const ClassTableQ t = table(count, variant == 3 ? YuvRange::kFull : YuvRange::kLimited);
					const Logical l = randomLogical(w, h, v420, rng);
					const Frame base = pack(l, f, pad, rng);
					const Frame fr = flip ? flipRows(base) : base;
					// flipRows stores the rows bottom-up and walks them with negative strides,
					// so the view still shows the logical frame the right way up.
					for (int useBg = 0; useBg < 3; ++useBg) {
						// Background: the frame itself with a third of the pixels' luma pushed far
						// away (1), so roughly that many are kept; or (2) pushed by 30 codes with the
						// classes as marker colours, so the marker-coloured pixels (full luma
						// weight) keep what the others (a quarter) drop.
						std::vector<uint64_t> mem(backgroundBytes(w, h) / 8);
						BackgroundModel bg;
						if (useBg) {
							Logical lb = l;
							for (int32_t r = 0; r < h; ++r)
								for (int32_t c = 0; c < w; ++c)
									if ((c + r) % 3 == 0) {
										uint8_t &y = lb.y[size_t(r * w + c)];
										y = useBg == 1 ? uint8_t(y ^ 0xC0) : uint8_t(y < 128 ? y + 30 : y - 30);
									}
							Frame bf = pack(lb, f, pad, rng);
							ASSERT_TRUE(bg.init(BackgroundConfig{.width = w, .height = h}, reinterpret_cast<uint8_t *>(mem.data()), mem.size() * 8).ok());
							if (useBg == 2)
								bg.setMarkerColours(&t);
							ASSERT_TRUE(bg.accumulate(flip ? flipRows(bf).view : bf.view).ok());
							ASSERT_TRUE(bg.finish().ok());
							for (int32_t r = 0; useBg == 2 && r < h; ++r)
								for (int32_t c = 0; c < w; ++c)
									markerPixels += (bg.tolRow(r)[c] & kBackgroundMarkerBit) != 0;
						}
						const BackgroundModel *bgp = useBg ? &bg : nullptr;
						Planes fast(w, h, count), ref(w, h, count);
						classifyRows(fr.view, bgp, t, fast.data(), 0, h);
						classifyRowsReference(fr.view, bgp, t, ref.data(), 0, h);
						ASSERT_EQ(fast.store, ref.store) << "format " << int(f) << " w " << w << " h " << h
										 << " variant " << variant << " bg " << useBg;
						const ChromaClassMap &map = variant == 1 ? *maps.three : variant == 3 ? *maps.full : *maps.eight;
						ASSERT_TRUE(chromaMapMatches(t, map));
						for (SimdLevel level : runnableLevels()) {
							Planes viaMap(w, h, count);
							classifyRowsFast(fr.view, bgp, t, map, viaMap.data(), 0, h, level);
							ASSERT_EQ(viaMap.store, ref.store) << "map: format " << int(f) << " w " << w << " h " << h
											   << " variant " << variant << " bg " << useBg
											   << " level " << int(level);
						}
						EXPECT_EQ(countInvariantViolations(fast, 0, h), 0);
						int wrong = 0;
						for (int c = 0; c < count; ++c)
							for (int32_t r = 0; r < h; ++r)
								for (int32_t x = 0; x < w; ++x) {
									const bool want = expectedBit(l, ys, t, c, x, r, nullptr) &&
											  (bgp == nullptr ||
											   bgp->isForeground(x, r, l.Y(x, r), l.U(x, r, ys),
													     l.V(x, r, ys), &fr.view));
									wrong += fast.planes[size_t(c)].get(x, r) != want;
								}
						EXPECT_EQ(wrong, 0) << "format " << int(f) << " w " << w << " h " << h;
						for (int c = 0; c < count; ++c)
							setBits += fast.popcount(c);
						++cases;
					}
				}
			}
		}
	}
	EXPECT_GT(cases, 1000);
	EXPECT_GT(setBits, 50000);  // the classes really fire on random colours
	EXPECT_GT(markerPixels, 5000);  // the marker-coloured test really runs
}

TEST(Classify, RowBandsComposeAndLeaveOtherRowsAlone) {
	std::mt19937 rng(77);
	const int32_t w = 97, h = 13;
	const ClassTableQ t = table(8);
	for (PixelFormat f : kFormats) {
		const Logical l = randomLogical(w, h, is420(f), rng);
		const Frame fr = pack(l, f, 3, rng);
		Planes whole(w, h, 8), bands(w, h, 8), part(w, h, 8, 0x5555555555555555ull);
		classifyRows(fr.view, nullptr, t, whole.data(), 0, h);
		classifyRows(fr.view, nullptr, t, bands.data(), -5, 2);
		classifyRows(fr.view, nullptr, t, bands.data(), 2, 3);
		classifyRows(fr.view, nullptr, t, bands.data(), 3, 8);
		classifyRows(fr.view, nullptr, t, bands.data(), 8, 100);
		EXPECT_EQ(whole.store, bands.store);
		// A middle band writes exactly its rows.
		classifyRows(fr.view, nullptr, t, part.data(), 4, 9);
		int bad = 0;
		for (int c = 0; c < 8; ++c)
			for (int32_t r = 0; r < h; ++r)
				for (int32_t i = 0; i < part.planes[0].strideWords; ++i) {
					const uint64_t got = part.planes[size_t(c)].row(r)[i];
					const bool written = r >= 4 && r < 9 && i < wordsPerRow(w);
					bad += written ? got != whole.planes[size_t(c)].row(r)[i] : got != 0x5555555555555555ull;
				}
		EXPECT_EQ(bad, 0) << int(f);
		// Empty and reversed ranges write nothing.
		Planes none(w, h, 8);
		classifyRows(fr.view, nullptr, t, none.data(), 5, 5);
		classifyRows(fr.view, nullptr, t, none.data(), 9, 4);
		classifyRows(fr.view, nullptr, t, none.data(), h, h + 3);
		EXPECT_EQ(none.store, Planes(w, h, 8).store);
	}
}

// Every pixel one colour: exactly the classes containing that colour are full.
TEST(Classify, UniformFramesFillExactlyTheirClasses) {
	std::mt19937 rng(8);
	const ClassTableQ t = table(8);
	struct Case {
		int r, g, b;
		uint8_t classes;  // expected bit c = class c full
	};
	const Case cases[] = {
		{255, 0, 0, 0x81},      // red (wrap class) and "very saturated"
		{230, 230, 0, 0x82},    // yellow, S 100 %, V 90 %
		{100, 200, 255, 0x04},  // light blue (hue 203, S 61 %)
		{128, 128, 128, 0x08},  // grey
		{255, 80, 200, 0x30},   // pink (hue 319): pink and the 220..320 class overlap
		{60, 80, 255, 0x14},    // blue (hue 234): light blue and 220..320 overlap
	};
	for (const Case &cs : cases) {
		const Code code = yuvOf(cs.r, cs.g, cs.b);
		const Hsv hsv = hsvFromYuv(code.y, code.u, code.v);
		uint8_t want = 0;
		for (int c = 0; c < 8; ++c)
			want = uint8_t(want | (inBox(t.box[c], hsv) << c));
		EXPECT_EQ(want, cs.classes) << cs.r << "," << cs.g << "," << cs.b << " h " << hsv.h << " s "
						    << int(hsv.s) << " v " << int(hsv.v);
		for (PixelFormat f : kFormats) {
			const int32_t w = 65, h = 5;
			const Frame fr = pack(uniform(w, h, is420(f), code.y, code.u, code.v), f, 1, rng);
			Planes pl(w, h, 8);
			classifyRows(fr.view, nullptr, t, pl.data(), 0, h);
			for (int c = 0; c < 8; ++c)
				EXPECT_EQ(pl.popcount(c), ((want >> c) & 1) ? w * h : 0) << "class " << c;
			EXPECT_EQ(countInvariantViolations(pl, 0, h), 0);
		}
	}
}

TEST(Classify, BlackFrameSetsNothing) {
	std::mt19937 rng(1);
	const ClassTableQ t = table(6);  // every class needs V >= 10 %
	for (PixelFormat f : kFormats) {
		const int32_t w = 641, h = 3;
		const Frame fr = pack(uniform(w, h, is420(f), 16, 128, 128), f, 0, rng);
		Planes pl(w, h, 6);
		classifyRows(fr.view, nullptr, t, pl.data(), 0, h);
		for (int c = 0; c < 6; ++c)
			EXPECT_EQ(pl.popcount(c), 0);
		EXPECT_EQ(countInvariantViolations(pl, 0, h), 0);
	}
}

TEST(Classify, HueWrapsThroughRed) {
	const ColourBoxDeg wrap{350, 10, 30, 100, 20, 100};
	ClassTableQ t;
	ASSERT_TRUE(makeClassTable(&wrap, 1, YuvRange::kFull, &t).ok());
	// Full-range hues by construction from RGB: 355 deg (255, 0, 21), 5 deg (255, 21, 0),
	// 0 deg (255, 0, 0), 20 deg (255, 85, 0) and 340 deg (255, 0, 85).
	auto hueIn = [&](int r, int g, int b) {
		const Hsv p = hsvFromRgb(r, g, b);
		return inBox(t.box[0], p) && classBits(t, p) == 1;
	};
	EXPECT_TRUE(hueIn(255, 0, 21));
	EXPECT_TRUE(hueIn(255, 21, 0));
	EXPECT_TRUE(hueIn(255, 0, 0));
	EXPECT_FALSE(hueIn(255, 85, 0));
	EXPECT_FALSE(hueIn(255, 0, 85));
	// Through the kernel: a frame of reds, oranges and purples column by column.
	std::mt19937 rng(3);
	const int32_t w = 130, h = 2;
	Logical l = makeLogical(w, h, false);
	int inside = 0;
	for (int32_t c = 0; c < w; ++c) {
		const int k = c / 2;  // one colour per chroma pair; 65 hues across -32 .. +32 deg
		const int deg = (k - 32 + 360) % 360;
		// Full-range YUV of a fully saturated colour of this hue (R = 255 or B/G ramp).
		const double hd = deg < 180 ? deg : deg - 360.0;  // -180 .. 180
		const double r = 255, g = hd > 0 ? 255 * hd / 60 : 0, b = hd < 0 ? -255 * hd / 60 : 0;
		const double y = 0.299 * r + 0.587 * g + 0.114 * b;
		for (int32_t rr = 0; rr < h; ++rr)
			l.y[size_t(rr * w + c)] = uint8_t(std::lround(y));
		l.u[size_t(k)] = l.u[size_t(w / 2 + k)] = uint8_t(std::clamp(std::lround(128 + (b - y) / 1.772), 0L, 255L));
		l.v[size_t(k)] = l.v[size_t(w / 2 + k)] = uint8_t(std::clamp(std::lround(128 + (r - y) / 1.402), 0L, 255L));
		inside += std::abs(k - 32) <= 9;  // 351..9 deg surely inside (hue error < 1 deg)
	}
	const Frame fr = pack(l, PixelFormat::kI422, 0, rng);
	Planes pl(w, h, 1);
	classifyRows(fr.view, nullptr, t, pl.data(), 0, h);
	int gotInside = 0, gotOutside = 0;
	for (int32_t c = 0; c < w; ++c) {
		const int k = c / 2;
		if (std::abs(k - 32) <= 9)
			gotInside += pl.planes[0].get(c, 1);
		if (std::abs(k - 32) >= 11)
			gotOutside += pl.planes[0].get(c, 1);
	}
	EXPECT_EQ(inside, 2 * 19);
	EXPECT_EQ(gotInside, inside);
	EXPECT_EQ(gotOutside, 0);
}

TEST(Classify, BackgroundDropKeepsOnlyTheNewMarker) {
	std::mt19937 rng(11);
	const int32_t w = 80, h = 20;
	const ClassTableQ t = table(8);
	for (PixelFormat f : kFormats) {
		const bool v420 = is420(f);
		// A colourful static scene (which would light up classes) ... grey where the
		// glove will be, so that no glove pixel can happen to match the background.
		const int ys = v420 ? 1 : 0;
		Logical scene = randomLogical(w, h, v420, rng);
		for (int32_t r = 6; r < 14; ++r)
			for (int32_t c = 20; c < 40; ++c) {
				scene.u[size_t((r >> ys) * scene.cw + (c >> 1))] = 128;
				scene.v[size_t((r >> ys) * scene.cw + (c >> 1))] = 128;
			}
		std::vector<uint64_t> mem(backgroundBytes(w, h) / 8);
		BackgroundModel bg;
		ASSERT_TRUE(bg.init(BackgroundConfig{.width = w, .height = h}, reinterpret_cast<uint8_t *>(mem.data()), mem.size() * 8).ok());
		ASSERT_TRUE(bg.accumulate(pack(scene, f, 4, rng).view).ok());
		ASSERT_TRUE(bg.finish().ok());
		// ... then a yellow glove over columns 20..39, rows 6..13 (even-aligned for 4:2:0).
		Logical now = scene;
		const Code yellow = yuvOf(230, 230, 0);
		for (int32_t r = 6; r < 14; ++r)
			for (int32_t c = 20; c < 40; ++c) {
				now.y[size_t(r * w + c)] = yellow.y;
				now.u[size_t((r >> ys) * now.cw + (c >> 1))] = yellow.u;
				now.v[size_t((r >> ys) * now.cw + (c >> 1))] = yellow.v;
			}
		const Frame fr = pack(now, f, 4, rng);
		Planes with(w, h, 8), without(w, h, 8), ref(w, h, 8);
		classifyRows(fr.view, &bg, t, with.data(), 0, h);
		classifyRowsReference(fr.view, &bg, t, ref.data(), 0, h);
		classifyRows(fr.view, nullptr, t, without.data(), 0, h);
		EXPECT_EQ(with.store, ref.store);
		EXPECT_EQ(with.popcount(1), 20 * 8) << int(f);  // the glove, exactly
		int64_t others = 0, sceneHits = 0;
		for (int c = 0; c < 8; ++c) {
			sceneHits += without.popcount(c);
			if (c != 1 && c != 7)
				others += with.popcount(c);
		}
		EXPECT_EQ(others, 0);
		EXPECT_GT(sceneHits, 20 * 8 + 200);  // without the model the scene fires too
		// An unfinished model or one of another size drops nothing.
		BackgroundModel fresh;
		std::vector<uint64_t> mem2(backgroundBytes(w, h + 1) / 8);
		ASSERT_TRUE(fresh.init(BackgroundConfig{.width = w, .height = h}, reinterpret_cast<uint8_t *>(mem2.data()), mem2.size() * 8).ok());
		Planes un(w, h, 8);
		classifyRows(fr.view, &fresh, t, un.data(), 0, h);
		EXPECT_EQ(un.store, without.store);
		ASSERT_TRUE(fresh.init(BackgroundConfig{.width = w, .height = h + 1}, reinterpret_cast<uint8_t *>(mem2.data()), mem2.size() * 8).ok());
		Planes other(w, h, 8);
		classifyRows(fr.view, &fresh, t, other.data(), 0, h);
		EXPECT_EQ(other.store, without.store);
	}
}

TEST(Classify, ChromaRejectMapIsExactAndChangesNothing) {
	std::mt19937 rng(31337);
	for (int count : {3, 8}) {
		ClassTableQ t = table(count);
		ClassTableQ tr = t;
		ASSERT_TRUE(buildChromaReject(&tr).ok());
		ASSERT_TRUE(tr.hasChromaReject);
		EXPECT_FALSE(buildChromaReject(nullptr).ok());
		// Exact both ways on a sample of chroma pairs: rejected iff no luma gives a class.
		int wrong = 0, rejected = 0, sampled = 0;
		for (uint32_t k = 0; k < 65536; k += 37) {
			uint32_t any = 0;
			for (int y = 0; y < 256; ++y)
				any |= classBits(t, hsvFromYuv(uint8_t(y), uint8_t(k >> 8), uint8_t(k & 255), t.range));
			const bool bit = (tr.rejectUv[k >> 6] >> (k & 63)) & 1u;
			wrong += bit != (any == 0);
			rejected += bit;
			++sampled;
		}
		EXPECT_EQ(wrong, 0);
		EXPECT_LT(rejected, sampled);
		// (The 8-class table has an any-hue grey class, so nothing is rejectable there.)
		if (count == 3) {
			EXPECT_GT(rejected, sampled / 4);
		}
		// The kernel gives the same planes with and without the map, with and without
		// background, in every format.
		for (PixelFormat f : kFormats) {
			for (int32_t w : {1, 65, 641}) {
				const int32_t h = 4;
				const Logical l = randomLogical(w, h, is420(f), rng);
				const Frame fr = pack(l, f, 3, rng);
				std::vector<uint64_t> mem(backgroundBytes(w, h) / 8);
				BackgroundModel bg;
				ASSERT_TRUE(bg.init(BackgroundConfig{.width = w, .height = h}, reinterpret_cast<uint8_t *>(mem.data()), mem.size() * 8).ok());
				Logical lb = l;
				for (size_t i = 0; i < lb.y.size(); i += 2)
					lb.y[i] = uint8_t(lb.y[i] ^ 0xC0);
				ASSERT_TRUE(bg.accumulate(pack(lb, f, 0, rng).view).ok());
				ASSERT_TRUE(bg.finish().ok());
				for (const BackgroundModel *bgp : {static_cast<const BackgroundModel *>(nullptr), static_cast<const BackgroundModel *>(&bg)}) {
					Planes plain(w, h, count), fast(w, h, count), ref(w, h, count);
					classifyRows(fr.view, bgp, t, plain.data(), 0, h);
					classifyRows(fr.view, bgp, tr, fast.data(), 0, h);
					classifyRowsReference(fr.view, bgp, tr, ref.data(), 0, h);
					EXPECT_EQ(fast.store, plain.store) << int(f) << " w " << w;
					EXPECT_EQ(fast.store, ref.store) << int(f) << " w " << w;
				}
			}
		}
	}
	// makeClassTable starts without a map.
	ClassTableQ fresh = table(2);
	EXPECT_FALSE(fresh.hasChromaReject);
}

} // namespace
} // namespace mocapi::dsp
