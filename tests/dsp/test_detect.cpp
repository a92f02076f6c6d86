// Whole frames through Detector::detect: synthetic antialiased marker discs on a
// noisy textured background. Checks (1) DetectResult equals the chain of slow
// reference stages (classifyRowsReference -> openCloseReference -> flood fill)
// exactly, for several formats and strides, with and without background drop;
// (2) centroids of fully visible discs are within 0.1 px of the true centres.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "marker_table.hpp"
#include "plane_reference.hpp"
#include "support/colour.hpp"
#include "support/report.hpp"

using namespace mocapi::dsp;
using testframes::markerTable;
using mocapi::dsp::plane_ref::Comp;
using mocapi::dsp::plane_ref::floodFill;

namespace {

// ---- synthetic scene (real-number model, test side only) ----

struct Rgb {
	double r, g, b;
};

// BT.601 limited range, real-number reference (tests/support).
void rgbToYuv(const Rgb &c, double *y, double *u, double *v)
{
	mocapi::test::bt601Yuv(c.r, c.g, c.b, y, u, v);
}

struct Disc {
	double cx, cy, r;
	int cls;
};

const Rgb kMarker[3] = {
	{90, 190, 255},   // light blue (shoulders)
	{255, 90, 190},   // pink (elbows)
	{255, 225, 40},   // yellow (hands)
};

// Full-resolution YUV (real-number) of a scene, before subsampling.
struct Scene {
	int32_t w, h;
	std::vector<double> y, u, v;
};

// Fraction of pixel (px, py) covered by the disc, 8x8 supersampling.
double coverage(const Disc &d, int32_t px, int32_t py)
{
	const double dx = std::abs(px - d.cx), dy = std::abs(py - d.cy);
	if (dx > d.r + 1 || dy > d.r + 1)
		return 0.0;
	const double inner = d.r - 0.71;
	if (dx * dx + dy * dy < inner * inner)
		return 1.0;
	int in = 0;
	for (int sy = 0; sy < 8; sy++)
		for (int sx = 0; sx < 8; sx++) {
			const double x = px - 0.5 + (sx + 0.5) / 8.0 - d.cx;
			const double y = py - 0.5 + (sy + 0.5) / 8.0 - d.cy;
			in += x * x + y * y <= d.r * d.r;
		}
	return in / 64.0;
}

Scene makeScene(int32_t w, int32_t h, const std::vector<Disc> &discs, uint32_t noiseSeed,
		bool stripes = true)
{
	Scene s{w, h, {}, {}, {}};
	const size_t n = size_t(w) * size_t(h);
	s.y.resize(n);
	s.u.resize(n);
	s.v.resize(n);
	std::mt19937 rng(noiseSeed);
	std::uniform_real_distribution<double> noise(-3.0, 3.0);
	for (int32_t py = 0; py < h; py++) {
		for (int32_t px = 0; px < w; px++) {
			// Background: greyish wall with a gentle gradient and a warm stripe pattern.
			const Rgb bg{110.0 + 30.0 * px / w, 115.0 + 20.0 * py / h,
				     105.0 + (stripes ? 10.0 * ((px / 40 + py / 30) % 2) : 0.0)};
			double by, bu, bv;
			rgbToYuv(bg, &by, &bu, &bv);
			double yy = by, uu = bu, vv = bv;
			for (const Disc &d : discs) {
				const double a = coverage(d, px, py);
				if (a <= 0.0)
					continue;
				double my, mu, mv;
				rgbToYuv(kMarker[d.cls], &my, &mu, &mv);
				yy = a * my + (1 - a) * yy;
				uu = a * mu + (1 - a) * uu;
				vv = a * mv + (1 - a) * vv;
			}
			const size_t i = size_t(py) * size_t(w) + size_t(px);
			s.y[i] = yy + noise(rng);
			s.u[i] = uu + noise(rng) * 0.5;
			s.v[i] = vv + noise(rng) * 0.5;
		}
	}
	return s;
}

uint8_t q8(double x) { return uint8_t(std::clamp(std::lround(x), 0L, 255L)); }

// A frame in one pixel format with padded (or negative) strides.
struct Frame {
	PixelFormat fmt;
	std::vector<uint8_t> b0, b1, b2;
	ImageView view;
};

Frame makeFrame(const Scene &s, PixelFormat fmt, int32_t pad, bool bottomUp)
{
	Frame f;
	f.fmt = fmt;
	const int32_t w = s.w, h = s.h, cw = (w + 1) / 2;
	const bool sub420 = fmt == PixelFormat::kI420 || fmt == PixelFormat::kNv12 ||
			    fmt == PixelFormat::kNv21;
	const int32_t ch = sub420 ? (h + 1) / 2 : h;
	// Mean chroma over the pixels a chroma sample covers.
	auto chroma = [&](const std::vector<double> &pl, int32_t c, int32_t r) {
		double sum = 0;
		int cnt = 0;
		const int32_t rows = sub420 ? 2 : 1;
		for (int32_t dy = 0; dy < rows; dy++)
			for (int32_t dx = 0; dx < 2; dx++) {
				const int32_t x = 2 * c + dx, y = rows * r + dy;
				if (x < w && y < h) {
					sum += pl[size_t(y) * size_t(w) + size_t(x)];
					cnt++;
				}
			}
		return q8(sum / cnt);
	};
	auto yAt = [&](int32_t x, int32_t y) { return q8(s.y[size_t(y) * size_t(w) + size_t(x)]); };
	// Row r of a plane with `rows` rows lives at memory row (bottomUp ? rows-1-r : r).
	auto memRow = [&](int32_t r, int32_t rows) { return bottomUp ? rows - 1 - r : r; };
	auto base = [&](std::vector<uint8_t> &buf, int32_t stride, int32_t rows) -> const uint8_t * {
		return bottomUp ? buf.data() + size_t(stride) * size_t(rows - 1) : buf.data();
	};
	if (fmt == PixelFormat::kYuyv || fmt == PixelFormat::kUyvy) {
		const int32_t stride = 4 * cw + pad;
		f.b0.assign(size_t(stride) * size_t(h), 0xEE);
		const int ky = fmt == PixelFormat::kYuyv ? 0 : 1, kc = 1 - ky;
		for (int32_t y = 0; y < h; y++) {
			uint8_t *row = f.b0.data() + size_t(memRow(y, h)) * size_t(stride);
			for (int32_t c = 0; c < cw; c++) {
				row[4 * c + ky] = yAt(2 * c, y);
				row[4 * c + ky + 2] = 2 * c + 1 < w ? yAt(2 * c + 1, y) : 0;
				row[4 * c + kc] = chroma(s.u, c, y);
				row[4 * c + kc + 2] = chroma(s.v, c, y);
			}
		}
		const int32_t sv = bottomUp ? -stride : stride;
		f.view = ImageView::packed(fmt, base(f.b0, stride, h), sv, w, h);
		return f;
	}
	const int32_t strideY = w + pad;
	f.b0.assign(size_t(strideY) * size_t(h), 0xEE);
	for (int32_t y = 0; y < h; y++)
		for (int32_t x = 0; x < w; x++)
			f.b0[size_t(memRow(y, h)) * size_t(strideY) + size_t(x)] = yAt(x, y);
	const int32_t sy = bottomUp ? -strideY : strideY;
	if (fmt == PixelFormat::kNv12 || fmt == PixelFormat::kNv21) {
		const int32_t strideC = 2 * cw + pad;
		f.b1.assign(size_t(strideC) * size_t(ch), 0xEE);
		const int ku = fmt == PixelFormat::kNv12 ? 0 : 1;
		for (int32_t r = 0; r < ch; r++)
			for (int32_t c = 0; c < cw; c++) {
				uint8_t *p = f.b1.data() + size_t(memRow(r, ch)) * size_t(strideC) + 2 * size_t(c);
				p[ku] = chroma(s.u, c, r);
				p[1 - ku] = chroma(s.v, c, r);
			}
		f.view = ImageView::semiPlanar(fmt, base(f.b0, strideY, h), sy, base(f.b1, strideC, ch),
					       bottomUp ? -strideC : strideC, w, h);
		return f;
	}
	const int32_t strideC = cw + pad;
	f.b1.assign(size_t(strideC) * size_t(ch), 0xEE);
	f.b2.assign(size_t(strideC) * size_t(ch), 0xEE);
	for (int32_t r = 0; r < ch; r++)
		for (int32_t c = 0; c < cw; c++) {
			f.b1[size_t(memRow(r, ch)) * size_t(strideC) + size_t(c)] = chroma(s.u, c, r);
			f.b2[size_t(memRow(r, ch)) * size_t(strideC) + size_t(c)] = chroma(s.v, c, r);
		}
	const int32_t sc = bottomUp ? -strideC : strideC;
	f.view = ImageView::planar(fmt, base(f.b0, strideY, h), sy, base(f.b1, strideC, ch), sc,
				   base(f.b2, strideC, ch), sc, w, h);
	return f;
}

// ---- slow reference chain ----

ClassBlobs referenceBlobs(const BitPlane &p, uint32_t minArea)
{
	std::vector<Comp> comps = floodFill(p);
	std::erase_if(comps, [&](const Comp &c) { return c.area < minArea; });
	std::stable_sort(comps.begin(), comps.end(), [](const Comp &a, const Comp &b) {
		if (a.area != b.area)
			return a.area > b.area;
		if (a.y0 != b.y0)
			return a.y0 < b.y0;
		return a.x0 < b.x0;
	});
	ClassBlobs out;
	out.components = uint32_t(comps.size());
	for (size_t k = 0; k < comps.size() && k < 2; k++) {
		const Comp &c = comps[k];
		Blob &b = out.blob[k];
		b.area = c.area;
		b.cxQ16 = int32_t((c.sumX * 131072u + c.area) / (2u * uint64_t(c.area)));
		b.cyQ16 = int32_t((c.sumY * 131072u + c.area) / (2u * uint64_t(c.area)));
		b.x0 = int16_t(c.x0);
		b.y0 = int16_t(c.y0);
		b.x1 = int16_t(c.x1);
		b.y1 = int16_t(c.y1);
		out.count = uint8_t(k + 1);
	}
	return out;
}

struct OwnedPlane {
	std::vector<uint64_t> store;
	BitPlane p;
	OwnedPlane(int32_t w, int32_t h)
	{
		p.width = w;
		p.height = h;
		p.strideWords = wordsPerRow(w) + 1;
		store.assign(size_t(p.strideWords) * size_t(h), 0);
		p.words = store.data();
	}
};

DetectResult referenceChain(const DetectConfig &cfg, const ImageView &frame, const BackgroundModel *bg)
{
	DetectResult r;
	const int32_t n = cfg.table->count;
	std::vector<OwnedPlane> planes;
	for (int32_t c = 0; c < kMaxClasses; c++)
		planes.emplace_back(cfg.width, cfg.height);
	std::vector<BitPlane> views;
	for (auto &p : planes)
		views.push_back(p.p);
	classifyRowsReference(frame, bg, *cfg.table, views.data(), 0, cfg.height);
	OwnedPlane scratch(cfg.width, cfg.height);
	for (int32_t c = 0; c < n; c++) {
		openCloseReference(views[size_t(c)], scratch.p, cfg.openIterations, cfg.closeIterations);
		r.cls[c] = referenceBlobs(views[size_t(c)], cfg.minBlobArea);
	}
	r.numClasses = uint8_t(n);
	return r;
}

::testing::AssertionResult sameResult(const DetectResult &a, const DetectResult &b)
{
	if (a.numClasses != b.numClasses || a.status != b.status)
		return ::testing::AssertionFailure() << "numClasses/errors/warnings " << int(a.numClasses) << "/"
						     << a.status.errors << "/" << a.status.warnings << " vs "
						     << int(b.numClasses) << "/" << b.status.errors << "/"
						     << b.status.warnings;
	for (int c = 0; c < a.numClasses; c++) {
		const ClassBlobs &x = a.cls[c], &y = b.cls[c];
		if (x.count != y.count || x.components != y.components)
			return ::testing::AssertionFailure() << "class " << c << " count " << int(x.count) << "/"
							     << x.components << " vs " << int(y.count) << "/"
							     << y.components;
		for (int k = 0; k < x.count; k++) {
			const Blob &p = x.blob[k], &q = y.blob[k];
			if (p.cxQ16 != q.cxQ16 || p.cyQ16 != q.cyQ16 || p.area != q.area || p.x0 != q.x0 ||
			    p.y0 != q.y0 || p.x1 != q.x1 || p.y1 != q.y1)
				return ::testing::AssertionFailure()
				       << "class " << c << " blob " << k << ": (" << p.cxQ16 << "," << p.cyQ16
				       << ",a" << p.area << ") vs (" << q.cxQ16 << "," << q.cyQ16 << ",a" << q.area << ")";
		}
	}
	return ::testing::AssertionSuccess();
}

// Two discs per class (both arms), different radii, well apart; plus one
// clipped by the left border (class 0 speck-free, not used for accuracy).
std::vector<Disc> makeDiscs(std::mt19937 &rng, int32_t w, int32_t h, bool withClipped)
{
	std::uniform_real_distribution<double> ux(40, w - 40), uy(40, h - 40), frac(0, 1);
	std::vector<Disc> d;
	const double radii[3][2] = {{18, 13}, {15, 11}, {22, 16}};
	for (int cls = 0; cls < 3; cls++)
		for (int k = 0; k < 2; k++) {
			for (int attempt = 0; attempt < 1000; attempt++) {
				Disc c{ux(rng), uy(rng), radii[cls][k] + frac(rng), cls};
				bool ok = true;
				for (const Disc &o : d)
					ok = ok && std::hypot(o.cx - c.cx, o.cy - c.cy) > o.r + c.r + 12;
				if (withClipped)
					ok = ok && std::hypot(c.cx, c.cy - h / 2.0) > c.r + 40;
				if (ok) {
					d.push_back(c);
					break;
				}
			}
		}
	if (withClipped)
		d.push_back({3.3, h / 2.0, 14, 2});  // a third yellow, cut by the left border
	return d;
}

DetectConfig baseConfig(int32_t w, int32_t h, PixelFormat fmt, const ClassTableQ *t, bool bg)
{
	DetectConfig c;
	c.width = w;
	c.height = h;
	c.format = fmt;
	c.table = t;
	c.useBackground = bg;
	c.openIterations = 1;
	c.closeIterations = 1;
	c.minBlobArea = 8;
	return c;
}

struct DetectorBox {
	std::vector<uint8_t> mem;
	Detector d;
	explicit DetectorBox(const DetectConfig &c)
	{
		mem.assign(detectorBytes(c) + 1, 0);
		EXPECT_FALSE(d.init(c, mem.data() + 1, detectorBytes(c) - 1).ok());
		EXPECT_TRUE(d.init(c, mem.data() + 1, detectorBytes(c)).ok());  // odd address on purpose
	}
};

} // namespace

TEST(Detect, SizeFormula)
{
	const ClassTableQ t = markerTable();
	DetectConfig c = baseConfig(640, 480, PixelFormat::kI420, &t, true);
	const size_t tbl = (sizeof(ClassTableQ) + 7) & ~size_t{7};
	const size_t map = (sizeof(ChromaClassMap) + 7) & ~size_t{7};
	// 8 + T + (3 + 1) * 8 * 10 * 480 + (36 * 4096 + 24 * 320 + 8) + 12288 + M + 11 * 640 * 480
	EXPECT_EQ(detectorBytes(c), 8 + tbl + 4 * 38400 + 155144 + 12288 + map + 3379200);
	// Accumulators outside (supplied only while learning): the model's 3 bytes a pixel.
	c.backgroundLearnInside = false;
	EXPECT_EQ(detectorBytes(c), 8 + tbl + 4 * 38400 + 155144 + 12288 + map + 921600);
	c.backgroundLearnInside = true;
	c.useBackground = false;
	EXPECT_EQ(detectorBytes(c), 8 + tbl + 4 * 38400 + 155144 + 12288 + map);
	// A shared map is not carved from the detector's memory.
	const auto shared = std::make_unique<ChromaClassMap>();
	ASSERT_TRUE(buildChromaClassMap(t, shared.get()).ok());
	c.chromaMap = shared.get();
	EXPECT_EQ(detectorBytes(c), 8 + tbl + 4 * 38400 + 155144 + 12288);
	c.chromaMap = nullptr;
	c.width = 0;
	EXPECT_EQ(detectorBytes(c), 0u);
	c.width = 640;
	c.table = nullptr;
	EXPECT_EQ(detectorBytes(c), 0u);
}

namespace {

// Every kept blob lies within `tol` px (per axis) of the nearest fully visible
// disc of its class; returns the worst per-axis error seen.
double gSumSq = 0.0;
int gCount = 0;
double checkCentroids(const DetectResult &got, const std::vector<Disc> &discs, int32_t w, double tol)
{
	double worst = 0.0;
	for (int cls = 0; cls < 3; cls++) {
		const ClassBlobs &cb = got.cls[cls];
		for (int k = 0; k < cb.count; k++) {
			const Blob &b = cb.blob[k];
			const double bx = b.cxQ16 / 65536.0, by = b.cyQ16 / 65536.0;
			double best = 1e9;
			const Disc *match = nullptr;
			for (const Disc &d : discs) {
				if (d.cls != cls || d.cx - d.r < 1 || d.cx + d.r > w - 2)
					continue;
				const double e = std::hypot(bx - d.cx, by - d.cy);
				if (e < best) {
					best = e;
					match = &d;
				}
			}
			EXPECT_NE(match, nullptr);
			if (!match)
				continue;
			EXPECT_LT(std::abs(bx - match->cx), tol) << "class " << cls << " blob " << k << " r=" << match->r;
			EXPECT_LT(std::abs(by - match->cy), tol) << "class " << cls << " blob " << k << " r=" << match->r;
			worst = std::max({worst, std::abs(bx - match->cx), std::abs(by - match->cy)});
			gSumSq += (bx - match->cx) * (bx - match->cx) + (by - match->cy) * (by - match->cy);
			gCount += 2;
			// Area within 10 % of the disc area.
			EXPECT_NEAR(b.area, M_PI * match->r * match->r, 0.1 * M_PI * match->r * match->r);
		}
	}
	return worst;
}

struct Case {
	int32_t w, h;
	PixelFormat fmt;
	int32_t pad;
	bool bottomUp;
	bool background;
};

const Case kCases[] = {
	{320, 240, PixelFormat::kI420, 0, false, false},
	{321, 239, PixelFormat::kI420, 13, false, true},
	{320, 240, PixelFormat::kYuyv, 6, false, true},
	{319, 241, PixelFormat::kNv12, 5, true, true},
	{640, 480, PixelFormat::kUyvy, 0, false, false},
	{641, 360, PixelFormat::kI422, 3, true, true},
};

void learnBackground(Detector &det, const Case &cs, bool stripes)
{
	DetectResult early;
	const Frame e0 = makeFrame(makeScene(cs.w, cs.h, {}, 100, stripes), cs.fmt, cs.pad, cs.bottomUp);
	EXPECT_TRUE(det.detect(e0.view, &early).warnings & kWarnNoBackground);
	for (uint32_t k = 0; k < 4; k++) {
		const Frame e = makeFrame(makeScene(cs.w, cs.h, {}, 100 + k, stripes), cs.fmt, cs.pad, cs.bottomUp);
		ASSERT_TRUE(det.background().accumulate(e.view).ok());
	}
	ASSERT_TRUE(det.background().finish().ok());
}

} // namespace

TEST(Detect, MatchesReferenceChainOnTexturedScenes)
{
	const ClassTableQ table = markerTable();
	std::mt19937 rng(42);
	double worst = 0.0;
	for (const Case &cs : kCases) {
		SCOPED_TRACE(::testing::Message() << cs.w << "x" << cs.h << " fmt=" << int(cs.fmt)
						  << " pad=" << cs.pad << " bottomUp=" << cs.bottomUp
						  << " bg=" << cs.background);
		const DetectConfig cfg = baseConfig(cs.w, cs.h, cs.fmt, &table, cs.background);
		DetectorBox box(cfg);
		Detector &det = box.d;
		if (cs.background)
			learnBackground(det, cs, true);
		for (int trial = 0; trial < 2; trial++) {
			const std::vector<Disc> discs = makeDiscs(rng, cs.w, cs.h, trial == 1);
			const Scene scene = makeScene(cs.w, cs.h, discs, 7 + uint32_t(trial));
			const Frame f = makeFrame(scene, cs.fmt, cs.pad, cs.bottomUp);
			DetectResult got;
			const Status st = det.detect(f.view, &got);
			EXPECT_EQ(st, kStatusOk);
			EXPECT_EQ(got.status, st);
			DetectResult ref = referenceChain(cfg, f.view, cs.background ? &det.background() : nullptr);
			ref.status = kStatusOk;
			ASSERT_TRUE(sameResult(got, ref));
			ASSERT_EQ(got.numClasses, 3);
			for (int cls = 0; cls < 3; cls++) {
				const ClassBlobs &cb = got.cls[cls];
				const int expected = trial == 1 && cls == 2 ? 3 : 2;
				EXPECT_EQ(cb.components, uint32_t(expected)) << "class " << cls;
				ASSERT_EQ(cb.count, 2) << "class " << cls;
				EXPECT_GE(cb.blob[0].area, cb.blob[1].area);  // largest first
			}
			// Stripes behind a disc edge shift its threshold crossing on one side
			// only; the blobs still land well within half a pixel.
			worst = std::max(worst, checkCentroids(got, discs, cs.w, 0.5));
		}
	}
	mocapi::test::report("textured background: worst centroid error per axis %.4f px\n", worst);
	gSumSq = 0.0;
	gCount = 0;
}

// Accuracy of the binary-mask centroids on a plain wall. A binary mask cannot
// follow an antialiased edge below one pixel, so single discs carry a digitisation
// error: even an ideally thresholded disc of radius 16 has up to ~0.12 px per axis
// (rms ~0.04). 4:2:x chroma adds its 2-px block structure along the subsampled
// axis. Asserted: per-axis rms over all kept blobs <= 0.1 px for 4:2:2 and
// <= 0.16 px for 4:2:0, and every blob within 0.4 px.
TEST(Detect, CentroidAccuracyOnPlainWall)
{
	const ClassTableQ table = markerTable();
	std::mt19937 rng(4242);
	for (const Case &cs : kCases) {
		SCOPED_TRACE(::testing::Message() << cs.w << "x" << cs.h << " fmt=" << int(cs.fmt));
		const DetectConfig cfg = baseConfig(cs.w, cs.h, cs.fmt, &table, cs.background);
		DetectorBox box(cfg);
		if (cs.background)
			learnBackground(box.d, cs, false);
		double worst = 0.0;
		gSumSq = 0.0;
		gCount = 0;
		for (int trial = 0; trial < 4; trial++) {
			const std::vector<Disc> discs = makeDiscs(rng, cs.w, cs.h, false);
			const Frame f = makeFrame(makeScene(cs.w, cs.h, discs, 17 + uint32_t(trial), false), cs.fmt,
						  cs.pad, cs.bottomUp);
			DetectResult got;
			ASSERT_EQ(box.d.detect(f.view, &got), kStatusOk);
			worst = std::max(worst, checkCentroids(got, discs, cs.w, 0.4));
		}
		ASSERT_EQ(gCount, 4 * 6 * 2);
		const double rms = std::sqrt(gSumSq / gCount);
		const bool sub420 = cs.fmt == PixelFormat::kI420 || cs.fmt == PixelFormat::kNv12;
		EXPECT_LE(rms, sub420 ? 0.16 : 0.10);
		mocapi::test::report("format %d: centroid error per axis rms %.4f px, worst %.4f px\n", int(cs.fmt), rms,
			    worst);
	}
}

TEST(Detect, BackgroundDropsEverythingOnTheEmptyScene)
{
	// A wall painted in a marker colour is background: with the model learned it
	// disappears; without it, it is one huge blob.
	const ClassTableQ table = markerTable();
	const int32_t w = 160, h = 120;
	std::vector<Disc> wall = {{80, 60, 400, 0}};  // covers the frame: light blue wall
	DetectConfig cfg = baseConfig(w, h, PixelFormat::kI420, &table, true);
	DetectorBox box(cfg);
	for (uint32_t k = 0; k < 3; k++) {
		const Frame e = makeFrame(makeScene(w, h, wall, 200 + k), cfg.format, 0, false);
		ASSERT_TRUE(box.d.background().accumulate(e.view).ok());
	}
	const Frame probe = makeFrame(makeScene(w, h, wall, 300), cfg.format, 0, false);
	DetectResult r;
	EXPECT_EQ(box.d.detect(probe.view, &r), Status::warning(kWarnNoBackground));
	EXPECT_EQ(r.cls[0].count, 1);
	EXPECT_EQ(r.cls[0].blob[0].area, uint32_t(w * h));
	ASSERT_TRUE(box.d.background().finish().ok());
	EXPECT_EQ(box.d.detect(probe.view, &r), kStatusOk);
	EXPECT_EQ(r.cls[0].count, 0);
	EXPECT_EQ(r.cls[0].components, 0u);
	DetectResult ref = referenceChain(cfg, probe.view, &box.d.background());
	EXPECT_TRUE(sameResult(r, ref));
}

TEST(Detect, BadInputAndOverflowStatus)
{
	const ClassTableQ table = markerTable();
	DetectConfig cfg = baseConfig(200, 150, PixelFormat::kI420, &table, false);
	DetectorBox box(cfg);
	std::mt19937 rng(1);
	const std::vector<Disc> discs = makeDiscs(rng, 200, 150, false);
	const Scene scene = makeScene(200, 150, discs, 1);
	const Frame yuyv = makeFrame(scene, PixelFormat::kYuyv, 0, false);
	DetectResult r;
	r.numClasses = 5;
	EXPECT_EQ(box.d.detect(yuyv.view, &r), Status::error(kErrInput));
	EXPECT_EQ(r.numClasses, 0);
	EXPECT_EQ(r.status, Status::error(kErrInput));
	Frame i420 = makeFrame(scene, PixelFormat::kI420, 0, false);
	ImageView wrong = i420.view;
	wrong.width = 199;
	EXPECT_EQ(box.d.detect(wrong, &r), Status::error(kErrInput));
	wrong = i420.view;
	wrong.plane2 = nullptr;
	EXPECT_EQ(box.d.detect(wrong, &r), Status::error(kErrInput));
	EXPECT_EQ(box.d.detect(i420.view, &r), kStatusOk);

	// One provisional label per class: the discs need more, the status says so.
	cfg.maxLabels = 1;
	DetectorBox tiny(cfg);
	const Status st = tiny.d.detect(i420.view, &r);
	EXPECT_TRUE(st.warnings & kWarnLabelOverflow);
	for (int c = 0; c < 3; c++)
		EXPECT_LE(r.cls[c].components, 1u);

	// Invalid configs are refused.
	Detector d;
	std::vector<uint8_t> mem(detectorBytes(baseConfig(200, 150, PixelFormat::kI420, &table, false)));
	DetectConfig bad = cfg;
	bad.openIterations = -1;
	EXPECT_FALSE(d.init(bad, mem.data(), mem.size()).ok());
	bad = cfg;
	bad.closeIterations = kMaxMorphIterations + 1;
	EXPECT_FALSE(d.init(bad, mem.data(), mem.size()).ok());
	// A chroma map built from another table is refused; one from this table is taken.
	{
		const ColourBoxDeg other[3] = {{180, 220, 35, 100, 30, 100}, {305, 340, 35, 100, 30, 100},
					       {40, 65, 45, 100, 30, 100}};
		ClassTableQ t2;
		ASSERT_TRUE(makeClassTable(other, 3, YuvRange::kLimited, &t2).ok());
		const auto otherMap = std::make_unique<ChromaClassMap>();
		ASSERT_TRUE(buildChromaClassMap(t2, otherMap.get()).ok());
		DetectConfig shared = cfg;
		shared.chromaMap = otherMap.get();
		Detector d2;
		std::vector<uint8_t> mem2(detectorBytes(cfg));
		EXPECT_FALSE(d2.init(shared, mem2.data(), mem2.size()).ok());
		const auto ownMap = std::make_unique<ChromaClassMap>();
		ASSERT_TRUE(buildChromaClassMap(*cfg.table, ownMap.get()).ok());
		shared.chromaMap = ownMap.get();
		EXPECT_TRUE(d2.init(shared, mem2.data(), mem2.size()).ok());
	}
	EXPECT_EQ(d.detect(i420.view, &r), Status::error(kErrInput));
}

TEST(Detect, StagesComposeToDetect)
{
	const ClassTableQ table = markerTable();
	const DetectConfig cfg = baseConfig(256, 192, PixelFormat::kNv12, &table, false);
	DetectorBox box(cfg);
	std::mt19937 rng(9);
	const Frame f = makeFrame(makeScene(256, 192, makeDiscs(rng, 256, 192, false), 3), cfg.format, 0, false);
	DetectResult whole;
	ASSERT_EQ(box.d.detect(f.view, &whole), kStatusOk);
	DetectResult staged;
	staged.status = box.d.classifyStage(f.view);
	for (int32_t c = 0; c < box.d.numClasses(); c++) {
		box.d.morphologyStage(c);
		staged.status |= box.d.labelStage(c, &staged.cls[c]);
	}
	staged.numClasses = uint8_t(box.d.numClasses());
	EXPECT_TRUE(sameResult(whole, staged));
}
