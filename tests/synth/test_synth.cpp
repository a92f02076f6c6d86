// mocapi-synth takes: determinism, file formats, truth consistency, calibration points.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "camera.hpp"
#include "render.hpp"
#include "small_take.hpp"
#include "take.hpp"
#include "support/files.hpp"
#include "support/report.hpp"
#include "support/temp_dir.hpp"

using namespace mocapi::synth;
using mocapi::test::smallTake;
namespace fs = std::filesystem;

namespace {

std::string tmp(const std::string &name)
{
	const std::string d = mocapi::test::tempPath("synth_" + name).string();
	fs::remove_all(d);
	return d;
}

struct Csv {
	std::vector<std::string> header;
	std::vector<std::vector<double>> rows;
	int col(const std::string &n) const
	{
		for (size_t i = 0; i < header.size(); ++i)
			if (header[i] == n)
				return static_cast<int>(i);
		return -1;
	}
};

Csv readCsv(const std::string &path)
{
	Csv c;
	std::ifstream in(path);
	std::string line;
	std::getline(in, line);
	std::stringstream hs(line);
	for (std::string f; std::getline(hs, f, ',');)
		c.header.push_back(f);
	while (std::getline(in, line)) {
		std::stringstream ls(line);
		std::vector<double> r;
		for (std::string f; std::getline(ls, f, ',');)
			r.push_back(std::stod(f));
		c.rows.push_back(r);
	}
	return c;
}

struct Y4m {
	std::string header;
	int w = 0, h = 0;
	bool c422 = true;
	std::vector<std::string> frames;  // raw planes per frame
	bool ok = false;
};

Y4m readY4m(const std::string &path)
{
	Y4m y;
	const std::string s = mocapi::test::readFile(path);
	const size_t nl = s.find('\n');
	if (nl == std::string::npos)
		return y;
	y.header = s.substr(0, nl);
	std::istringstream hs(y.header);
	std::string tok;
	hs >> tok;
	if (tok != "YUV4MPEG2")
		return y;
	std::string chroma = "420jpeg";
	while (hs >> tok) {
		if (tok[0] == 'W')
			y.w = std::stoi(tok.substr(1));
		else if (tok[0] == 'H')
			y.h = std::stoi(tok.substr(1));
		else if (tok[0] == 'C')
			chroma = tok.substr(1);
	}
	y.c422 = chroma == "422";
	const size_t cw = static_cast<size_t>(y.w + 1) / 2;
	const size_t ch = y.c422 ? static_cast<size_t>(y.h) : static_cast<size_t>(y.h + 1) / 2;
	const size_t fb = static_cast<size_t>(y.w) * static_cast<size_t>(y.h) + 2 * cw * ch;
	size_t p = nl + 1;
	while (p < s.size()) {
		if (s.compare(p, 6, "FRAME\n") != 0 || p + 6 + fb > s.size())
			return y;
		y.frames.push_back(s.substr(p + 6, fb));
		p += 6 + fb;
	}
	y.ok = true;
	return y;
}

// HSV of pixel (c, r) of a frame.
void pixelHsv(const Y4m &y, int k, int c, int r, double *h, double *s, double *v)
{
	const std::string &f = y.frames[static_cast<size_t>(k)];
	const size_t cw = static_cast<size_t>(y.w + 1) / 2;
	const size_t ch = y.c422 ? static_cast<size_t>(y.h) : static_cast<size_t>(y.h + 1) / 2;
	const size_t ys = static_cast<size_t>(y.w) * static_cast<size_t>(y.h);
	const size_t ci = static_cast<size_t>(y.c422 ? r : r / 2) * cw + static_cast<size_t>(c / 2);
	const auto Y = static_cast<uint8_t>(f[static_cast<size_t>(r) * static_cast<size_t>(y.w) + static_cast<size_t>(c)]);
	const auto U = static_cast<uint8_t>(f[ys + ci]);
	const auto V = static_cast<uint8_t>(f[ys + cw * ch + ci]);
	yuvToHsv(Y, U, V, h, s, v);
}

struct Range {
	double a = 0, b = 0;
	bool hue = false;
	bool contains(double x) const
	{
		if (hue && a > b)
			return x >= a || x <= b;
		return x >= a && x <= b;
	}
};

// mocapi.conf -> {section: {key: range}}
std::map<std::string, std::map<std::string, Range>> readConf(const std::string &path, std::string *body)
{
	std::map<std::string, std::map<std::string, Range>> out;
	std::ifstream in(path);
	std::string line, sec;
	while (std::getline(in, line)) {
		if (line.empty() || line[0] == '#')
			continue;
		if (line[0] == '[') {
			sec = line.substr(1, line.find(']') - 1);
			continue;
		}
		const size_t eq = line.find(" = ");
		if (eq == std::string::npos)
			continue;
		const std::string key = line.substr(0, eq), val = line.substr(eq + 3);
		if (sec == "body") {
			*body += key + "=" + val + ";";
			continue;
		}
		const size_t dots = val.find("..");
		Range r;
		r.a = std::stod(val.substr(0, dots));
		r.b = std::stod(val.substr(dots + 2));
		r.hue = key == "hue";
		out[sec][key] = r;
	}
	return out;
}

} // namespace

TEST(SynthTake, SameSeedIsByteIdenticalOtherSeedIsNot)
{
	const std::string a = tmp("det_a"), b = tmp("det_b"), c = tmp("det_c");
	std::string err;
	SynthOptions o = smallTake(a);
	o.motion = "cross";
	ASSERT_TRUE(writeTake(o, &err)) << err;
	o.outDir = b;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	o.outDir = c;
	o.seed = 2;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	int files = 0;
	for (const auto &e : fs::directory_iterator(a)) {
		const std::string name = e.path().filename().string();
		EXPECT_EQ(mocapi::test::readFile(e.path().string()), mocapi::test::readFile(b + "/" + name)) << name;
		++files;
	}
	EXPECT_EQ(files, 10);  // 2 y4m, 2 bg y4m, 2 ts, calib_points, conf, truth, truth_calib
	EXPECT_NE(mocapi::test::readFile(a + "/left.y4m"), mocapi::test::readFile(c + "/left.y4m"));
	EXPECT_NE(mocapi::test::readFile(a + "/calib_points.csv"), mocapi::test::readFile(c + "/calib_points.csv"));
	// Truth does not depend on the noise seed.
	EXPECT_EQ(mocapi::test::readFile(a + "/truth.csv"), mocapi::test::readFile(c + "/truth.csv"));
}

TEST(SynthTake, Y4mHeadersFramesAndTimestamps)
{
	for (const auto chroma : {mocapi::fw::Y4mChroma::k422, mocapi::fw::Y4mChroma::k420jpeg}) {
		const std::string d = tmp(chroma == mocapi::fw::Y4mChroma::k422 ? "y4m422" : "y4m420");
		SynthOptions o = smallTake(d);
		o.width = 161;  // odd width: chroma planes have ceil(w/2) samples
		o.height = 121;
		o.focal = 138;
		o.chroma = chroma;
		o.fps = 30;
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		const char *tag = chroma == mocapi::fw::Y4mChroma::k422 ? "C422" : "C420jpeg";
		for (const char *cam : {"left", "right"}) {
			const Y4m y = readY4m(d + "/" + cam + ".y4m");
			ASSERT_TRUE(y.ok) << cam;
			EXPECT_EQ(y.header, std::string("YUV4MPEG2 W161 H121 F30:1 Ip A1:1 ") + tag);
			EXPECT_EQ(y.frames.size(), 8u);
			const Y4m bg = readY4m(d + "/" + cam + "_bg.y4m");
			ASSERT_TRUE(bg.ok);
			EXPECT_EQ(bg.header, y.header);
			EXPECT_EQ(bg.frames.size(), 3u);
			std::ifstream ts(d + "/" + cam + ".ts");
			long long t, n = 0;
			while (ts >> t) {
				EXPECT_EQ(t, std::llround(n * 1e6 / 30.0));
				++n;
			}
			EXPECT_EQ(n, 8);
			// Limited range luma.
			for (int k = 0; k < 8; ++k)
				for (int i = 0; i < y.w * y.h; ++i) {
					const auto v = static_cast<uint8_t>(y.frames[static_cast<size_t>(k)][static_cast<size_t>(i)]);
					ASSERT_GE(v, 16);
					ASSERT_LE(v, 235);
				}
		}
	}
}

TEST(SynthTake, TruthMarkersProjectOntoTheirColourBlobs)
{
	const std::string d = tmp("truth");
	for (const char *motion : {"spread", "cross"}) {
		SynthOptions o = smallTake(d);
		o.motion = motion;
		o.width = 640;  // full size: shoulder and elbow balls cover ~150 px
		o.height = 480;
		o.focal = 550;
		o.frames = 12;
		o.fps = 6;  // 2 s of motion in 12 frames
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		mocapi::fw::Calibration cal;
		ASSERT_TRUE(readTruthCalib(d + "/truth_calib.txt", &cal, &err)) << err;
		std::string body;
		const auto conf = readConf(d + "/mocapi.conf", &body);
		EXPECT_EQ(body, "left=+x;rest=0,-1,0;");
		const Csv truth = readCsv(d + "/truth.csv");
		ASSERT_EQ(truth.rows.size(), 12u);
		ASSERT_EQ(truth.header.size(), 2u + 6 * 5 + 4 * 4);
		const Y4m img[2] = {readY4m(d + "/left.y4m"), readY4m(d + "/right.y4m")};
		const char *cls[3] = {"marker.shoulder", "marker.elbow", "marker.hand"};
		int checked = 0, centreHits = 0;
		for (size_t k = 0; k < truth.rows.size(); ++k)
			for (int m = 0; m < kMarkers; ++m) {
				const std::string n = kMarkerName[m];
				const double X[3] = {truth.rows[k][static_cast<size_t>(truth.col(n + "_x"))],
						     truth.rows[k][static_cast<size_t>(truth.col(n + "_y"))],
						     truth.rows[k][static_cast<size_t>(truth.col(n + "_z"))]};
				for (int c = 0; c < 2; ++c) {
					const double px = truth.rows[k][static_cast<size_t>(truth.col(n + (c == 0 ? "_lpx" : "_rpx")))];
					if (px < 40)
						continue;
					mocapi::fw::Pixel p;
					ASSERT_TRUE(mocapi::fw::project(cal.cam[c], X, &p));
					const auto &r = conf.at(cls[m % 3]);
					// Apparent radius: project a point one marker radius away across the view.
					const double R = m % 3 == 2 ? 45.0 : 25.0;
					const double X2[3] = {X[0] + R, X[1], X[2]};
					mocapi::fw::Pixel p2;
					ASSERT_TRUE(mocapi::fw::project(cal.cam[c], X2, &p2));
					const double rpx = std::hypot(p2.u - p.u, p2.v - p.v);
					const double win = 1.25 * rpx + 1.5;
					int inRange = 0;
					double su = 0, sv = 0;
					const int u0 = static_cast<int>(std::lround(p.u)), v0 = static_cast<int>(std::lround(p.v));
					const int wi = static_cast<int>(win) + 1;
					for (int dv = -wi; dv <= wi; ++dv)
						for (int du = -wi; du <= wi; ++du) {
							const int u = u0 + du, v = v0 + dv;
							if (u < 0 || v < 0 || u >= img[c].w || v >= img[c].h ||
							    std::hypot(u - p.u, v - p.v) > win)
								continue;
							double h, sat, val;
							pixelHsv(img[c], static_cast<int>(k), u, v, &h, &sat, &val);
							const bool in = r.at("hue").contains(h) && r.at("saturation").contains(sat) &&
									r.at("value").contains(val);
							inRange += in;
							su += in * u;
							sv += in * v;
							if (du == 0 && dv == 0)
								centreHits += in;
						}
					// Most of the marker's visible pixels carry its class colour, and their
					// centroid is close to the projected true centre (occluders shift it a little).
					EXPECT_GE(inRange, 0.6 * px) << motion << " frame " << k << " " << n << " cam " << c;
					ASSERT_GT(inRange, 0);
					EXPECT_LT(std::hypot(su / inRange - p.u, sv / inRange - p.v), 0.75 * rpx)
						<< motion << " frame " << k << " " << n << " cam " << c;
					++checked;
				}
			}
		EXPECT_GT(checked, 100);
		// The centre pixel itself is often covered by a limb leaving the ball towards the camera.
		EXPECT_GT(centreHits, checked * 4 / 10) << motion;
	}
}

TEST(SynthTake, TruthJointsAndBonesAreConsistent)
{
	const std::string d = tmp("joints");
	SynthOptions o = smallTake(d);
	o.motion = "wave";
	o.fps = 4;
	std::string err;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	const Csv t = readCsv(d + "/truth.csv");
	auto v = [&](size_t k, const std::string &n) {
		return V3{t.rows[k][static_cast<size_t>(t.col(n + "_x"))], t.rows[k][static_cast<size_t>(t.col(n + "_y"))],
			  t.rows[k][static_cast<size_t>(t.col(n + "_z"))]};
	};
	auto q = [&](size_t k, const std::string &n) {
		return Quat{t.rows[k][static_cast<size_t>(t.col(n + "_w"))], t.rows[k][static_cast<size_t>(t.col(n + "_x"))],
			    t.rows[k][static_cast<size_t>(t.col(n + "_y"))], t.rows[k][static_cast<size_t>(t.col(n + "_z"))]};
	};
	const V3 rest{0, -1, 0};
	for (size_t k = 0; k < t.rows.size(); ++k) {
		EXPECT_EQ(t.rows[k][0], static_cast<double>(k));
		for (const char *s : {"l", "r"}) {
			const std::string p = s;
			const V3 sh = v(k, p + "_shoulder"), el = v(k, p + "_elbow"), hd = v(k, p + "_hand");
			EXPECT_NEAR(norm(el - sh), 280, 0.01);
			EXPECT_NEAR(norm(hd - el), 290, 0.01);
			const Quat up = q(k, p + "_upper"), fo = q(k, p + "_fore");
			EXPECT_NEAR(up.w * up.w + up.x * up.x + up.y * up.y + up.z * up.z, 1.0, 1e-6);
			const V3 ru = rotate(up, rest), dir = normalize(el - sh);
			EXPECT_NEAR(norm(ru - dir), 0, 1e-5);
			// fore is relative to upper: upper * fore applied to rest gives the world forearm direction.
			const V3 rf = rotate(up * fo, rest), fdir = normalize(hd - el);
			EXPECT_NEAR(norm(rf - fdir), 0, 1e-5);
			// Shortest arcs from rest have no twist about the rest axis (y component zero).
			EXPECT_NEAR(up.y, 0, 1e-7);
			EXPECT_NEAR(fo.y, 0, 1e-7);
		}
		// The actor's left arm is on +x.
		EXPECT_GT(v(k, "l_shoulder").x, 0);
		EXPECT_LT(v(k, "r_shoulder").x, 0);
	}
}

TEST(SynthTake, CalibrationPointsMatchTrueCameras)
{
	for (int n : {8, 24, 40}) {
		const std::string d = tmp("calib" + std::to_string(n));
		SynthOptions o = smallTake(d);
		o.frames = 1;
		o.calibPoints = n;
		if (n == 24) {  // full size once; the others at 320x240 (same field of view)
			o.width = 640;
			o.height = 480;
			o.focal = 550;
		}
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		mocapi::fw::Calibration cal;
		ASSERT_TRUE(readTruthCalib(d + "/truth_calib.txt", &cal, &err)) << err;
		for (const auto &c : cal.cam) {
			EXPECT_EQ(c.cx, (o.width - 1) / 2.0);
			EXPECT_EQ(c.cy, (o.height - 1) / 2.0);
			EXPECT_EQ(c.scale, o.focal);
			EXPECT_LT(c.k1, 0);  // mild barrel by default
		}
		const Csv pts = readCsv(d + "/calib_points.csv");
		ASSERT_EQ(pts.header, (std::vector<std::string>{"x", "y", "z", "left_u", "left_v", "right_u", "right_v"}));
		ASSERT_EQ(pts.rows.size(), static_cast<size_t>(n));
		double ss = 0, lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
		int cnt = 0;
		for (const auto &r : pts.rows) {
			for (int i = 0; i < 3; ++i)
				lo[i] = std::min(lo[i], r[static_cast<size_t>(i)]), hi[i] = std::max(hi[i], r[static_cast<size_t>(i)]);
			for (int c = 0; c < 2; ++c) {
				mocapi::fw::Pixel p;
				ASSERT_TRUE(mocapi::fw::project(cal.cam[c], r.data(), &p));
				const double du = r[static_cast<size_t>(3 + 2 * c)] - p.u, dv = r[static_cast<size_t>(4 + 2 * c)] - p.v;
				EXPECT_LT(std::fabs(du), 5 * 0.3);
				EXPECT_LT(std::fabs(dv), 5 * 0.3);
				ss += du * du + dv * dv;
				cnt += 2;
				EXPECT_GT(p.u, 0);
				EXPECT_LT(p.u, o.width - 1);
				EXPECT_GT(p.v, 0);
				EXPECT_LT(p.v, o.height - 1);
			}
		}
		const double rms = std::sqrt(ss / cnt);
		EXPECT_GT(rms, n >= 24 ? 0.2 : 0.12) << n;
		EXPECT_LT(rms, n >= 24 ? 0.4 : 0.5) << n;
		// Spread through the working volume, not planar.
		EXPECT_GT(hi[0] - lo[0], 600);
		EXPECT_GT(hi[1] - lo[1], 500);
		EXPECT_GT(hi[2] - lo[2], 300);
	}
}

TEST(SynthTake, TrueCamerasMatchTheirConstruction)
{
	const SynthCamera c = SynthCamera::lookAt("left", 640, 480, 550, {-500, 60, 1800}, {0, -40, 0}, -0.02, 0);
	// The look-at target lands on the principal point; a point 1 px to the right in the
	// camera's image plane at depth Z is 1/550 * Z mm along the camera's right axis.
	mocapi::fw::Pixel p;
	const double T[3] = {0, -40, 0};
	ASSERT_TRUE(mocapi::fw::projectUndistorted(c.calib, T, &p));
	EXPECT_NEAR(p.u, 319.5, 1e-9);
	EXPECT_NEAR(p.v, 239.5, 1e-9);
	// rayDir inverts project (distortion included) to < 1e-6 px.
	for (double u : {3.0, 100.25, 500.5, 636.0})
		for (double v : {2.0, 240.0, 477.5}) {
			const V3 d = c.rayDir(u, v);
			const V3 X = c.centre + d * 2000.0;
			const double x[3] = {X.x, X.y, X.z};
			ASSERT_TRUE(mocapi::fw::project(c.calib, x, &p));
			EXPECT_NEAR(p.u, u, 1e-6);
			EXPECT_NEAR(p.v, v, 1e-6);
		}
	// Barrel distortion of a few pixels at the corners.
	const mocapi::fw::Pixel corner = mocapi::fw::distort(c.calib, {0, 0});
	const double shift = std::hypot(corner.u, corner.v);
	EXPECT_GT(shift, 2.0);
	EXPECT_LT(shift, 8.0);
}

TEST(SynthTake, BackgroundFramesShowTheEmptySceneAtFrameZeroExposure)
{
	const std::string d = tmp("bg");
	SynthOptions o = smallTake(d);
	o.exposureDrift = 0.2;
	o.exposurePeriod = 8 / 60.0 * 2;  // half a cycle over the 8 frames
	std::string err;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	const Y4m bg = readY4m(d + "/left_bg.y4m"), y = readY4m(d + "/left.y4m");
	ASSERT_TRUE(bg.ok && y.ok);
	auto meanTopLeft = [](const std::string &f, int w) {
		double s = 0;
		for (int r = 0; r < 30; ++r)
			for (int c = 0; c < 30; ++c)
				s += static_cast<uint8_t>(f[static_cast<size_t>(r * w + c)]);
		return s / 900;
	};
	const double b0 = meanTopLeft(bg.frames[0], bg.w), b2 = meanTopLeft(bg.frames[2], bg.w);
	const double f0 = meanTopLeft(y.frames[0], y.w), f2 = meanTopLeft(y.frames[2], y.w);
	EXPECT_NEAR(b0, f0, 0.5);  // same exposure as frame 0, only noise differs
	EXPECT_NEAR(b0, b2, 0.5);
	EXPECT_NE(bg.frames[0], bg.frames[1]);  // fresh noise per frame
	EXPECT_GT(f2, f0 + 3);  // the exposure drifts up over the first frames
	// The actor is absent from the background: the centre of the image differs.
	int diff = 0;
	for (int r = y.h / 3; r < 2 * y.h / 3; ++r)
		for (int c = y.w / 3; c < 2 * y.w / 3; ++c) {
			const size_t i = static_cast<size_t>(r * y.w + c);
			diff += std::abs(static_cast<uint8_t>(y.frames[0][i]) - static_cast<uint8_t>(bg.frames[0][i])) > 20;
		}
	EXPECT_GT(diff, 500);
}

TEST(SynthTake, PhotoBackdropAndBvhDrive)
{
	const std::string d = tmp("photo");
	SynthOptions o = smallTake(d);
	o.background = "coffee";
	o.bvh = "005_02";
	o.bvhStart = 50;
	std::string err;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	const Y4m bg = readY4m(d + "/right_bg.y4m");
	ASSERT_TRUE(bg.ok);
	// A photo: chroma varies across the frame (the procedural wall is nearly uniform beige).
	const std::string &f = bg.frames[0];
	const size_t ys = static_cast<size_t>(bg.w * bg.h);
	int lo = 255, hi = 0;
	for (size_t i = ys; i < f.size(); ++i) {
		lo = std::min(lo, static_cast<int>(static_cast<uint8_t>(f[i])));
		hi = std::max(hi, static_cast<int>(static_cast<uint8_t>(f[i])));
	}
	EXPECT_GT(hi - lo, 40);
	const Csv t = readCsv(d + "/truth.csv");
	EXPECT_EQ(t.rows.size(), 8u);
	EXPECT_FALSE(writeTake([&] { SynthOptions p = o; p.bvh = "nope"; return p; }(), &err));
	EXPECT_FALSE(writeTake([&] { SynthOptions p = o; p.bvh.clear(); p.background = "nope"; return p; }(), &err));
}

TEST(SynthTake, ConfRangesAreDisjointAndHoldTheMarkerColours)
{
	const std::string d = tmp("conf");
	SynthOptions o = smallTake(d);
	o.motion = "reach";
	std::string err;
	ASSERT_TRUE(writeTake(o, &err)) << err;
	std::string body;
	const auto conf = readConf(d + "/mocapi.conf", &body);
	ASSERT_EQ(conf.size(), 3u);
	const MarkerColours mc;
	const int *col[3] = {mc.shoulder, mc.elbow, mc.hand};
	const char *cls[3] = {"marker.shoulder", "marker.elbow", "marker.hand"};
	for (int k = 0; k < 3; ++k) {
		double h, s, v;
		rgbToHsv(col[k][0], col[k][1], col[k][2], &h, &s, &v);
		EXPECT_TRUE(conf.at(cls[k]).at("hue").contains(h)) << cls[k];
		// Neither of the other classes' hues is inside this range.
		for (int j = 0; j < 3; ++j)
			if (j != k) {
				double hj, sj, vj;
				rgbToHsv(col[j][0], col[j][1], col[j][2], &hj, &sj, &vj);
				EXPECT_FALSE(conf.at(cls[k]).at("hue").contains(hj)) << cls[k] << " vs " << cls[j];
			}
		// The clothing (neutral grey) falls outside by saturation.
		EXPECT_GT(conf.at(cls[k]).at("saturation").a, 15) << cls[k];
	}
}

TEST(SynthTake, CompactCalibrationObjectsAndDifferingLenses)
{
	for (const char *object : {"box8", "box24"}) {
		const std::string d = tmp(object);
		SynthOptions o = smallTake(d);
		o.width = 640;
		o.height = 480;
		o.focal = 550;
		o.frames = 1;
		o.camDistance = 2000;
		o.calibObject = object;
		o.k1 = -0.15;
		o.k1Right = -0.08;
		o.k2 = 0.02;
		o.principalOffset[0][0] = 12;
		o.principalOffset[1][1] = -9;
		o.rollDeg[0] = 2;
		o.camHeightRight = 150;
		std::string err;
		ASSERT_TRUE(writeTake(o, &err)) << err;
		mocapi::fw::Calibration cal;
		ASSERT_TRUE(readTruthCalib(d + "/truth_calib.txt", &cal, &err)) << err;
		EXPECT_EQ(cal.cam[0].k1, -0.15);
		EXPECT_EQ(cal.cam[1].k1, -0.08);
		EXPECT_EQ(cal.cam[1].k2, 0.02);
		EXPECT_EQ(cal.cam[0].cx, 319.5 + 12);
		EXPECT_EQ(cal.cam[1].cy, 239.5 - 9);
		double C[3];
		ASSERT_TRUE(mocapi::fw::cameraCentre(cal.cam[1], C));
		EXPECT_NEAR(C[1], 150, 1e-6);
		ASSERT_TRUE(mocapi::fw::cameraCentre(cal.cam[0], C));
		EXPECT_NEAR(C[1], 60, 1e-6);
		// No calib.txt from the truth: the user calibrates.
		EXPECT_FALSE(fs::exists(d + "/calib.txt"));
		const Csv pts = readCsv(d + "/calib_points.csv");
		const size_t n = std::string(object) == "box8" ? 8 : 24;
		ASSERT_EQ(pts.rows.size(), n);
		double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
		std::vector<mocapi::fw::Pixel> px[2];
		for (const auto &r : pts.rows) {
			for (int i = 0; i < 3; ++i)
				lo[i] = std::min(lo[i], r[static_cast<size_t>(i)]), hi[i] = std::max(hi[i], r[static_cast<size_t>(i)]);
			for (int c = 0; c < 2; ++c) {
				px[c].push_back({r[static_cast<size_t>(3 + 2 * c)], r[static_cast<size_t>(4 + 2 * c)]});
				mocapi::fw::Pixel p;
				ASSERT_TRUE(mocapi::fw::project(cal.cam[c], r.data(), &p));
				EXPECT_LT(std::hypot(p.u - px[c].back().u, p.v - px[c].back().v), 2.0);
			}
		}
		EXPECT_DOUBLE_EQ(hi[0] - lo[0], 900);
		EXPECT_DOUBLE_EQ(hi[1] - lo[1], 700);
		EXPECT_DOUBLE_EQ(hi[2] - lo[2], 400);
		for (int c = 0; c < 2; ++c) {
			const double share = mocapi::fw::hullArea(px[c]) / (640.0 * 480.0);
			mocapi::test::report("[ numbers  ] %s at 2 m, camera %d: hull %.1f %% of the image\n", object, c, 100 * share);
			EXPECT_GT(share, 0.10);
			EXPECT_LT(share, 0.25);
		}
	}
}

TEST(SynthTake, LensRandomDrawsRealisticDifferingLenses)
{
	SynthOptions o;
	o.lensRandom = 3;
	CameraSpec a[2], b[2];
	V3 ca[2], cb[2];
	cameraSpecs(o, a, ca);
	cameraSpecs(o, b, cb);
	for (int c = 0; c < 2; ++c) {
		EXPECT_EQ(a[c].k1, b[c].k1);  // deterministic
		EXPECT_LE(a[c].k1, -0.03);
		EXPECT_GE(a[c].k1, -0.2);
		EXPECT_LE(std::fabs(a[c].k2), 0.6 * std::fabs(a[c].k1));
		EXPECT_LE(std::fabs(a[c].principalDx), 0.03 * 640);
		EXPECT_LE(std::fabs(a[c].principalDy), 0.03 * 480);
		EXPECT_NEAR(a[c].focal, 550, 0.06 * 550);
	}
	EXPECT_NE(a[0].k1, a[1].k1);
	// Across seeds the draws cover the range, strong lenses included.
	double lo = 0, hi = -1;
	for (uint64_t s = 1; s <= 40; ++s) {
		o.lensRandom = s;
		cameraSpecs(o, a, ca);
		for (const auto &sp : a)
			lo = std::min(lo, sp.k1), hi = std::max(hi, sp.k1);
	}
	EXPECT_LT(lo, -0.17);
	EXPECT_GT(hi, -0.06);
	// Without it the defaults are today's lens (the default take stays byte-identical).
	o.lensRandom = 0;
	cameraSpecs(o, a, ca);
	for (const auto &sp : a) {
		EXPECT_EQ(sp.k1, -0.02);
		EXPECT_EQ(sp.k2, 0.0);
		EXPECT_EQ(sp.principalDx, 0.0);
		EXPECT_EQ(sp.focal, 550.0);
	}
}
