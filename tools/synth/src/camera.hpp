#pragma once
// A true synthetic camera: pinhole K[R|t] with square pixels and the principal point at
// ((W-1)/2, (H-1)/2) (or offset from it), plus calib_model's radial distortion about the
// principal point with scale s = focal length. Also exposes the same camera in calib_model
// terms (DLT + distortion).
#include <string>

#include "calib/calib_model.hpp"
#include "vec.hpp"

namespace mocapi::synth {

// Lens and mounting of one camera beyond its position and look-at target.
struct CameraSpec {
	double focal = 550;       // pixels
	double k1 = 0, k2 = 0;    // radial distortion, scale s = focal
	double principalDx = 0;   // principal point (and distortion centre) offset from the
	double principalDy = 0;   //   image centre ((W-1)/2, (H-1)/2), pixels
	double panDeg = 0;        // extra turn about world +y after looking at the target, degrees
	double rollDeg = 0;       // roll about the optical axis, degrees
};

struct SynthCamera {
	std::string name;
	int width = 640, height = 480;
	double focal = 550;
	double cx = 319.5, cy = 239.5;
	double k1 = 0, k2 = 0;
	V3 centre;  // world mm
	M3 rot;     // world -> camera; rows: right, down, forward
	fw::CalibCamera calib;  // the same camera for calib_model

	// Camera at `centre` looking at `target` with world +y up.
	static SynthCamera lookAt(const std::string &name, int w, int h, double focal, V3 centre, V3 target,
				  double k1, double k2);
	// The same with a decentred principal point, pan and roll (spec).
	static SynthCamera make(const std::string &name, int w, int h, const CameraSpec &spec, V3 centre,
				V3 target);
	// World ray direction (unit) through an observed (distorted) pixel.
	[[nodiscard]] V3 rayDir(double u, double v) const;
};

// Writes both cameras as INI sections ([camera.left], [camera.right]).
[[nodiscard]] bool writeTruthCalib(const std::string &path, const SynthCamera cams[2]);
// Reads the DLT and distortion back (tests, tools).
[[nodiscard]] bool readTruthCalib(const std::string &path, fw::Calibration *out, std::string *err);

} // namespace mocapi::synth
