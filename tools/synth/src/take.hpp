#pragma once
// Writes a complete synthetic take directory (see tools/synth/README.md for the contract).
#include <cstdint>
#include <string>

#include "scene.hpp"
#include "hostile.hpp"
#include "take/y4m_writer.hpp"

namespace mocapi::synth {

struct SynthOptions {
	std::string outDir;
	int width = 640, height = 480;
	int frames = 300;
	double fps = 60;
	std::string motion = "spread";  // spread | reach | wave | cross (ignored with bvh)
	std::string bvh;                // BVH file (or a clip name in tools/synth/motions/)
	int bvhStart = 0;               // first clip frame
	std::string background = "procedural";  // procedural | coffee | chelsea | path/to.png
	double focal = 550;
	double camDistance = 1800;  // camera centres' z (mm in front of the actor)
	double baseline = 1000;     // camera separation along x
	double camHeight = 60;      // camera centres' y (chest height)
	V3 target{0, -40, 0};       // both cameras look at this point
	double k1 = -0.02, k2 = 0.0;
	Rgb wb[2] = {{1.06, 1.0, 0.93}, {0.95, 1.0, 1.05}};  // per-camera RGB gains
	double noise = 2.0;          // sensor noise sigma, 8-bit RGB code values
	double exposureDrift = 0.1;  // relative amplitude of the slow gain change
	double exposurePeriod = 10;  // seconds per drift cycle
	int bgFrames = 5;
	int supersample = 4;
	int calibPoints = 24;
	double calibNoise = 0.3;  // px
	uint64_t seed = 1;
	fw::Y4mChroma chroma = fw::Y4mChroma::k422;
	bool quiet = false;
	HostileOptions hostile;  // all off: the clean scene
};

struct SynthStats {
	double seconds = 0;
	long edgePixels = 0;
};

// Resolves a background or BVH name against the shipped folders; returns the path or "".
[[nodiscard]] std::string resolveBackground(const std::string &name);
[[nodiscard]] std::string resolveBvh(const std::string &name);

[[nodiscard]] bool writeTake(const SynthOptions &opt, std::string *err, SynthStats *stats = nullptr);

// Exposure gain of camera cam at time t (seconds).
[[nodiscard]] double exposureGain(const SynthOptions &opt, int cam, double t);

} // namespace mocapi::synth
