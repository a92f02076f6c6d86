#pragma once
// Per-frame stereo geometry in fixed point.
//
// Conventions (stated once, used everywhere):
//  - World frame: right-handed, millimetres. Axes come from the calibration points;
//    the take's [body] section says which side is the actor's left (`left = +x`) and
//    the rest direction of every bone (`rest = 0,-1,0`: arms hanging down, y up).
//  - Positions: Vec3i in mm, q15_16 (range +-32768 mm, step 1.5e-5 mm).
//  - Directions: Vec3i unit vectors in q1_30.
//  - Pixels: q15_16, pixel centres at integers (see image.hpp).
//  - Lens model (shared with calibration and the synthesizer): with c = (cx, cy) the
//    distortion centre and s a scale in pixels, an undistorted pixel p maps to the
//    observed pixel  d = c + (p - c) * (1 + k1 r^2 + k2 r^4),  r = |p - c| / s.
//    The DLT (11 parameters) maps world points to undistorted pixels.
//
// The owner of this header (geometry) fills in CameraQ's fields; the API below is the
// contract the tracker and the firmware rely on.
#include <cstdint>

#include "dsp/fixed.hpp"

namespace mocapi::dsp {

// A calibrated camera as precomputed fixed-point matrices (made once at load time
// from calib.txt by firmware; see firmware/src/calib/).
struct CameraQ;

// A back-projected pixel: origin at the camera centre, unit direction.
struct RayQ {
	Vec3i originMmQ16;
	Vec3i dirQ30;
};

struct TriangulationQ {
	Vec3i pointMmQ16;       // least-squares point (closest to both rays)
	int32_t gapMmQ16 = 0;   // closest distance between the two rays, mm q15_16
	bool valid = false;     // false when the rays are (near) parallel
};

} // namespace mocapi::dsp
