// Background model: means, tolerances, shadows versus markers, every pixel format,
// the caller-owned memory contract and the failure modes.
#include "dsp/background.hpp"
#include "dsp/classify.hpp"
#include "yuv_frames.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

namespace mocapi::dsp {
namespace {

// A background configuration at an image size (BackgroundModel::init takes both in one).
BackgroundConfig sized(BackgroundConfig c, int32_t width, int32_t height)
{
	c.width = width;
	c.height = height;
	return c;
}

using namespace testframes;


// Caller-owned, 8-byte aligned memory for a model.
struct Mem {
	std::vector<uint64_t> words;
	explicit Mem(size_t bytes) : words((bytes + 7) / 8) {}
	uint8_t *data() { return reinterpret_cast<uint8_t *>(words.data()); }
	size_t size() const { return words.size() * 8; }
};

constexpr PixelFormat kFormats[] = {PixelFormat::kYuyv, PixelFormat::kUyvy, PixelFormat::kNv12,
				    PixelFormat::kNv21, PixelFormat::kI420, PixelFormat::kI422};

TEST(Background, BytesFormula) {
	EXPECT_EQ(backgroundModelBytes(640, 480), size_t{3} * 640 * 480);
	EXPECT_EQ(backgroundLearnBytes(640, 480), size_t{8} * 640 * 480);
	EXPECT_EQ(backgroundBytes(640, 480), size_t{11} * 640 * 480);
	// Odd widths: the last pixel of a row has a chroma pair of its own.
	EXPECT_EQ(backgroundModelBytes(3, 2), 24u);  // 2 * 6 + 2 * 2 * 2 = 20, rounded up to 24
	EXPECT_EQ(backgroundModelBytes(1, 1), 8u);   // 2 + 2 rounded up to 8
	EXPECT_EQ(backgroundLearnBytes(1, 1), 16u);  // 4 + 8 rounded up to 16
	EXPECT_EQ(backgroundBytes(1, 1), 24u);
	EXPECT_EQ(backgroundBytes(0, 10), 0u);
	EXPECT_EQ(backgroundBytes(-3, 10), 0u);
}

// The model alone (3 bytes a pixel) learns through accumulators the caller attaches and
// drops again, and gives exactly the model of memory that holds both, in every layout and on
// odd widths (chroma stored once per pixel pair).
TEST(Background, AttachedAccumulatorsLearnTheSameModel) {
	std::mt19937 rng(777);
	for (PixelFormat f : kFormats) {
		for (int32_t w : {1, 5, 64}) {
			const int32_t h = 4;
			Mem both(backgroundBytes(w, h)), model(backgroundModelBytes(w, h)), learn(backgroundLearnBytes(w, h));
			BackgroundModel a, b;
			ASSERT_TRUE(a.init(BackgroundConfig{.width = w, .height = h}, both.data(), both.size()).ok());
			ASSERT_TRUE(b.init(BackgroundConfig{.width = w, .height = h}, model.data(), model.size()).ok());
			EXPECT_TRUE(a.canLearn());
			EXPECT_FALSE(b.canLearn());
			std::vector<Frame> frames;
			frames.reserve(3);
			for (int k = 0; k < 3; ++k) {
				frames.push_back(pack(randomLogical(w, h, is420(f), rng), f, 2, rng));
			}
			EXPECT_FALSE(b.accumulate(frames[0].view).ok());  // no accumulators yet
			EXPECT_FALSE(b.attachLearning(learn.data(), learn.size() - 1).ok());
			ASSERT_TRUE(b.attachLearning(learn.data(), learn.size()).ok());
			for (const Frame &fr : frames) {
				ASSERT_TRUE(a.accumulate(fr.view).ok());
				ASSERT_TRUE(b.accumulate(fr.view).ok());
			}
			ASSERT_TRUE(a.finish().ok());
			ASSERT_TRUE(b.finish().ok());
			b.detachLearning();
			EXPECT_FALSE(b.accumulate(frames[0].view).ok());
			int bad = 0;
			for (int32_t r = 0; r < h; ++r)
				for (int32_t c = 0; c < w; ++c) {
					const BackgroundPixel pa = a.at(c, r), pb = b.at(c, r);
					bad += pa.y != pb.y || pa.u != pb.u || pa.v != pb.v || pa.tol != pb.tol;
					// Both pixels of a pair share the stored chroma.
					const BackgroundPixel q = b.at(c & ~1, r);
					bad += q.u != pb.u || q.v != pb.v;
				}
			EXPECT_EQ(bad, 0) << int(f) << " w " << w;
			// A new learning through attachLearning() starts from no frames and keeps the
			// finished model in use until finish().
			ASSERT_TRUE(b.attachLearning(learn.data(), learn.size()).ok());
			EXPECT_EQ(b.frames(), 0);
			EXPECT_TRUE(b.ready());
			EXPECT_FALSE(b.finish().ok());
		}
	}
}

TEST(Background, InitRejectsBadMemoryAndConfig) {
	Mem mem(backgroundBytes(8, 4) + 8);
	BackgroundModel m;
	EXPECT_FALSE(m.init(BackgroundConfig{.width = 8, .height = 4}, nullptr, mem.size()).ok());
	EXPECT_FALSE(m.init(BackgroundConfig{.width = 8, .height = 4}, mem.data(), backgroundModelBytes(8, 4) - 1).ok());
	// Room for the model but not its accumulators: a model that learns only once given them.
	EXPECT_TRUE(m.init(BackgroundConfig{.width = 8, .height = 4}, mem.data(), backgroundBytes(8, 4) - 1).ok());
	EXPECT_FALSE(m.canLearn());
	EXPECT_FALSE(m.init(BackgroundConfig{.width = 8, .height = 4}, mem.data() + 1, mem.size() - 8).ok());  // misaligned
	EXPECT_FALSE(m.init(BackgroundConfig{.width = 0, .height = 4}, mem.data(), mem.size()).ok());
	BackgroundConfig bad;
	bad.lumaWeightQ8 = 300;
	EXPECT_FALSE(m.init(sized(bad, 8, 4), mem.data(), mem.size()).ok());
	bad = BackgroundConfig{};
	bad.threshold = -1;
	EXPECT_FALSE(m.init(sized(bad, 8, 4), mem.data(), mem.size()).ok());
	EXPECT_TRUE(m.init(BackgroundConfig{.width = 8, .height = 4}, mem.data(), mem.size()).ok());
	EXPECT_FALSE(m.ready());
	EXPECT_FALSE(m.finish().ok());  // no frames yet
	// Not ready: nothing is background.
	EXPECT_TRUE(m.isForeground(0, 0, 0, 128, 128));
}

TEST(Background, SingleFrameIsItsOwnBackgroundInEveryFormat) {
	std::mt19937 rng(12345);
	for (PixelFormat f : kFormats) {
		for (int32_t w : {1, 3, 64, 65}) {
			const int32_t h = 5;
			const Logical l = randomLogical(w, h, is420(f), rng);
			const Frame fr = pack(l, f, 5, rng);
			Mem mem(backgroundBytes(w, h));
			BackgroundModel m;
			ASSERT_TRUE(m.init(BackgroundConfig{.width = w, .height = h}, mem.data(), mem.size()).ok());
			ASSERT_TRUE(m.accumulate(fr.view).ok());
			ASSERT_TRUE(m.finish().ok());
			ASSERT_TRUE(m.ready());
			EXPECT_EQ(m.frames(), 1);
			const int ys = is420(f) ? 1 : 0;
			int bad = 0;
			for (int32_t r = 0; r < h; ++r)
				for (int32_t c = 0; c < w; ++c) {
					const BackgroundPixel p = m.at(c, r);
					bad += p.y != l.Y(c, r) || p.u != l.U(c, r, ys) || p.v != l.V(c, r, ys) ||
					       p.tol != BackgroundConfig{}.threshold;
					bad += m.isForeground(c, r, l.Y(c, r), l.U(c, r, ys), l.V(c, r, ys));
					// A strong chroma change is foreground everywhere.
					bad += !m.isForeground(c, r, l.Y(c, r), uint8_t(l.U(c, r, ys) ^ 0x80), l.V(c, r, ys));
				}
			EXPECT_EQ(bad, 0) << "format " << int(f) << " width " << w;
		}
	}
}

TEST(Background, MeanAndNoiseWidenedTolerance) {
	const int32_t w = 6, h = 3;
	std::mt19937 rng(7);
	Mem mem(backgroundBytes(w, h));
	BackgroundModel m;
	BackgroundConfig cfg;
	cfg.threshold = 20;
	cfg.lumaWeightQ8 = 64;  // 0.25
	cfg.noiseGainQ4 = 32;   // 2.0
	ASSERT_TRUE(m.init(sized(cfg, w, h), mem.data(), mem.size()).ok());
	const uint8_t ys[4] = {100, 102, 101, 103};
	const uint8_t us[4] = {120, 124, 122, 121};
	for (int i = 0; i < 4; ++i) {
		Logical l = uniform(w, h, false, ys[i], us[i], 200);
		// Pixel (4, 1) (chroma pair 2) is much noisier in luma: 40 .. 200.
		l.y[size_t(1 * w + 4)] = uint8_t(40 + 160 * (i & 1));
		ASSERT_TRUE(m.accumulate(pack(l, PixelFormat::kI422, 0, rng).view).ok());
	}
	ASSERT_TRUE(m.finish().ok());
	const BackgroundPixel p = m.at(0, 0);
	EXPECT_EQ(p.y, 102);  // (406 + 2) / 4
	EXPECT_EQ(p.u, 122);  // (487 + 2) / 4
	EXPECT_EQ(p.v, 200);
	// spread = (64 * 3 >> 8) + 4 + 0 = 4; tol = 20 + ((32 * 4) >> 4) = 28
	const int32_t tolQuiet = cfg.threshold + ((cfg.noiseGainQ4 * 4) >> 4);
	EXPECT_EQ(p.tol, tolQuiet);
	EXPECT_EQ(tolQuiet, 28);
	const BackgroundPixel q = m.at(4, 1);
	EXPECT_EQ(q.y, 120);  // (40 + 200 + 40 + 200) / 4
	// spread = (64 * 160 >> 8) + 4 = 44; tol = 20 + 2 * 44 = 108
	EXPECT_EQ(q.tol, cfg.threshold + ((cfg.noiseGainQ4 * 44) >> 4));
	EXPECT_EQ(q.tol, 108);
	// The same luma step (distance 30 at the noisy pixel's mean 120, 34 at its quiet
	// neighbour's 102) is background only at the noisy pixel.
	EXPECT_FALSE(m.isForeground(4, 1, 240, 122, 200));
	EXPECT_TRUE(m.isForeground(3, 1, 240, 122, 200));
	// Distance > tol is the rule, exactly.
	EXPECT_FALSE(m.isForeground(0, 0, 102, uint8_t(122 + tolQuiet), 200));
	EXPECT_TRUE(m.isForeground(0, 0, 102, uint8_t(122 + tolQuiet + 1), 200));
	// A wider gain widens the tolerance proportionally (tol saturates at 127).
	BackgroundConfig wide;
	wide.noiseGainQ4 = 255;
	Mem mem2(backgroundBytes(w, h));
	BackgroundModel m2;
	ASSERT_TRUE(m2.init(sized(wide, w, h), mem2.data(), mem2.size()).ok());
	for (int i = 0; i < 4; ++i) {
		Logical l = uniform(w, h, false, ys[i], us[i], 200);
		l.y[size_t(1 * w + 4)] = uint8_t(40 + 160 * (i & 1));
		ASSERT_TRUE(m2.accumulate(pack(l, PixelFormat::kI422, 0, rng).view).ok());
	}
	ASSERT_TRUE(m2.finish().ok());
	EXPECT_EQ(m2.at(0, 0).tol, 20 + ((255 * 4) >> 4));  // 83
	EXPECT_EQ(m2.at(4, 1).tol, kBackgroundTolMask);      // 20 + 701, saturated at 127
	// More frames refine; reset() forgets.
	ASSERT_TRUE(m.accumulate(pack(uniform(w, h, false, 102, 122, 200), PixelFormat::kI422, 0, rng).view).ok());
	ASSERT_TRUE(m.finish().ok());
	EXPECT_EQ(m.frames(), 5);
	m.reset();
	EXPECT_FALSE(m.ready());
	EXPECT_EQ(m.frames(), 0);
	EXPECT_TRUE(m.isForeground(0, 0, 102, 122, 200));
}

TEST(Background, ShadowsStayBackgroundMarkersDoNot) {
	const int32_t w = 4, h = 2;
	std::mt19937 rng(99);
	Mem mem(backgroundBytes(w, h));
	BackgroundModel m;
	ASSERT_TRUE(m.init(BackgroundConfig{.width = w, .height = h}, mem.data(), mem.size()).ok());
	ASSERT_TRUE(m.accumulate(pack(uniform(w, h, true, 160, 128, 128), PixelFormat::kNv12, 3, rng).view).ok());
	ASSERT_TRUE(m.finish().ok());
	// A deep shadow on the grey wall: luma -60, chroma unchanged.
	EXPECT_FALSE(m.isForeground(1, 1, 100, 128, 128));
	// Highlights likewise.
	EXPECT_FALSE(m.isForeground(1, 1, 235, 128, 128));
	// Markers: light blue, pink, yellow (limited range, roughly).
	EXPECT_TRUE(m.isForeground(1, 1, 170, 160, 100));
	EXPECT_TRUE(m.isForeground(1, 1, 140, 150, 190));
	EXPECT_TRUE(m.isForeground(1, 1, 190, 40, 140));
	// Even a weakly coloured object at the wall's luma.
	EXPECT_TRUE(m.isForeground(1, 1, 160, 140, 140));
}

// Where the learned scene has a marker's colour (a sky-blue patch in the class box), a ball of
// that colour differs from it by its shading: there a luma change alone also counts, against
// the patch's own luma noise, unless a much darker pixel lies 2 px away (a dark limb's mixed
// edge); the grey wall beside it keeps the shadow-tolerant test. Pixels: a sky patch (x < 4)
// and grey wall (x >= 4); row 1 has a luma range of 4 over the two learning frames.
TEST(Background, MarkerColouredSceneSeesShading) {
	const int32_t w = 8, h = 2;
	std::mt19937 rng(31);
	const ColourBoxDeg sky{180, 230, 25, 100, 30, 100};
	ClassTableQ t;
	ASSERT_TRUE(makeClassTable(&sky, 1, YuvRange::kLimited, &t).ok());
	BackgroundConfig cfg;  // stated here, the figures below follow from it
	cfg.threshold = 20;
	cfg.lumaWeightQ8 = 64;
	cfg.noiseGainQ4 = 16;
	cfg.markerThreshold = 20;
	cfg.markerLumaWeightQ8 = 256;
	cfg.markerNoiseGainQ4 = 16;
	cfg.markerEdgeLuma = 32;
	Mem mem(backgroundBytes(w, h));
	BackgroundModel m;
	ASSERT_TRUE(m.init(sized(cfg, w, h), mem.data(), mem.size()).ok());
	m.setMarkerColours(&t);
	const auto scene = [&](uint8_t yRow1) {
		Logical l = uniform(w, h, false, 160, 128, 128);
		for (int32_t r = 0; r < h; ++r)
			for (int32_t c = 0; c < w; ++c) {
				if (r == 1)
					l.y[size_t(r * w + c)] = yRow1;
				if (c < 4) {  // sky blue: hue about 212 deg, saturation about 34 %
					l.u[size_t(r * l.cw + (c >> 1))] = 150;
					l.v[size_t(r * l.cw + (c >> 1))] = 110;
				}
			}
		return l;
	};
	ASSERT_TRUE(m.accumulate(pack(scene(160), PixelFormat::kI422, 0, rng).view).ok());
	ASSERT_TRUE(m.accumulate(pack(scene(164), PixelFormat::kI422, 0, rng).view).ok());
	ASSERT_TRUE(m.finish().ok());
	for (int32_t c = 0; c < w; ++c) {
		EXPECT_EQ((m.tolRow(0)[c] & kBackgroundMarkerBit) != 0, c < 4) << c;
		EXPECT_EQ((m.tolRow(1)[c] & kBackgroundMarkerBit) != 0, c < 4) << c;
	}
	// Sky row 1: spread = max((64 * 4) >> 8 = 1, luma alone 4) = 4, tol = 20 + 4 = 24; sky
	// row 0: tol = 20; wall row 1: spread 1, tol = 20 + 1 = 21.
	EXPECT_EQ(m.at(0, 1).tol & kBackgroundTolMask, 24);
	EXPECT_EQ(m.at(0, 0).tol & kBackgroundTolMask, 20);
	EXPECT_EQ(m.at(5, 1).tol, 21);
	// A ball's shaded part in front of the sky: luma -40, chroma 2 codes off (plain distance
	// 10 + 2 + 2 = 14). Foreground on the patch; the same shadow on the wall stays background.
	EXPECT_TRUE(m.isForeground(1, 1, 122, 152, 108));
	EXPECT_FALSE(m.isForeground(5, 1, 122, 128, 128));
	// Luma alone, against the pixel's own tolerance, exactly; chroma as the plain test.
	EXPECT_FALSE(m.isForeground(1, 1, uint8_t(162 + 24), 150, 110));
	EXPECT_TRUE(m.isForeground(1, 1, uint8_t(162 + 25), 150, 110));
	EXPECT_FALSE(m.isForeground(1, 0, 168, 150, uint8_t(110 + 18)));  // 2 + 18 = 20
	EXPECT_TRUE(m.isForeground(1, 0, 168, 150, uint8_t(110 + 19)));
	// The sky at its own noise stays background.
	EXPECT_FALSE(m.isForeground(2, 1, 160, 150, 110));
	EXPECT_FALSE(m.isForeground(2, 1, 164, 151, 110));
	// In a frame: the luma-alone pixel (2, 1) at Y 122 beside a dark sleeve 2 px to its left
	// (Y 60 < 122 - 32) is the sleeve's mixed edge and stays background; with the sky there
	// (or 32 codes darker only: Y 90) it is foreground. A plain chroma change never looks.
	for (const uint8_t left : {uint8_t{60}, uint8_t{89}, uint8_t{90}, uint8_t{160}}) {
		Logical l = scene(162);
		l.y[size_t(1 * w + 2)] = 122;
		l.y[size_t(1 * w + 0)] = left;
		const Frame fr = pack(l, PixelFormat::kI422, 0, rng);
		EXPECT_EQ(m.isForeground(2, 1, 122, 150, 110, &fr.view), left >= 90) << int(left);
		EXPECT_EQ(m.besideDarker(fr.view, 2, 1, 122), left < 90) << int(left);
		EXPECT_TRUE(m.isForeground(2, 1, 122, 150, 140, &fr.view));
	}
	// Without marker colours every pixel keeps the shadow-tolerant test.
	BackgroundModel plain;
	Mem mem2(backgroundBytes(w, h));
	ASSERT_TRUE(plain.init(sized(cfg, w, h), mem2.data(), mem2.size()).ok());
	ASSERT_TRUE(plain.accumulate(pack(uniform(w, h, false, 160, 150, 110), PixelFormat::kI422, 0, rng).view).ok());
	ASSERT_TRUE(plain.finish().ok());
	EXPECT_EQ(plain.at(1, 1).tol, 20);
	EXPECT_FALSE(plain.isForeground(1, 1, 122, 152, 108));
	// The marker settings are validated like the others.
	for (int k = 0; k < 4; ++k) {
		BackgroundConfig bad = cfg;
		if (k == 0)
			bad.markerLumaWeightQ8 = 257;
		else if (k == 1)
			bad.markerThreshold = 128;
		else if (k == 2)
			bad.markerNoiseGainQ4 = -1;
		else
			bad.markerEdgeLuma = 256;
		EXPECT_FALSE(plain.init(sized(bad, w, h), mem2.data(), mem2.size()).ok()) << k;
	}
}

// A backdrop of grey wall and three marker-coloured patches, the camera's R', G', B' gains
// then drifting (auto exposure and white balance): with a tight tolerance every backdrop
// pixel turns foreground; compensate() finds the gains and drops them all again, while an
// object in front stays foreground.
Logical gained(const Logical &l, double gr, double gg, double gb) {
	Logical o = l;
	for (int32_t r = 0; r < l.h; ++r)
		for (int32_t c = 0; c < l.w; ++c) {
			const int ys = l.ch == l.h ? 0 : 1;
			const double y = l.Y(c, r) - 16.0, u = l.U(c, r, ys) - 128.0, v = l.V(c, r, ys) - 128.0;
			const double R = (1.164 * y + 1.596 * v) * gr, G = (1.164 * y - 0.391 * u - 0.813 * v) * gg,
				     B = (1.164 * y + 2.018 * u) * gb;
			const auto q = [](double x) { return uint8_t(x < 0 ? 0 : x > 255 ? 255 : x + 0.5); };
			o.y[size_t(r * l.w + c)] = q(16 + 0.257 * R + 0.504 * G + 0.098 * B);
			if (c % 2 == 0 && (ys == 0 || r % 2 == 0)) {
				const size_t k = size_t(r >> ys) * size_t(l.cw) + size_t(c >> 1);
				o.u[k] = q(128 - 0.148 * R - 0.291 * G + 0.439 * B);
				o.v[k] = q(128 + 0.439 * R - 0.368 * G - 0.071 * B);
			}
		}
	return o;
}

TEST(Background, CompensateFollowsExposureAndWhiteBalance) {
	const int32_t w = 160, h = 120;  // 300 gain samples at kGainSampleStep 8
	std::mt19937 rng(17);
	Logical scene = uniform(w, h, true, 120, 126, 130);
	const uint8_t paint[3][3] = {{160, 155, 100}, {150, 150, 185}, {190, 80, 140}};  // sky, pink, cream
	for (int32_t r = 0; r < h; ++r)
		for (int32_t c = 0; c < w; ++c) {
			const int k = c < 50 ? 0 : c < 100 ? 1 : 2;
			if (r < 60 && (c % 50) < 40) {
				scene.y[size_t(r * w + c)] = paint[k][0];
				scene.u[size_t((r >> 1) * scene.cw + (c >> 1))] = paint[k][1];
				scene.v[size_t((r >> 1) * scene.cw + (c >> 1))] = paint[k][2];
			}
		}
	BackgroundConfig cfg;
	cfg.threshold = 4;
	Mem mem(backgroundBytes(w, h));
	BackgroundModel m;
	ASSERT_TRUE(m.init(sized(cfg, w, h), mem.data(), mem.size()).ok());
	ASSERT_TRUE(m.accumulate(pack(scene, PixelFormat::kI420, 0, rng).view).ok());
	ASSERT_TRUE(m.finish().ok());
	// The learned scene itself: unit gains, nothing changes.
	const Frame same = pack(scene, PixelFormat::kI420, 0, rng);
	EXPECT_FALSE(m.compensate(same.view));
	EXPECT_EQ(m.gainQ8(0), 256);
	// Exposure +8 %, red up and blue down by a further 3 %, and a dark object in front.
	Logical drift = gained(scene, 1.08 * 1.03, 1.08, 1.08 / 1.03);
	const auto inObject = [](int32_t c, int32_t r) { return r >= 76 && r < 100 && c >= 20 && c < 76; };
	for (int32_t r = 0; r < h; ++r)
		for (int32_t c = 0; c < w; ++c)
			if (inObject(c, r))
				drift.y[size_t(r * w + c)] = 40;
	const Frame fr = pack(drift, PixelFormat::kI420, 0, rng);
	const auto count = [&](bool object) {
		int n = 0;
		for (int32_t r = 0; r < h; r += 2)
			for (int32_t c = 0; c < w; c += 2) {
				if (inObject(c, r) != object)
					continue;
				const Yuv8 p = sampleYuv(fr.view, c, r);
				n += m.isForeground(c, r, p.y, p.u, p.v);
			}
		return n;
	};
	EXPECT_GT(count(false), 1500);  // of 4464 backdrop samples
	EXPECT_TRUE(m.compensate(fr.view));
	EXPECT_NEAR(m.gainQ8(0), 256 * 1.08 * 1.03, 3);
	EXPECT_NEAR(m.gainQ8(1), 256 * 1.08, 3);
	EXPECT_NEAR(m.gainQ8(2), 256 * 1.08 / 1.03, 3);
	EXPECT_EQ(count(false), 0);
	EXPECT_EQ(count(true), 12 * 28);  // every object sample still foreground
	// Back to the learned gains: the model is exactly the learned one again.
	EXPECT_TRUE(m.compensate(same.view));
	EXPECT_EQ(m.gainQ8(2), 256);
	for (int32_t r = 0; r < h; ++r)
		for (int32_t c = 0; c < w; ++c) {
			const Yuv8 p = sampleYuv(same.view, c, r);
			ASSERT_FALSE(m.isForeground(c, r, p.y, p.u, p.v)) << c << "," << r;
		}
	// Off by configuration: nothing is followed.
	cfg.trackGain = false;
	ASSERT_TRUE(m.init(sized(cfg, w, h), mem.data(), mem.size()).ok());
	ASSERT_TRUE(m.accumulate(pack(scene, PixelFormat::kI420, 0, rng).view).ok());
	ASSERT_TRUE(m.finish().ok());
	EXPECT_FALSE(m.compensate(fr.view));
}

// The gain estimate as the header defines it, one sample at a time (learnedAt, sampleYuv,
// the R', G', B' of current()'s integers), with its hysteresis: the reference compensate()
// must match exactly. gain[] carries the previous gains in and the new ones out.
bool referenceCompensate(const BackgroundModel &m, const ImageView &frame, int32_t *gain) {
	constexpr int32_t kBins = kGainMaxQ8 - kGainMinQ8;
	int32_t hist[3][kBins] = {}, total[3] = {};
	const auto rgb = [](int32_t y, int32_t u, int32_t v, int32_t *out) {
		const int32_t c = y - 16, d = u - 128, e = v - 128;
		out[0] = (298 * c + 409 * e + 128) >> 8;
		out[1] = (298 * c - 100 * d - 208 * e + 128) >> 8;
		out[2] = (298 * c + 516 * d + 128) >> 8;
	};
	for (int32_t r = kGainSampleStep / 2; r < m.height(); r += kGainSampleStep)
		for (int32_t c = kGainSampleStep / 2; c < m.width(); c += kGainSampleStep) {
			const BackgroundPixel b = m.learnedAt(c, r);
			const Yuv8 p = sampleYuv(frame, c, r);
			int32_t sv[3], fv[3];
			rgb(b.y, b.u, b.v, sv);
			rgb(p.y, p.u, p.v, fv);
			for (int k = 0; k < 3; ++k) {
				if (sv[k] < 32 || fv[k] <= 0)
					continue;
				const int32_t q = fv[k] * 256 / sv[k] - kGainMinQ8;
				if (q >= 0 && q < kBins) {
					++hist[k][q];
					++total[k];
				}
			}
		}
	bool changed = false;
	for (int k = 0; k < 3; ++k) {
		int32_t g = 256;
		for (int32_t q = 0, acc = 0; total[k] >= kGainMinSamples && q < kBins; ++q) {
			acc += hist[k][q];
			if (2 * acc >= total[k]) {
				g = kGainMinQ8 + q;
				break;
			}
		}
		const int32_t d = g - gain[k];
		if (d > 1 || d < -1 || (g == 256 && d != 0)) {
			gain[k] = g;
			changed = true;
		}
	}
	return changed;
}

// compensate() against the reference on every layout, an odd width, padded and bottom-up
// (negative stride) frames: a scene with dark pixels (stored R', G' or B' below 32, frame
// values <= 0), saturated ones and colours, then frames with drifting gains, noise and an
// object covering part of the grid, each compared after every frame (the hysteresis too).
TEST(Background, CompensateMatchesTheReferenceGainEstimate) {
	const int32_t w = 151, h = 77;  // 10 x 19 gain samples
	for (const PixelFormat f : kFormats) {
		for (const bool flip : {false, true}) {
			std::mt19937 rng(uint32_t(31 + int(f) * 2 + (flip ? 1 : 0)));
			const bool v420 = is420(f);
			Logical scene = makeLogical(w, h, v420);
			for (auto &x : scene.y)
				x = uint8_t(rng() % 4 == 0 ? rng() % 40 : 16 + rng() % 220);
			for (auto &x : scene.u)
				x = uint8_t(100 + rng() % 56);
			for (auto &x : scene.v)
				x = uint8_t(rng() % 8 == 0 ? rng() % 256 : 100 + rng() % 56);
			BackgroundConfig cfg;
			cfg.width = w;
			cfg.height = h;
			Mem mem(backgroundBytes(w, h));
			BackgroundModel m;
			ASSERT_TRUE(m.init(cfg, mem.data(), mem.size()).ok());
			ASSERT_TRUE(m.accumulate(pack(scene, f, 0, rng).view).ok());
			ASSERT_TRUE(m.finish().ok());
			int32_t gain[3] = {256, 256, 256};
			int changes = 0;
			for (int i = 0; i < 14; ++i) {
				const double e = 0.8 + 0.03 * i;  // 0.8 .. 1.19: through the 0.75 .. 1.25 window
				Logical fr = gained(scene, e * (i % 3 == 0 ? 1.04 : 1.0), e, e * (i % 4 == 0 ? 0.97 : 1.0));
				for (auto &x : fr.y)
					x = uint8_t(std::clamp(int(x) + int(rng() % 5) - 2, 0, 255));
				const int32_t ox = int32_t(rng() % uint32_t(w - 40));
				for (int32_t r = 10; r < 50; ++r)
					for (int32_t c = ox; c < ox + 40; ++c)
						fr.y[size_t(r * w + c)] = uint8_t(rng() % 256);
				if (i == 9)
					fr = scene;  // back to the learned gains
				const Frame packed = pack(fr, f, i % 2 == 0 ? 0 : 7, rng);
				const Frame shown = flip ? flipRows(packed) : packed;
				const bool want = referenceCompensate(m, shown.view, gain);
				ASSERT_EQ(m.compensate(shown.view), want) << int(f) << " flip " << flip << " frame " << i;
				changes += want ? 1 : 0;
				for (int k = 0; k < 3; ++k)
					ASSERT_EQ(m.gainQ8(k), gain[k]) << int(f) << " flip " << flip << " frame " << i << " channel " << k;
			}
			EXPECT_GE(changes, 5) << int(f);  // the gains did move
		}
	}
}

TEST(Background, AccumulateRejectsMismatchAndOverflow) {
	const int32_t w = 3, h = 3;
	std::mt19937 rng(5);
	Mem mem(backgroundBytes(w, h));
	BackgroundModel m;
	const Frame other = pack(uniform(4, 3, true, 50, 128, 128), PixelFormat::kI420, 0, rng);
	EXPECT_FALSE(m.accumulate(other.view).ok());  // not initialised
	ASSERT_TRUE(m.init(BackgroundConfig{.width = w, .height = h}, mem.data(), mem.size()).ok());
	EXPECT_FALSE(m.accumulate(other.view).ok());  // size mismatch
	const Frame fr = pack(uniform(w, h, true, 235, 240, 240), PixelFormat::kI420, 0, rng);
	for (int i = 0; i < kMaxBackgroundFrames; ++i)
		ASSERT_TRUE(m.accumulate(fr.view).ok()) << i;
	EXPECT_FALSE(m.accumulate(fr.view).ok());
	ASSERT_TRUE(m.finish().ok());
	// 255 frames of the largest codes: the uint16 sums did not wrap.
	EXPECT_EQ(m.at(2, 2).y, 235);
	EXPECT_EQ(m.at(2, 2).u, 240);
	EXPECT_EQ(m.at(2, 2).v, 240);
}

TEST(Background, NegativeStrideReadsBottomUp) {
	const int32_t w = 5, h = 4;
	std::mt19937 rng(3);
	Logical l = makeLogical(w, h, false);
	for (int32_t r = 0; r < h; ++r)
		for (int32_t c = 0; c < w; ++c)
			l.y[size_t(r * w + c)] = uint8_t(10 * r + c);
	Frame fr = pack(l, PixelFormat::kYuyv, 2, rng);
	// Present the same buffer bottom-up: row 0 of the view is the buffer's last row.
	ImageView flipped = fr.view;
	flipped.plane0 = fr.b0.data() + int64_t{fr.view.stride0} * (h - 1);
	flipped.stride0 = -fr.view.stride0;
	Mem mem(backgroundBytes(w, h));
	BackgroundModel m;
	ASSERT_TRUE(m.init(BackgroundConfig{.width = w, .height = h}, mem.data(), mem.size()).ok());
	ASSERT_TRUE(m.accumulate(flipped).ok());
	ASSERT_TRUE(m.finish().ok());
	for (int32_t r = 0; r < h; ++r)
		for (int32_t c = 0; c < w; ++c)
			EXPECT_EQ(m.at(c, r).y, 10 * (h - 1 - r) + c);
}

} // namespace
} // namespace mocapi::dsp
