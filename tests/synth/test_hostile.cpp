// The hostile synthesizer's options: each changes the pixels the way its physical cause does
// (highlights leave the HSV box, blur smears along the motion, MJPEG loses a webcam's worth,
// patches sit inside a marker's box, folds hide part of a ball), generic boxes are the same
// for every take, and hostile takes are deterministic.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "camera.hpp"
#include "hostile.hpp"
#include "hostile_cli.hpp"
#include "render.hpp"
#include "small_take.hpp"
#include "take.hpp"
#include "take/config.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"

using namespace mocapi::synth;
using mocapi::test::smallTake;
namespace fs = std::filesystem;

namespace {

// Take directories of this run, removed when the test program ends.
struct TempDirs {
	std::vector<std::string> dirs;
	~TempDirs()
	{
		for (const std::string &d : dirs)
			fs::remove_all(d);
	}
} gTempDirs;

std::string tmpDir(const std::string &name)
{
	const std::string d = mocapi::test::tempPath("hostile_" + name).string();
	fs::remove_all(d);
	gTempDirs.dirs.push_back(d);
	return d;
}

bool inBox(const HsvBox &b, double h, double s, double v)
{
	const bool hue = b.h0 <= b.h1 ? (h >= b.h0 && h <= b.h1) : (h >= b.h0 || h <= b.h1);
	return hue && s >= b.s0 && s <= b.s1 && v >= b.v0 && v <= b.v1;
}

// Frame k of a Y4M file: Y, U, V planes.
struct Frame {
	int w = 0, h = 0, cw = 0, ch = 0;
	std::vector<uint8_t> y, u, v;
	void hsv(int c, int r, double *hh, double *ss, double *vv) const
	{
		const size_t ci = static_cast<size_t>(ch == h ? r : r / 2) * static_cast<size_t>(cw) + static_cast<size_t>(c / 2);
		yuvToHsv(y[static_cast<size_t>(r * w + c)], u[ci], v[ci], hh, ss, vv);
	}
};

Frame readFrame(const std::string &path, int k)
{
	const std::string s = mocapi::test::readFile(path);
	Frame f;
	const size_t nl = s.find('\n');
	std::istringstream hs(s.substr(0, nl));
	std::string tok;
	bool c422 = false;
	while (hs >> tok) {
		if (tok[0] == 'W')
			f.w = std::stoi(tok.substr(1));
		else if (tok[0] == 'H')
			f.h = std::stoi(tok.substr(1));
		else if (tok == "C422")
			c422 = true;
	}
	f.cw = (f.w + 1) / 2;
	f.ch = c422 ? f.h : (f.h + 1) / 2;
	const size_t ys = static_cast<size_t>(f.w * f.h), cs = static_cast<size_t>(f.cw * f.ch);
	const size_t p = nl + 1 + static_cast<size_t>(k) * (6 + ys + 2 * cs) + 6;
	f.y.assign(s.begin() + static_cast<long>(p), s.begin() + static_cast<long>(p + ys));
	f.u.assign(s.begin() + static_cast<long>(p + ys), s.begin() + static_cast<long>(p + ys + cs));
	f.v.assign(s.begin() + static_cast<long>(p + ys + cs), s.begin() + static_cast<long>(p + ys + 2 * cs));
	return f;
}

// (R + G) / 2 - B of a pixel, 8-bit RGB.
double yellowness(const Frame &f, int c, int r)
{
	const size_t ci = static_cast<size_t>(f.ch == f.h ? r : r / 2) * static_cast<size_t>(f.cw) + static_cast<size_t>(c / 2);
	const double y = 1.164383 * (f.y[static_cast<size_t>(r * f.w + c)] - 16), u = f.u[ci] - 128.0, v = f.v[ci] - 128.0;
	const double R = std::clamp(y + 1.596027 * v, 0.0, 255.0);
	const double G = std::clamp(y - 0.391762 * u - 0.812968 * v, 0.0, 255.0);
	const double B = std::clamp(y + 2.017232 * u, 0.0, 255.0);
	return (R + G) / 2 - B;
}

std::vector<std::vector<double>> readRows(const std::string &path, std::vector<std::string> *header)
{
	std::ifstream in(path);
	std::string line;
	std::getline(in, line);
	std::stringstream hs(line);
	for (std::string f; std::getline(hs, f, ',');)
		header->push_back(f);
	std::vector<std::vector<double>> rows;
	while (std::getline(in, line)) {
		std::stringstream ls(line);
		std::vector<double> r;
		for (std::string f; std::getline(ls, f, ',');)
			r.push_back(std::stod(f));
		rows.push_back(r);
	}
	return rows;
}

int colOf(const std::vector<std::string> &h, const std::string &n)
{
	for (size_t i = 0; i < h.size(); ++i)
		if (h[i] == n)
			return static_cast<int>(i);
	return -1;
}

// One light-blue ball of radius 60 mm at the origin seen from 1 m, procedural wall behind.
struct BallShot {
	std::vector<Rgb> rad;
	std::vector<int> ids;
	YuvFrame yuv;
};

BallShot shootBall(double specular, bool photo = false)
{
	const SynthCamera cam = SynthCamera::lookAt("left", 160, 120, 600, {0, 0, 1000}, {0, 0, 0}, 0, 0);
	StaticScene scene;
	if (photo) {
		std::string err;
		EXPECT_TRUE(scene.loadPhoto(resolveBackground("chelsea"), &err)) << err;
		scene.fitPhoto(-400, -300, 400, 300);
	}
	Light light;
	light.specular = specular;
	Renderer r(cam, scene, light, 2);
	Prim ball;
	ball.kind = PrimKind::kSphere;
	ball.radius = 60;
	const MarkerColours mc;
	ball.albedo = linearFromSrgb8(mc.shoulder[0], mc.shoulder[1], mc.shoulder[2]);
	ball.id = 0;
	const std::vector<Prim> prims{ball};
	BallShot s;
	r.render(&prims, &s.rad, &s.ids);
	develop(s.rad, 160, 120, 1.0, {1, 1, 1}, 0.0, 1, mocapi::fw::Y4mChroma::k422, &s.yuv);
	return s;
}

} // namespace

TEST(SynthHostile, SpecularHighlightWashesOutOfTheColourBox)
{
	for (double spec : {0.0, 0.9}) {
		const BallShot s = shootBall(spec);
		int ball = 0, outside = 0, whiteish = 0;
		for (int r = 1; r < 119; ++r)
			for (int c = 1; c < 159; ++c) {
				const size_t i = static_cast<size_t>(r * 160 + c);
				bool inner = true;
				for (int d : {-161, -160, -159, -1, 1, 159, 160, 161})
					inner = inner && s.ids[static_cast<size_t>(static_cast<long>(i) + d)] == 0;
				if (!inner)
					continue;
				++ball;
				double h, sat, v;
				yuvToHsv(s.yuv.y[i], s.yuv.u[i / 2], s.yuv.v[i / 2], &h, &sat, &v);
				if (!inBox(kGenericBox[0], h, sat, v))
					++outside;
				if (sat < 10 && v > 95)
					++whiteish;
			}
		ASSERT_GT(ball, 1000);
		if (spec == 0) {
			EXPECT_EQ(outside, 0) << "a matte ball lies inside the light-blue box";
			EXPECT_EQ(whiteish, 0);
		} else {
			// The highlight: a patch of near-white pixels, below the box's saturation floor.
			EXPECT_GT(outside, 20);
			EXPECT_GT(whiteish, 5);
			EXPECT_LT(outside, ball / 4);
		}
	}
}

TEST(SynthHostile, JpegRoundTripLosesAWebcamsWorth)
{
	BallShot s = shootBall(0.9, true);
	// A textured backdrop and sensor noise as a camera has: develop again with sigma 2.
	develop(s.rad, 160, 120, 1.0, {1, 1, 1}, 2.0, 7, mocapi::fw::Y4mChroma::k422, &s.yuv);
	auto psnr = [&](int q) {
		YuvFrame f = s.yuv;
		JpegRoundTrip j;
		std::string err;
		EXPECT_TRUE(j.run(&f, q, &err)) << err;
		EXPECT_GT(j.lastSize(), 500u);
		double se = 0;
		for (size_t i = 0; i < f.y.size(); ++i) {
			const double d = double(f.y[i]) - double(s.yuv.y[i]);
			se += d * d;
		}
		EXPECT_NE(f.u, s.yuv.u);  // chroma goes through the codec too
		return 10 * std::log10(255.0 * 255.0 / std::max(1e-9, se / double(f.y.size())));
	};
	const double q50 = psnr(50), q75 = psnr(75), q95 = psnr(95);
	// Webcam MJPEG at 640x480 sits around 30-42 dB luma PSNR.
	EXPECT_GT(q75, 30.0);
	EXPECT_LT(q75, 42.0);
	EXPECT_LT(q50, q75);
	EXPECT_LT(q75, q95);
	// Deterministic.
	YuvFrame a = s.yuv, b = s.yuv;
	JpegRoundTrip j;
	std::string err;
	ASSERT_TRUE(j.run(&a, 75, &err));
	ASSERT_TRUE(j.run(&b, 75, &err));
	EXPECT_EQ(a.y, b.y);
	EXPECT_EQ(a.v, b.v);
}

TEST(SynthHostile, MotionBlurWidensAMovingBallAlongItsMotion)
{
	// Fast arms (spread at 3x speed); the left glove in the left camera where it is fastest, with and
	// without a 1/60 s shutter. No noise, no drift: only the blur differs.
	Frame f[2];
	std::string dirs[2];
	std::vector<std::string> hdr;
	std::vector<std::vector<double>> truth;
	std::string calibPath;
	for (int b = 0; b < 2; ++b) {
		SynthOptions o = smallTake(tmpDir(b ? "blur1" : "blur0"), 6, 2);
		o.noise = 0;
		o.exposureDrift = 0;
		o.frames = 24;
		o.hostile.motionSpeed = 3;
		o.hostile.blurExposure = b ? 1.0 / 60 : 0.0;
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		if (b == 0) {
			truth = readRows(o.outDir + "/truth.csv", &hdr);
			calibPath = o.outDir + "/truth_calib.txt";
		}
		dirs[b] = o.outDir;
	}
	mocapi::fw::Calibration cal;
	std::string err;
	ASSERT_TRUE(readTruthCalib(calibPath, &cal, &err)) << err;
	auto proj = [&](int frame) {
		const int c = colOf(hdr, "l_hand_x");
		const double X[3] = {truth[static_cast<size_t>(frame)][static_cast<size_t>(c)],
				     truth[static_cast<size_t>(frame)][static_cast<size_t>(c + 1)],
				     truth[static_cast<size_t>(frame)][static_cast<size_t>(c + 2)]};
		mocapi::fw::Pixel p;
		EXPECT_TRUE(mocapi::fw::project(cal.cam[0], X, &p));
		return p;
	};
	// The frame where the glove moves fastest in the left image.
	int k = 1;
	double best = -1;
	for (int j = 1; j + 1 < static_cast<int>(truth.size()); ++j) {
		const mocapi::fw::Pixel a = proj(j - 1), b = proj(j + 1), m = proj(j);
		if (m.u < 40 || m.v < 40 || m.u > 320 - 40 || m.v > 240 - 40)
			continue;  // the whole smear inside the image
		if (std::hypot(b.u - a.u, b.v - a.v) > best) {
			best = std::hypot(b.u - a.u, b.v - a.v);
			k = j;
		}
	}
	Frame bg[2];
	for (int b = 0; b < 2; ++b) {
		f[b] = readFrame(dirs[b] + "/left.y4m", k);
		bg[b] = readFrame(dirs[b] + "/left_bg.y4m", 0);
	}
	const mocapi::fw::Pixel p2 = proj(k - 1), p3 = proj(k), p4 = proj(k + 1);
	double du = p4.u - p2.u, dv = p4.v - p2.v;
	const double perFrame = std::hypot(du, dv) / 2;  // px per frame interval = per 1/60 s exposure
	ASSERT_GT(perFrame, 4.0) << "the hand must move fast for this test";
	du /= 2 * perFrame;
	dv /= 2 * perFrame;
	// Second moments along and across the motion of the glove's yellowness over the empty
	// scene's (yellowness (R + G) / 2 - B rises with the share of glove in a pixel; the grey
	// sleeve and the pink ball lower it): a smear of length L adds L^2 / 12 along the motion.
	double along[2], across[2], mass[2];
	for (int b = 0; b < 2; ++b) {
		double sw = 0, sa = 0, sq = 0, saa = 0, sqq = 0;
		for (int r = 0; r < f[b].h; ++r)
			for (int c = 0; c < f[b].w; ++c) {
				const double x = c - p3.u, y = r - p3.v;
				if (x * x + y * y > 35.0 * 35.0)
					continue;
				const double w = std::max(0.0, yellowness(f[b], c, r) - yellowness(bg[b], c, r));
				const double a = x * du + y * dv, q = -x * dv + y * du;
				sw += w;
				sa += w * a;
				sq += w * q;
				saa += w * a * a;
				sqq += w * q * q;
			}
		ASSERT_GT(sw, 0);
		mass[b] = sw;
		along[b] = saa / sw - (sa / sw) * (sa / sw);
		across[b] = sqq / sw - (sq / sw) * (sq / sw);
	}
	const double smear = perFrame * perFrame / 12;
	EXPECT_GT(along[1], along[0] + 0.3 * smear) << along[0] << " -> " << along[1] << " px^2, smear " << smear << " at frame " << k << " (" << p3.u << ", " << p3.v << ")";
	EXPECT_LT(std::fabs(across[1] - across[0]), 0.3 * smear + 1.0) << across[0] << " -> " << across[1];
	EXPECT_NEAR(mass[1], mass[0], 0.2 * mass[0]);  // the glove's colour is spread, not lost
}

TEST(SynthHostile, GenericBoxesAreTheSameForEveryTakeAndSizesAreTheRulers)
{
	std::string conf[2];
	for (int k = 0; k < 2; ++k) {
		SynthOptions o = smallTake(tmpDir(k ? "gen1" : "gen0"), 6, 2);
		o.frames = 2;
		o.hostile.genericBoxes = true;
		o.hostile.markerMm = 48;
		o.hostile.gloveMm = 90;
		o.seed = k ? 5 : 1;
		o.motion = k ? "wave" : "reach";
		o.exposureDrift = k ? 0.3 : 0.0;
		if (k)
			o.background = "coffee";
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		conf[k] = mocapi::test::readFile(o.outDir + "/mocapi.conf");
		mocapi::fw::TakeConfig tc;
		ASSERT_TRUE(mocapi::fw::loadTakeConfig(o.outDir + "/mocapi.conf", &tc, &err)) << err;
		for (int m = 0; m < 3; ++m) {
			EXPECT_EQ(tc.marker[m].hsv.hueFrom, kGenericBox[m].h0);
			EXPECT_EQ(tc.marker[m].hsv.hueTo, kGenericBox[m].h1);
			EXPECT_EQ(tc.marker[m].hsv.satFrom, kGenericBox[m].s0);
			EXPECT_EQ(tc.marker[m].hsv.valFrom, kGenericBox[m].v0);
			EXPECT_EQ(tc.marker[m].radiusMm, m == 2 ? 45 : 24);
			EXPECT_NE(tc.marker[m].radiusMm, mocapi::fw::kDefaultRadiusMm[m]);
		}
	}
	EXPECT_EQ(conf[0], conf[1]);
	// The clean default still measures its boxes from the rendered pixels.
	SynthOptions o = smallTake(tmpDir("gen2"), 6, 2);
	o.frames = 2;
	std::string err;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	EXPECT_NE(mocapi::test::readFile(o.outDir + "/mocapi.conf"), conf[0]);
}

TEST(SynthHostile, BackdropPatchesFallInsideTheMarkersBoxes)
{
	int inside[2][3] = {};
	for (int p = 0; p < 2; ++p) {
		SynthOptions o = smallTake(tmpDir(p ? "patch1" : "patch0"), 6, 2);
		o.frames = 2;
		o.background = "chelsea";
		o.hostile.backdropPatches = p == 1;
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		for (const char *cam : {"/left_bg.y4m", "/right_bg.y4m"}) {
			const Frame f = readFrame(o.outDir + cam, 0);
			for (int r = 0; r < f.h; ++r)
				for (int c = 0; c < f.w; ++c) {
					double h, s, v;
					f.hsv(c, r, &h, &s, &v);
					for (int k = 0; k < 3; ++k)
						inside[p][k] += inBox(kGenericBox[k], h, s, v) ? 1 : 0;
				}
		}
	}
	for (int k = 0; k < 3; ++k) {
		// Each class gets regions of hundreds of pixels in its own box (two per camera pair).
		EXPECT_GT(inside[1][k], inside[0][k] + 400) << "class " << k;
	}
}

TEST(SynthHostile, SleeveFoldsAndGloveShapeChangeWhatShows)
{
	// Same poses, same cameras: folds hide part of the balls; the glove's outline changes.
	long px[3][6] = {};
	for (int v = 0; v < 3; ++v) {
		SynthOptions o = smallTake(tmpDir("fold" + std::to_string(v)), 6, 2);
		o.frames = 4;
		o.motion = "reach";
		o.hostile.sleeveFolds = v == 1;
		o.hostile.irregularGlove = v == 2;
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		std::vector<std::string> h;
		const auto rows = readRows(o.outDir + "/truth.csv", &h);
		for (int m = 0; m < 6; ++m)
			for (const auto &r : rows)
				px[v][m] += static_cast<long>(r[static_cast<size_t>(colOf(h, std::string(kMarkerName[m]) + "_lpx"))] +
							      r[static_cast<size_t>(colOf(h, std::string(kMarkerName[m]) + "_rpx"))]);
	}
	long ball0 = 0, ball1 = 0;
	for (int m = 0; m < 6; ++m) {
		EXPECT_LE(px[1][m], px[0][m]) << kMarkerName[m] << ": folds only hide";
		EXPECT_GT(px[1][m], px[0][m] * 0.6) << kMarkerName[m] << ": and not most of a ball";
		if (m % 3 != 2) {
			ball0 += px[0][m];
			ball1 += px[1][m];
		} else {
			EXPECT_NE(px[2][m], px[0][m]) << "the glove is not a ball";
		}
	}
	EXPECT_LT(ball1, ball0 * 0.9) << "the shoulder and elbow balls lose part of their pixels to the folds";
}

TEST(SynthHostile, WhiteBalanceDriftMovesRedAndBlueApart)
{
	HostileOptions h;
	const Rgb wb{1.06, 1.0, 0.93};
	const Rgb same = whiteBalance(h, wb, 0, 1.234);
	EXPECT_EQ(same.r, wb.r);
	EXPECT_EQ(same.b, wb.b);
	h.awbDrift = 0.05;
	double lo = 1e9, hi = -1e9;
	for (int k = 0; k < 700; ++k) {
		const Rgb g = whiteBalance(h, wb, 1, k / 100.0);
		EXPECT_EQ(g.g, wb.g);
		EXPECT_NEAR((g.r / wb.r - 1), -(g.b / wb.b - 1), 1e-12);
		lo = std::min(lo, g.r / wb.r);
		hi = std::max(hi, g.r / wb.r);
	}
	EXPECT_NEAR(lo, 0.95, 1e-3);
	EXPECT_NEAR(hi, 1.05, 1e-3);
	EXPECT_NE(whiteBalance(h, wb, 0, 1.0).r, whiteBalance(h, wb, 1, 1.0).r);  // cameras out of step
}

TEST(SynthHostile, HostileTakesAreByteIdenticalRunAfterRun)
{
	std::string dir[3];
	for (int k = 0; k < 3; ++k) {
		SynthOptions o = smallTake(dir[k] = tmpDir("det" + std::to_string(k)), 6, 2);
		o.frames = 4;
		o.background = "coffee";
		o.hostile = hostilePreset();
		o.noise = kHostileNoise;
		o.exposureDrift = kHostileExposureDrift;
		o.seed = k == 2 ? 9 : 3;
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
	}
	int files = 0;
	for (const auto &e : fs::directory_iterator(dir[0])) {
		const std::string name = e.path().filename().string();
		EXPECT_EQ(mocapi::test::readFile(e.path().string()), mocapi::test::readFile(dir[1] + "/" + name)) << name;
		++files;
	}
	EXPECT_EQ(files, 10);
	EXPECT_NE(mocapi::test::readFile(dir[0] + "/left.y4m"), mocapi::test::readFile(dir[2] + "/left.y4m"));
	EXPECT_EQ(mocapi::test::readFile(dir[0] + "/truth.csv"), mocapi::test::readFile(dir[2] + "/truth.csv"));
}

TEST(SynthHostile, HostileSwitchSetsEveryOptionAndExplicitOnesWin)
{
	auto parse = [](std::vector<std::string> args, SynthOptions *o) {
		CLI::App app;
		app.add_option("--noise", o->noise);
		app.add_option("--exposure-drift", o->exposureDrift);
		HostileCli cli;
		addHostileOptions(app, o, &cli);
		std::vector<const char *> argv{"mocapi-synth"};
		for (const std::string &a : args)
			argv.push_back(a.c_str());
		app.parse(static_cast<int>(argv.size()), argv.data());
		applyHostile(app, o, cli);
	};
	SynthOptions plain, all, mixed;
	parse({}, &plain);
	EXPECT_EQ(plain.hostile.specular, 0);
	EXPECT_EQ(plain.hostile.jpegQuality, 0);
	EXPECT_EQ(plain.hostile.blurExposure, 0);
	EXPECT_FALSE(plain.hostile.genericBoxes);
	EXPECT_EQ(plain.noise, SynthOptions{}.noise);
	parse({"--hostile"}, &all);
	const HostileOptions p = hostilePreset();
	EXPECT_EQ(all.hostile.specular, p.specular);
	EXPECT_EQ(all.hostile.jpegQuality, p.jpegQuality);
	EXPECT_EQ(all.hostile.blurExposure, p.blurExposure);
	EXPECT_EQ(all.hostile.markerMm, 48);
	EXPECT_TRUE(all.hostile.genericBoxes && all.hostile.backdropPatches && all.hostile.sleeveFolds &&
		    all.hostile.irregularGlove);
	EXPECT_EQ(all.noise, kHostileNoise);
	EXPECT_EQ(all.exposureDrift, kHostileExposureDrift);
	parse({"--hostile", "--jpeg", "0", "--noise", "1", "--marker-mm", "40"}, &mixed);
	EXPECT_EQ(mixed.hostile.jpegQuality, 0);
	EXPECT_EQ(mixed.noise, 1);
	EXPECT_EQ(mixed.hostile.markerMm, 40);
	EXPECT_EQ(mixed.hostile.specular, p.specular);
	EXPECT_EQ(mixed.exposureDrift, kHostileExposureDrift);
}
