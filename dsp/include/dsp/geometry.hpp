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
// from calib.txt by firmware: fw::makeCameraQ in firmware/src/calib/camera_q.hpp).
// Field layout belongs to the geometry code; users treat it as opaque.
struct CameraQ {
	int32_t width = 0;
	int32_t height = 0;
	// (fields are added by the geometry implementation)
};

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

// Observed (distorted) pixel -> undistorted pixel, both q15_16. False if it does not converge.
[[nodiscard]] bool undistortPixel(const CameraQ &cam, int32_t uQ16, int32_t vQ16,
				  int32_t *outUQ16, int32_t *outVQ16);
// Undistorted pixel -> observed pixel, both q15_16.
void distortPixel(const CameraQ &cam, int32_t uQ16, int32_t vQ16, int32_t *outUQ16, int32_t *outVQ16);
// Observed pixel -> world ray through the camera centre (undistorts first).
[[nodiscard]] RayQ pixelRay(const CameraQ &cam, int32_t uQ16, int32_t vQ16);
// The point closest to both rays (linear least squares) and the rays' gap.
[[nodiscard]] TriangulationQ triangulate(const RayQ &a, const RayQ &b);
// World point -> observed pixel (distorts). False when behind the camera or out of range.
[[nodiscard]] bool projectPoint(const CameraQ &cam, const Vec3i &pMmQ16, int32_t *uQ16, int32_t *vQ16);
// Apparent radius in pixels (q15_16) of a sphere of radiusMmQ16 centred at pMmQ16.
[[nodiscard]] int32_t apparentRadiusPxQ16(const CameraQ &cam, const Vec3i &pMmQ16, int32_t radiusMmQ16);
// Intersections of a ray with a sphere; returns 0, 1 or 2 points, nearest the camera first.
[[nodiscard]] int raySphere(const RayQ &ray, const Vec3i &centreMmQ16, int32_t radiusMmQ16, Vec3i out[2]);

} // namespace mocapi::dsp
