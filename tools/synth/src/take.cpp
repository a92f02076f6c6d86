#include "take.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "camera.hpp"
#include "motion.hpp"
#include "render.hpp"

#ifndef MOCAPI_SYNTH_DATA_DIR
#define MOCAPI_SYNTH_DATA_DIR "."
#endif

namespace mocapi::synth {

namespace fs = std::filesystem;

namespace {

// Per-class HSV histograms of fully covered marker pixels, used to write mocapi.conf.
struct HsvStats {
	double nominalHue = 0;
	std::array<long, 360> dh{};   // hue - nominal + 180, 1 degree bins
	std::array<long, 101> sat{};  // percent
	std::array<long, 101> val{};
	long count = 0;

	void add(double h, double s, double v)
	{
		double d = h - nominalHue;
		while (d < -180)
			d += 360;
		while (d >= 180)
			d -= 360;
		++dh[static_cast<size_t>(std::clamp(static_cast<int>(std::floor(d + 180)), 0, 359))];
		++sat[static_cast<size_t>(std::clamp(static_cast<int>(std::lround(s)), 0, 100))];
		++val[static_cast<size_t>(std::clamp(static_cast<int>(std::lround(v)), 0, 100))];
		++count;
	}
	template <size_t N>
	static void range(const std::array<long, N> &hist, long total, double lo, double hi, int *a, int *b)
	{
		long acc = 0;
		*a = 0;
		*b = static_cast<int>(N) - 1;
		bool haveA = false;
		for (size_t i = 0; i < N; ++i) {
			acc += hist[i];
			if (!haveA && acc > lo * total) {
				*a = static_cast<int>(i);
				haveA = true;
			}
			if (acc >= hi * total) {
				*b = static_cast<int>(i);
				break;
			}
		}
	}
};

std::string num(double x)
{
	char b[32];
	std::snprintf(b, sizeof b, "%d", static_cast<int>(std::lround(x)));
	return b;
}

bool writeConf(const std::string &path, const HsvStats st[3], const SynthOptions &opt, const Actor &actor)
{
	std::FILE *f = std::fopen(path.c_str(), "w");
	if (!f)
		return false;
	const char *names[3] = {"shoulder", "elbow", "hand"};
	if (opt.hostile.genericBoxes) {
		// As a user writes it by hand: a generic box per colour name and the balls' sizes
		// measured with a ruler (diameter / 2, whole millimetres).
		std::fprintf(f, "# Marker colours by name (light blue, pink, yellow), sizes measured with a ruler.\n");
		for (int k = 0; k < 3; ++k) {
			const HsvBox &b = kGenericBox[k];
			const double radius = k == 2 ? actor.gloveRadius : actor.markerRadius;
			std::fprintf(f, "\n[marker.%s]\nhue = %d..%d\nsaturation = %d..%d\nvalue = %d..%d\nradius_mm = %s\n",
				     names[k], b.h0, b.h1, b.s0, b.s1, b.v0, b.v1, num(radius).c_str());
		}
		std::fprintf(f, "\n[body]\nleft = +x\nrest = 0,-1,0\n");
		return std::fclose(f) == 0;
	}
	std::fprintf(f, "# Written by mocapi-synth (seed %llu). HSV ranges: 0.5..99.5 percentiles of the\n"
			"# rendered marker pixels over the whole take (both cameras), widened by a margin.\n",
		     static_cast<unsigned long long>(opt.seed));
	for (int k = 0; k < 3; ++k) {
		int h0, h1, s0, s1, v0, v1;
		if (st[k].count >= 50) {
			HsvStats::range(st[k].dh, st[k].count, 0.005, 0.995, &h0, &h1);
			HsvStats::range(st[k].sat, st[k].count, 0.005, 0.995, &s0, &s1);
			HsvStats::range(st[k].val, st[k].count, 0.005, 0.995, &v0, &v1);
			h0 -= 180 + 8;
			h1 -= 180 - 9;
			s0 -= 8;
			s1 += 8;
			v0 -= 10;
			v1 += 8;
		} else {
			// Too few pixels seen: generous defaults around the rendered albedo.
			h0 = -25, h1 = 25, s0 = 30, s1 = 100, v0 = 30, v1 = 100;
		}
		auto wrap = [](double h) {
			while (h < 0)
				h += 360;
			while (h >= 360)
				h -= 360;
			return h;
		};
		// The rendered ball radius, so the tracker expects the true apparent size.
		const double radius = k == 2 ? actor.gloveRadius : actor.markerRadius;
		std::fprintf(f, "\n[marker.%s]\nhue = %s..%s\nsaturation = %s..%s\nvalue = %s..%s\nradius_mm = %s\n",
			     names[k], num(wrap(st[k].nominalHue + h0)).c_str(),
			     num(wrap(st[k].nominalHue + h1)).c_str(), num(std::max(0, s0)).c_str(),
			     num(std::min(100, s1)).c_str(), num(std::max(0, v0)).c_str(),
			     num(std::min(100, v1)).c_str(), num(radius).c_str());
	}
	std::fprintf(f, "\n[body]\nleft = +x\nrest = 0,-1,0\n");
	return std::fclose(f) == 0;
}

// The points of a unit box, in the order the calibration objects take them: 8 corners, 12
// edge midpoints, then the face centres (the four sides first, then top and bottom).
std::vector<V3> unitBoxPoints()
{
	std::vector<V3> unit;  // in [0,1]^3
	for (int k = 0; k < 8; ++k)
		unit.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
	for (int axis = 0; axis < 3; ++axis)
		for (int k = 0; k < 4; ++k) {
			double c[3];
			c[axis] = 0.5;
			c[(axis + 1) % 3] = k & 1;
			c[(axis + 2) % 3] = (k >> 1) & 1;
			unit.push_back({c[0], c[1], c[2]});
		}
	const V3 faces[6] = {{0.5, 0.5, 1}, {0.5, 0.5, 0}, {1, 0.5, 0.5}, {0, 0.5, 0.5}, {0.5, 1, 0.5}, {0.5, 0, 0.5}};
	for (const V3 &f : faces)
		unit.push_back(f);
	return unit;
}

// True when p projects into both images at least 16 px inside their borders.
bool insideBothImages(const V3 &p, const SynthCamera cams[2])
{
	for (int c = 0; c < 2; ++c) {
		fw::Pixel px;
		const double X[3] = {p.x, p.y, p.z};
		if (!fw::project(cams[c].calib, X, &px) || px.u <= 15 || px.v <= 15 ||
		    px.u >= cams[c].width - 16 || px.v >= cams[c].height - 16)
			return false;
	}
	return true;
}

// Calibration object: a box frame of points (unitBoxPoints, then seeded random interior
// points), scaled about its centre until every point lies inside both images with a margin.
std::vector<V3> calibObject(int n, const SynthCamera cams[2], uint64_t seed)
{
	const V3 lo0{-560, -470, -260}, hi0{560, 430, 460};
	std::vector<V3> unit = unitBoxPoints();
	uint64_t s = seed ^ 0xca11b0a7ull;
	auto rnd = [&s]() {
		s = s * 6364136223846793005ull + 1442695040888963407ull;
		return ((s >> 11) & ((1ull << 53) - 1)) / double(1ull << 53);
	};
	while (static_cast<int>(unit.size()) < n)
		unit.push_back({rnd(), rnd(), rnd()});
	unit.resize(static_cast<size_t>(n));
	for (double k = 1.0; k > 0.2; k *= 0.95) {
		const V3 mid = (lo0 + hi0) * 0.5, half = (hi0 - lo0) * (0.5 * k);
		std::vector<V3> pts;
		bool ok = true;
		for (const V3 &u : unit) {
			const V3 p = mid + V3{(2 * u.x - 1) * half.x, (2 * u.y - 1) * half.y, (2 * u.z - 1) * half.z};
			ok = ok && insideBothImages(p, cams);
			pts.push_back(p);
		}
		if (ok)
			return pts;
	}
	return {};
}

// A compact calibration object: the first n of the box's corners, edge midpoints and side
// face centres (n = 8 or 24), at its nominal size; empty when a point falls outside either
// image (15 px margin), since a user's box does not shrink to fit.
std::vector<V3> compactCalibObject(int n, V3 size, V3 centre, const SynthCamera cams[2])
{
	std::vector<V3> unit = unitBoxPoints();
	unit.resize(static_cast<size_t>(n));
	std::vector<V3> pts;
	for (const V3 &u : unit) {
		const V3 p = centre + V3{(u.x - 0.5) * size.x, (u.y - 0.5) * size.y, (u.z - 0.5) * size.z};
		if (!insideBothImages(p, cams))
			return {};
		pts.push_back(p);
	}
	return pts;
}

double gaussPair(uint64_t *s)
{
	// Box-Muller from a 64-bit LCG; used for the few calibration-point noise samples.
	auto u = [s]() {
		*s = *s * 6364136223846793005ull + 1442695040888963407ull;
		return (((*s >> 11) & ((1ull << 53) - 1)) + 0.5) / double(1ull << 53);
	};
	const double a = u(), b = u();
	return std::sqrt(-2 * std::log(a)) * std::cos(2 * M_PI * b);
}

uint64_t frameSeed(uint64_t seed, int cam, int frame, int kind)
{
	uint64_t x = seed * 0x9e3779b97f4a7c15ull ^ (static_cast<uint64_t>(cam) << 56) ^
		     (static_cast<uint64_t>(kind) << 48) ^ static_cast<uint64_t>(frame);
	x ^= x >> 29;
	x *= 0xbf58476d1ce4e5b9ull;
	return x ^ (x >> 32);
}

// Uniform in [0, 1) from a splitmix64 stream.
double uniform01(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	z ^= z >> 31;
	return (z >> 11) / double(1ull << 53);
}

// Slope of the radial map r -> r (1 + k1 r^2 + k2 r^4) (units of the focal length).
double radialSlope(double k1, double k2, double r)
{
	const double r2 = r * r;
	return 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2;
}

} // namespace

void cameraSpecs(const SynthOptions &opt, CameraSpec spec[2], V3 centre[2])
{
	for (int c = 0; c < 2; ++c) {
		CameraSpec &s = spec[c];
		const bool right = c == 1;
		s.focal = right && opt.focalRight ? *opt.focalRight : opt.focal;
		s.k1 = right && opt.k1Right ? *opt.k1Right : opt.k1;
		s.k2 = right && opt.k2Right ? *opt.k2Right : opt.k2;
		s.principalDx = opt.principalOffset[c][0];
		s.principalDy = opt.principalOffset[c][1];
		s.panDeg = opt.panDeg[c];
		s.rollDeg = opt.rollDeg[c];
		const double h = right && opt.camHeightRight ? *opt.camHeightRight : opt.camHeight;
		centre[c] = {(c == 0 ? -0.5 : 0.5) * opt.baseline, h, opt.camDistance};
	}
	if (opt.lensRandom == 0)
		return;
	// Webcam-like lenses, drawn per camera: barrel k1 in [-0.2, -0.03], k2 in [-0.4, 0.6] |k1|
	// (either sign, as real lens fits give), the principal point up to 3 % of the image size
	// off centre, the focal length within +-6 % of --focal. Draws whose radial map is not
	// clearly monotone out to the farthest corner (slope < 0.35) are drawn again.
	uint64_t st = opt.lensRandom * 0x2545f4914f6cdd1dull;
	for (int c = 0; c < 2; ++c) {
		CameraSpec &s = spec[c];
		for (int tries = 0; tries < 100; ++tries) {
			s.k1 = -0.03 - 0.17 * uniform01(&st);
			s.k2 = std::fabs(s.k1) * (-0.4 + 1.0 * uniform01(&st));
			s.principalDx = opt.width * 0.03 * (2 * uniform01(&st) - 1);
			s.principalDy = opt.height * 0.03 * (2 * uniform01(&st) - 1);
			s.focal = opt.focal * (0.94 + 0.12 * uniform01(&st));
			const double cx = (opt.width - 1) / 2.0 + s.principalDx, cy = (opt.height - 1) / 2.0 + s.principalDy;
			const double far = std::max(std::hypot(std::max(cx + 0.5, opt.width - 0.5 - cx), cy + 0.5),
						    std::hypot(std::max(cx + 0.5, opt.width - 0.5 - cx), opt.height - 0.5 - cy));
			// Barrel lenses pull the corner in: the undistorted radius is larger; check 20 % beyond.
			const double rMax = 1.2 * far / s.focal;
			bool ok = true;
			for (int i = 1; i <= 50 && ok; ++i)
				ok = radialSlope(s.k1, s.k2, rMax * i / 50) >= 0.35;
			if (ok)
				break;
		}
	}
}

std::string resolveBackground(const std::string &name)
{
	if (fs::exists(name))
		return name;
	for (const std::string &c : {std::string(MOCAPI_SYNTH_DATA_DIR) + "/backgrounds/" + name,
				     std::string(MOCAPI_SYNTH_DATA_DIR) + "/backgrounds/" + name + ".png"})
		if (fs::exists(c))
			return c;
	return "";
}

std::string resolveBvh(const std::string &name)
{
	if (fs::exists(name))
		return name;
	for (const std::string &c : {std::string(MOCAPI_SYNTH_DATA_DIR) + "/motions/" + name,
				     std::string(MOCAPI_SYNTH_DATA_DIR) + "/motions/" + name + ".bvh"})
		if (fs::exists(c))
			return c;
	return "";
}

double exposureGain(const SynthOptions &opt, int cam, double t)
{
	const double phase = cam == 0 ? 0.0 : 1.3;  // the two cameras' auto exposure is not in step
	return 1.0 + opt.exposureDrift * std::sin(2 * M_PI * t / opt.exposurePeriod + phase);
}

bool writeTake(const SynthOptions &opt, std::string *err, SynthStats *stats)
{
	const auto t0 = std::chrono::steady_clock::now();
	if (opt.width < 16 || opt.height < 16 || opt.frames < 1 || !(opt.fps > 0) || opt.calibPoints < 6) {
		*err = "bad size, frame count, fps or calibration point count";
		return false;
	}
	std::error_code ec;
	fs::create_directories(opt.outDir, ec);
	if (ec) {
		*err = "cannot create " + opt.outDir + ": " + ec.message();
		return false;
	}
	// Motion.
	std::unique_ptr<Motion> motion;
	if (!opt.bvh.empty()) {
		const std::string path = resolveBvh(opt.bvh);
		if (path.empty()) {
			*err = "BVH not found: " + opt.bvh;
			return false;
		}
		auto m = std::make_unique<BvhMotion>();
		if (!m->load(path, opt.bvhStart, err))
			return false;
		motion = std::move(m);
	} else {
		motion = makeParametricMotion(opt.motion);
		if (!motion) {
			*err = "unknown motion " + opt.motion;
			return false;
		}
	}
	// Cameras: left at -x (the viewer's left, the actor's right), both converging on the target.
	SynthCamera cams[2];
	{
		CameraSpec spec[2];
		V3 centre[2];
		cameraSpecs(opt, spec, centre);
		for (int c = 0; c < 2; ++c)
			cams[c] = SynthCamera::make(c == 0 ? "left" : "right", opt.width, opt.height, spec[c], centre[c],
						    opt.target);
	}
	// Static set.
	StaticScene scene;
	if (opt.background != "procedural") {
		const std::string path = resolveBackground(opt.background);
		if (path.empty()) {
			*err = "background not found: " + opt.background;
			return false;
		}
		if (!scene.loadPhoto(path, err))
			return false;
		double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
		for (const SynthCamera &c : cams)
			for (int k = 0; k <= 64; ++k) {
				const double a = k / 64.0;
				const double pu[4] = {a * (c.width - 1), a * (c.width - 1), -0.5, c.width - 0.5};
				const double pv[4] = {-0.5, c.height - 0.5, a * (c.height - 1), a * (c.height - 1)};
				for (int e = 0; e < 4; ++e) {
					const V3 d = c.rayDir(pu[e], pv[e]);
					const V3 x = c.centre + d * ((scene.wallZ - c.centre.z) / d.z);
					x0 = std::min(x0, x.x), x1 = std::max(x1, x.x);
					y0 = std::min(y0, x.y), y1 = std::max(y1, x.y);
				}
			}
		const double mx = 0.02 * (x1 - x0), my = 0.02 * (y1 - y0);
		scene.fitPhoto(x0 - mx, y0 - my, x1 + mx, y1 + my);
	}
	const HostileOptions &hs = opt.hostile;
	if (hs.blurSamples < 1 || hs.blurSamples % 2 == 0 || hs.blurExposure < 0 || !(hs.motionSpeed > 0) ||
	    hs.jpegQuality < 0 || hs.jpegQuality > 100 || !(hs.markerMm > 0) || !(hs.gloveMm > 0)) {
		*err = "bad hostile option (blur samples odd >= 1, exposure >= 0, speed > 0, JPEG quality 0..100, sizes > 0)";
		return false;
	}
	Light light;
	light.specular = hs.specular;
	light.shininess = hs.shininess;
	Actor actor;
	actor.markerRadius = hs.markerMm / 2;
	actor.gloveRadius = hs.gloveMm / 2;
	actor.irregularGlove = hs.irregularGlove;
	actor.sleeveFolds = hs.sleeveFolds;
	if (hs.backdropPatches)
		scene.patches = markerPatches(cams, *motion, actor, opt.frames / opt.fps, hs.motionSpeed, scene.wallZ);
	JpegRoundTrip jpeg;
	std::string jpegErr;
	Renderer rend[2] = {Renderer(cams[0], scene, light, opt.supersample),
			    Renderer(cams[1], scene, light, opt.supersample)};
	// Blur sub-frames away from t: edge supersampling at most 2 x 2 (the sub-frames average each other).
	std::unique_ptr<Renderer> subRend[2];
	if (hs.blurExposure > 0 && hs.blurSamples > 1)
		for (int c = 0; c < 2; ++c)
			subRend[c] = std::make_unique<Renderer>(cams[c], scene, light, std::min(2, opt.supersample));
	const std::string dir = opt.outDir + "/";
	if (!writeTruthCalib(dir + "truth_calib.txt", cams)) {
		*err = "cannot write truth_calib.txt";
		return false;
	}
	// Calibration points.
	{
		std::vector<V3> pts;
		if (opt.calibObject == "spread") {
			pts = calibObject(opt.calibPoints, cams, opt.seed);
		} else if (opt.calibObject == "box8" || opt.calibObject == "box24") {
			pts = compactCalibObject(opt.calibObject == "box8" ? 8 : 24, opt.calibBoxMm, opt.calibCentre, cams);
		} else {
			*err = "unknown calibration object " + opt.calibObject;
			return false;
		}
		if (pts.empty()) {
			*err = "calibration object does not fit the views";
			return false;
		}
		std::FILE *f = std::fopen((dir + "calib_points.csv").c_str(), "w");
		if (!f) {
			*err = "cannot write calib_points.csv";
			return false;
		}
		std::fprintf(f, "x,y,z,left_u,left_v,right_u,right_v\n");
		uint64_t s = opt.seed * 0x5851f42d4c957f2dull + 77;
		for (const V3 &p : pts) {
			std::fprintf(f, "%.3f,%.3f,%.3f", p.x, p.y, p.z);
			for (const SynthCamera &c : cams) {
				const double X[3] = {p.x, p.y, p.z};
				fw::Pixel px;
				(void)fw::project(c.calib, X, &px);
				const double nu = opt.calibNoise * gaussPair(&s), nv = opt.calibNoise * gaussPair(&s);
				std::fprintf(f, ",%.4f,%.4f", px.u + nu, px.v + nv);
			}
			std::fprintf(f, "\n");
		}
		if (std::fclose(f) != 0) {
			*err = "cannot write calib_points.csv";
			return false;
		}
	}
	const int fpsDen = std::fabs(opt.fps - std::round(opt.fps)) < 1e-9 ? 1 : 1000;
	const int fpsNum = static_cast<int>(std::lround(opt.fps * fpsDen));
	std::vector<Rgb> rad, blurSum, subRad;
	std::vector<int> ids, subIds;
	YuvFrame yuv;
	// Background frames: the empty set, exposure of frame 0.
	for (int c = 0; c < 2; ++c) {
		fw::Y4mWriter w;
		if (!w.open(dir + cams[c].name + "_bg.y4m", opt.width, opt.height, fpsNum, fpsDen, opt.chroma)) {
			*err = "cannot write " + cams[c].name + "_bg.y4m";
			return false;
		}
		rend[c].render(nullptr, &rad, &ids);
		for (int k = 0; k < opt.bgFrames; ++k) {
			develop(rad, opt.width, opt.height, exposureGain(opt, c, 0.0), whiteBalance(hs, opt.wb[c], c, 0.0),
				opt.noise, frameSeed(opt.seed, c, k, 1), opt.chroma, &yuv);
			if (hs.jpegQuality > 0 && !jpeg.run(&yuv, hs.jpegQuality, err))
				return false;
			if (!w.writeFrame(yuv.y.data(), yuv.width, yuv.u.data(), yuv.chromaWidth(), yuv.v.data(),
					  yuv.chromaWidth())) {
				*err = "write failed";
				return false;
			}
		}
		if (!w.close()) {
			*err = "write failed";
			return false;
		}
	}
	fw::Y4mWriter out[2];
	std::FILE *ts[2] = {nullptr, nullptr};
	for (int c = 0; c < 2; ++c) {
		if (!out[c].open(dir + cams[c].name + ".y4m", opt.width, opt.height, fpsNum, fpsDen, opt.chroma) ||
		    !(ts[c] = std::fopen((dir + cams[c].name + ".ts").c_str(), "w"))) {
			*err = "cannot write " + cams[c].name + ".y4m/.ts";
			if (ts[0])
				std::fclose(ts[0]);
			return false;
		}
	}
	std::FILE *truth = std::fopen((dir + "truth.csv").c_str(), "w");
	if (!truth) {
		*err = "cannot write truth.csv";
		return false;
	}
	std::fprintf(truth, "frame,t_us");
	for (const char *m : kMarkerName)
		std::fprintf(truth, ",%s_x,%s_y,%s_z,%s_lpx,%s_rpx", m, m, m, m, m);
	for (const char *j : {"l_upper", "l_fore", "r_upper", "r_fore"})
		std::fprintf(truth, ",%s_w,%s_x,%s_y,%s_z", j, j, j, j);
	std::fprintf(truth, "\n");

	const MarkerColours mc;
	HsvStats hsv[3];
	{
		const int *col[3] = {mc.shoulder, mc.elbow, mc.hand};
		for (int k = 0; k < 3; ++k) {
			double s, v;
			rgbToHsv(col[k][0], col[k][1], col[k][2], &hsv[k].nominalHue, &s, &v);
		}
	}
	const V3 rest{0, -1, 0};
	long edges = 0;
	bool ok = true;
	for (int k = 0; k < opt.frames && ok; ++k) {
		const double t = k / opt.fps;
		const long long tUs = std::llround(k * 1e6 / opt.fps);
		const ArmsPose pose = motion->at(t * hs.motionSpeed);
		const std::vector<Prim> prims = actor.build(pose);
		// Motion blur: the shutter stays open blurExposure around t; blurSamples poses over
		// that time, the middle one at t itself (its hits are the truth's pixel counts).
		const int nSub = hs.blurExposure > 0 ? hs.blurSamples : 1;
		std::vector<std::vector<Prim>> sub(static_cast<size_t>(nSub));
		for (int j = 0; j < nSub; ++j)
			if (j != nSub / 2)
				sub[static_cast<size_t>(j)] = actor.build(motion->at(
					(t + hs.blurExposure * ((j + 0.5) / nSub - 0.5)) * hs.motionSpeed));
		V3 m[kMarkers];
		actor.markers(pose, m);
		int px[2][kMarkers] = {};
		for (int c = 0; c < 2 && ok; ++c) {
			rend[c].render(&prims, &rad, &ids);
			edges += rend[c].edgePixels();
			if (nSub > 1) {
				blurSum = rad;
				for (int j = 0; j < nSub; ++j) {
					if (j == nSub / 2)
						continue;
					subRend[c]->render(&sub[static_cast<size_t>(j)], &subRad, &subIds);
					for (size_t i = 0; i < rad.size(); ++i) {
						blurSum[i].r += subRad[i].r;
						blurSum[i].g += subRad[i].g;
						blurSum[i].b += subRad[i].b;
					}
				}
				for (size_t i = 0; i < rad.size(); ++i)
					rad[i] = {blurSum[i].r / nSub, blurSum[i].g / nSub, blurSum[i].b / nSub};
			}
			develop(rad, opt.width, opt.height, exposureGain(opt, c, t), whiteBalance(hs, opt.wb[c], c, t),
				opt.noise, frameSeed(opt.seed, c, k, 0), opt.chroma, &yuv);
			if (hs.jpegQuality > 0 && !jpeg.run(&yuv, hs.jpegQuality, &jpegErr)) {
				ok = false;
				break;
			}
			const int w = opt.width, h = opt.height;
			const int ys = opt.chroma == fw::Y4mChroma::k422 ? 0 : 1;
			for (int r = 0; r < h; ++r)
				for (int cc = 0; cc < w; ++cc) {
					const size_t i = static_cast<size_t>(r) * static_cast<size_t>(w) + static_cast<size_t>(cc);
					const int id = ids[i];
					if (id < 0)
						continue;
					const int mk = prims[static_cast<size_t>(id)].id;
					if (mk < 0)
						continue;
					++px[c][mk];
					// Interior pixels only (all 8 neighbours the same primitive) feed the colour stats.
					if (r == 0 || cc == 0 || r == h - 1 || cc == w - 1)
						continue;
					bool inner = true;
					for (int dy = -1; dy <= 1 && inner; ++dy)
						for (int dx = -1; dx <= 1; ++dx)
							if (ids[i + static_cast<size_t>(dy * w + dx)] != id) {
								inner = false;
								break;
							}
					if (!inner)
						continue;
					const size_t ci = static_cast<size_t>(r >> ys) * static_cast<size_t>(yuv.chromaWidth()) +
							  static_cast<size_t>(cc >> 1);
					double hh, ss, vv;
					yuvToHsv(yuv.y[i], yuv.u[ci], yuv.v[ci], &hh, &ss, &vv);
					hsv[mk % 3].add(hh, ss, vv);
				}
			ok = out[c].writeFrame(yuv.y.data(), yuv.width, yuv.u.data(), yuv.chromaWidth(), yuv.v.data(),
					       yuv.chromaWidth()) &&
			     std::fprintf(ts[c], "%lld\n", tUs) > 0;
		}
		std::fprintf(truth, "%d,%lld", k, tUs);
		for (int i = 0; i < kMarkers; ++i)
			std::fprintf(truth, ",%.3f,%.3f,%.3f,%d,%d", m[i].x, m[i].y, m[i].z, px[0][i], px[1][i]);
		for (int s = 0; s < 2; ++s) {
			const V3 sh = m[3 * s], el = m[3 * s + 1], hd = m[3 * s + 2];
			const Quat up = shortestArc(rest, el - sh);
			const Quat fo = shortestArc(rest, rotate(conj(up), hd - el));
			for (const Quat &q : {up, fo})
				std::fprintf(truth, ",%.7f,%.7f,%.7f,%.7f", q.w, q.x, q.y, q.z);
		}
		std::fprintf(truth, "\n");
		if (!opt.quiet && (k % 50 == 49 || k == opt.frames - 1))
			std::fprintf(stderr, "\rmocapi-synth: frame %d/%d", k + 1, opt.frames);
	}
	if (!opt.quiet)
		std::fprintf(stderr, "\n");
	for (int c = 0; c < 2; ++c) {
		ok = out[c].close() && ok;
		ok = std::fclose(ts[c]) == 0 && ok;
	}
	ok = std::fclose(truth) == 0 && ok;
	if (!ok) {
		*err = jpegErr.empty() ? "write failed" : jpegErr;
		return false;
	}
	if (!writeConf(dir + "mocapi.conf", hsv, opt, actor)) {
		*err = "cannot write mocapi.conf";
		return false;
	}
	if (stats) {
		stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
		stats->edgePixels = edges;
	}
	return true;
}

} // namespace mocapi::synth
