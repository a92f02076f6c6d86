#pragma once
// Writes a complete synthetic take directory (see tools/synth/README.md for the contract).
#include <cstdint>
#include <optional>
#include <string>

#include "camera.hpp"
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
	// Per-camera variations. The right camera takes focal, camHeight, k1 and k2 above unless
	// these are set; [0] left, [1] right.
	std::optional<double> focalRight, camHeightRight, k1Right, k2Right;
	double principalOffset[2][2] = {};  // principal point offset from the image centre (dx, dy), px
	double panDeg[2] = {};              // extra pan about world +y after the look-at, degrees
	double rollDeg[2] = {};             // roll about the optical axis, degrees
	// Non-zero: draw each camera's lens from this seed (k1 in [-0.2, -0.03], k2, principal
	// point offset, focal within +-6 %), replacing focal, k1, k2 and principalOffset above.
	uint64_t lensRandom = 0;
	Rgb wb[2] = {{1.06, 1.0, 0.93}, {0.95, 1.0, 1.05}};  // per-camera RGB gains
	double noise = 2.0;          // sensor noise sigma, 8-bit RGB code values
	double exposureDrift = 0.1;  // relative amplitude of the slow gain change
	double exposurePeriod = 10;  // seconds per drift cycle
	int bgFrames = 5;
	int supersample = 4;
	int calibPoints = 24;
	// Calibration object: "spread" (the box of `calibPoints` points shrunk to fit the views,
	// about half the image), "box8" (the 8 corners of a box of calibBoxMm centred at
	// calibCentre), "box24" (its corners, edge midpoints and 4 side face centres).
	std::string calibObject = "spread";
	V3 calibBoxMm{900, 700, 400};
	V3 calibCentre{0, -60, 200};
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

// The two cameras' specs and centres as writeTake renders them (lens-random draws included).
void cameraSpecs(const SynthOptions &opt, CameraSpec spec[2], V3 centre[2]);

// Exposure gain of camera cam at time t (seconds).
[[nodiscard]] double exposureGain(const SynthOptions &opt, int cam, double t);

} // namespace mocapi::synth
