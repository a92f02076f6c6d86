#include "support/synth_take.hpp"

#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <vector>

#include "calib/calibrate.hpp"

namespace mocapi::test {

namespace {

namespace fs = std::filesystem;

// The cache key names every field: a field added to SynthOptions or HostileOptions without
// a line below would let two different takes share a key. The sizes catch that on LP64.
#if defined(__LP64__)
static_assert(sizeof(synth::SynthOptions) == 656 && sizeof(synth::HostileOptions) == 96,
	      "a synth option was added or changed: name it in describeForCache()");
#endif

void line(std::string *s, const char *key, double v)
{
	char buf[64];
	std::snprintf(buf, sizeof buf, "%s=%.17g\n", key, v);
	*s += buf;
}

void line(std::string *s, const char *key, const std::string &v)
{
	*s += std::string(key) + "=" + v + "\n";
}

void line(std::string *s, const char *key, const std::optional<double> &v)
{
	if (v)
		line(s, key, *v);
	else
		line(s, key, std::string("unset"));
}

// Every option that changes the rendered frames, as text (outDir and quiet do not).
std::string describeForCache(const synth::SynthOptions &o)
{
	std::string s;
	line(&s, "width", o.width);
	line(&s, "height", o.height);
	line(&s, "frames", o.frames);
	line(&s, "fps", o.fps);
	line(&s, "motion", o.motion);
	line(&s, "bvh", o.bvh);
	line(&s, "bvhStart", o.bvhStart);
	line(&s, "background", o.background);
	line(&s, "focal", o.focal);
	line(&s, "camDistance", o.camDistance);
	line(&s, "baseline", o.baseline);
	line(&s, "camHeight", o.camHeight);
	line(&s, "target.x", o.target.x);
	line(&s, "target.y", o.target.y);
	line(&s, "target.z", o.target.z);
	line(&s, "k1", o.k1);
	line(&s, "k2", o.k2);
	line(&s, "focalRight", o.focalRight);
	line(&s, "camHeightRight", o.camHeightRight);
	line(&s, "k1Right", o.k1Right);
	line(&s, "k2Right", o.k2Right);
	for (int c = 0; c < 2; ++c) {
		const std::string p = "cam" + std::to_string(c) + ".";
		line(&s, (p + "principalOffset.x").c_str(), o.principalOffset[c][0]);
		line(&s, (p + "principalOffset.y").c_str(), o.principalOffset[c][1]);
		line(&s, (p + "panDeg").c_str(), o.panDeg[c]);
		line(&s, (p + "rollDeg").c_str(), o.rollDeg[c]);
		line(&s, (p + "wb.r").c_str(), o.wb[c].r);
		line(&s, (p + "wb.g").c_str(), o.wb[c].g);
		line(&s, (p + "wb.b").c_str(), o.wb[c].b);
	}
	line(&s, "lensRandom", std::to_string(o.lensRandom));
	line(&s, "noise", o.noise);
	line(&s, "exposureDrift", o.exposureDrift);
	line(&s, "exposurePeriod", o.exposurePeriod);
	line(&s, "bgFrames", o.bgFrames);
	line(&s, "supersample", o.supersample);
	line(&s, "calibPoints", o.calibPoints);
	line(&s, "calibObject", o.calibObject);
	line(&s, "calibBoxMm.x", o.calibBoxMm.x);
	line(&s, "calibBoxMm.y", o.calibBoxMm.y);
	line(&s, "calibBoxMm.z", o.calibBoxMm.z);
	line(&s, "calibCentre.x", o.calibCentre.x);
	line(&s, "calibCentre.y", o.calibCentre.y);
	line(&s, "calibCentre.z", o.calibCentre.z);
	line(&s, "calibNoise", o.calibNoise);
	line(&s, "seed", std::to_string(o.seed));
	line(&s, "chroma", int(o.chroma));
	const synth::HostileOptions &h = o.hostile;
	line(&s, "specular", h.specular);
	line(&s, "shininess", h.shininess);
	line(&s, "irregularGlove", h.irregularGlove);
	line(&s, "sleeveFolds", h.sleeveFolds);
	line(&s, "backdropPatches", h.backdropPatches);
	line(&s, "blurExposure", h.blurExposure);
	line(&s, "blurSamples", h.blurSamples);
	line(&s, "motionSpeed", h.motionSpeed);
	line(&s, "jpegQuality", h.jpegQuality);
	line(&s, "awbDrift", h.awbDrift);
	line(&s, "awbPeriod", h.awbPeriod);
	line(&s, "genericBoxes", h.genericBoxes);
	line(&s, "markerMm", h.markerMm);
	line(&s, "gloveMm", h.gloveMm);
	return s;
}

uint64_t fnv1a64(const std::string &s)
{
	uint64_t h = 14695981039346656037ull;
	for (unsigned char c : s) {
		h ^= c;
		h *= 1099511628211ull;
	}
	return h;
}

bool copyTree(const fs::path &from, const fs::path &to, std::string *err)
{
	std::error_code ec;
	fs::create_directories(to, ec);
	if (!ec)
		fs::copy(from, to,
			 fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
	if (ec && err)
		*err = "take cache: copying " + from.string() + " to " + to.string() + ": " +
		       ec.message();
	return !ec;
}

} // namespace

bool renderTake(const synth::SynthOptions &options, std::string *err)
{
	const char *cache = std::getenv("MOCAPI_TAKE_CACHE");
	if (!cache || !*cache)
		return synth::writeTake(options, err);
	const std::string desc = describeForCache(options);
	char name[32];
	std::snprintf(name, sizeof name, "%016" PRIx64, fnv1a64(desc));
	const fs::path entry = fs::path(cache) / name;
	std::error_code ec;
	if (fs::exists(entry / "options.txt", ec)) {
		std::ifstream in(entry / "options.txt", std::ios::binary);
		const std::string stored((std::istreambuf_iterator<char>(in)),
					 std::istreambuf_iterator<char>());
		if (stored != desc) {
			*err = "take cache: " + entry.string() +
			       " holds other options (hash collision)";
			return false;
		}
		return copyTree(entry / "take", options.outDir, err);
	}
	if (!synth::writeTake(options, err))
		return false;
	// Publish a copy; a failure to publish only costs the next test a render.
	const fs::path tmp =
	    fs::path(cache) / (std::string(name) + ".tmp" + std::to_string(::getpid()));
	fs::remove_all(tmp, ec);
	std::string ignored;
	if (copyTree(options.outDir, tmp / "take", &ignored)) {
		std::ofstream(tmp / "options.txt", std::ios::binary) << desc;
		fs::rename(tmp, entry, ec);
	}
	fs::remove_all(tmp, ec);
	return true;
}

bool writeCalibratedTake(const synth::SynthOptions &options, std::string *err)
{
	if (!renderTake(options, err))
		return false;
	fw::CalibrateOptions co;
	co.takeDir = options.outDir;
	fw::Calibration cal;
	std::vector<fw::CalibPoint> points;
	std::string log;
	return fw::calibrateTake(co, &cal, &points, &log, err);
}

synth::SynthOptions smallReachTake(const std::string &outDir, int frames)
{
	synth::SynthOptions so;
	so.outDir = outDir;
	so.frames = frames;
	so.width = 320;
	so.height = 240;
	so.motion = "reach";
	so.calibPoints = 24;
	so.quiet = true;
	return so;
}

} // namespace mocapi::test
