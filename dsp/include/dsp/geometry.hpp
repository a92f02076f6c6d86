#pragma once
// Per-frame stereo geometry in fixed point.
//
// Conventions (stated once, used everywhere):
//  - World frame: right-handed, millimetres. Axes come from the calibration points;
//    the take's [body] section says which side is the actor's left (`left = +x`) and
//    the rest direction of every bone (`rest = 0,-1,0`: arms hanging down, y up).
//  - Positions: Vec3Mm in mm, q15_16 (range +-32768 mm, step 1.5e-5 mm).
//  - Directions: Vec3Dir unit vectors in q1_30 (fixed.hpp: the two do not mix).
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
//
// Layout (all made by makeCameraQ; the only real-number step is there):
//  - The lens is re-expressed with an internal scale s' = the largest distance from c to an
//    image corner, so observed normalised radii inside the image are <= 1 and the lens
//    coefficients are k1' = k1 (s'/s)^2, k2' = k2 (s'/s)^4 (the same model exactly).
//  - Normalised undistorted pixel n = ((u - cx)/s', (v - cy)/s', 1), coordinates in q3_28.
//  - With M the left 3x3 of the DLT (L12 = 1) and K' = [[s',0,cx],[0,s',cy],[0,0,1]]:
//      ray:  world direction d = A n,        A = M^-1 K' / max|M^-1 K'|
//      proj: (x w, y w, w) = B (X - C),      B = K'^-1 M / max|K'^-1 M|
//    Both scale factors are positive, so w > 0 (the DLT denominator) means in front and
//    d points into the scene (row 3 of M dotted with M^-1 K' n is n_z = 1 > 0).
//  - The valid lens domain is r'^2 <= maxRQ28 (undistorted) / maxRdQ28 (observed): the
//    radial map is monotone there (checked at load) and covers every image corner; on it
//    f = 1 + k1' R + k2' R^2 is in [0.25, 1.4] and d(r_d)/d(r) in [0.1, 4].
struct CameraQ {
	int32_t width = 0;
	int32_t height = 0;
	Vec3Mm centreMmQ16;            // camera centre C = -M^-1 (L4, L8, 1), world mm q15_16
	int32_t rayQ30[3][3] = {};    // A, row-major, q1_30, max |element| = 1
	int32_t projQ30[3][3] = {};   // B, row-major, q1_30, max |element| = 1
	int32_t cxQ16 = 0;            // distortion centre, px q15_16
	int32_t cyQ16 = 0;
	int32_t scalePxQ16 = 0;       // s', px q15_16 (1 <= s' < 2^14)
	int32_t k1Q28 = 0;            // k1', q3_28 (|k1'| <= 2)
	int32_t k2Q28 = 0;            // k2', q3_28 (|k2'| <= 1)
	int32_t maxRQ28 = 0;          // largest undistorted r'^2 handled, q3_28 (<= 4)
	int32_t maxRdQ28 = 0;         // the observed r'^2 it maps to, q3_28 (< 8)
};

// round(num * 2^shift / den), exact (long division, as many bits per step as den leaves room
// for), half away from zero.
// den != 0, 0 <= shift <= 62. False (and *out untouched) when |result| >= 2^62.
[[nodiscard]] bool divShiftRound(int64_t num, int64_t den, int shift, int64_t *out);

// A back-projected pixel: origin at the camera centre, unit direction.
struct RayQ {
	Vec3Mm originMmQ16;
	Vec3Dir dirQ30;
};

struct TriangulationQ {
	Vec3Mm pointMmQ16;       // least-squares point (closest to both rays)
	int32_t gapMmQ16 = 0;   // closest distance between the two rays, mm q15_16
	bool valid = false;     // false when the rays are (near) parallel (see triangulate)
};

// Unit vector (q1_30) along (x, y, z), components in any one q format, |component| < 2^62.
// Block-shifted first, so the precision is 2^-31 whatever the length. Zero stays zero.
[[nodiscard]] Vec3Dir unitVectorQ30(int64_t x, int64_t y, int64_t z);

// Accuracies below are measured by tests/geometry/test_geometry.cpp over random rigs (cameras
// 1-3 m from the origin, 0.5-2 m apart, 640x480 / 1280x720, f 400-1200 px, 0-10 % barrel at
// the corners) against calib_model and real-number references fed the same q16 inputs.
// Limits shared by all: positions within 16 m (|component| < 2^30 in q15_16) of the cameras.

// Observed (distorted) pixel -> undistorted pixel, both q15_16 (error < 2e-5 px, i.e. the q16
// output rounding). Newton on r^2 (3-5 steps). False outside the lens domain (see CameraQ) or
// when Newton does not converge within 12 steps.
[[nodiscard]] bool undistortPixel(const CameraQ &cam, int32_t uQ16, int32_t vQ16,
				  int32_t *outUQ16, int32_t *outVQ16);
// Undistorted pixel -> observed pixel, both q15_16 (error < 2e-5 px). Beyond the lens domain
// the distortion factor is held at its edge value.
void distortPixel(const CameraQ &cam, int32_t uQ16, int32_t vQ16, int32_t *outUQ16, int32_t *outVQ16);
// Observed pixel -> world ray through the camera centre (undistorts first, in q3_28 without
// going back to pixels). Direction error < 1e-7 rad. When the pixel cannot be undistorted the
// direction is zero (rayValid() is false); triangulate() then reports valid = false.
[[nodiscard]] RayQ pixelRay(const CameraQ &cam, int32_t uQ16, int32_t vQ16);
[[nodiscard]] inline bool rayValid(const RayQ &r) { return r.dirQ30.x != 0 || r.dirQ30.y != 0 || r.dirQ30.z != 0; }
// The point minimising the summed squared distance to both lines (the midpoint of their common
// perpendicular, closed form via n = da x db) and the rays' gap. valid = false when the rays are
// within 0.11 degrees of parallel (sin < 2^-9), when a closest point lies behind its ray's
// origin, or when the result leaves the q15_16 range. Within 0.03 mm of the real-number least
// squares over the working volume (18000 random cases; gap within 2e-4 mm).
[[nodiscard]] TriangulationQ triangulate(const RayQ &a, const RayQ &b);
// World point -> observed pixel (distorts). False when behind the camera (w <= 0), when the
// undistorted point lies beyond the lens domain (r' > sqrt(maxR), at most twice the corner
// distance) or out of range. Within 4e-5 px of calib_model::project.
[[nodiscard]] bool projectPoint(const CameraQ &cam, const Vec3Mm &pMmQ16, int32_t *uQ16, int32_t *vQ16);
// Apparent radius in pixels (q15_16) of a sphere of radiusMmQ16 centred at pMmQ16: the
// equal-area radius of its image under the camera map linearised at the centre (tangent-cone
// half-angle exact; off-axis ellipse asymmetry and lens curvature across the blob ignored,
// both second order in R/D). Within 0.05 % (0.04 px) of the projected true silhouette for
// 10-30 mm markers. 0 when the camera is inside the sphere or the sphere does not project.
[[nodiscard]] int32_t apparentRadiusPxQ16(const CameraQ &cam, const Vec3Mm &pMmQ16, int32_t radiusMmQ16);
// Intersections of a ray (t >= 0 only) with a sphere; returns 0, 1 or 2 points, nearest the
// camera first (1 when the origin is inside the sphere or the ray is exactly tangent).
// Within 0.005 mm of the real-number solution away from grazing incidence.
[[nodiscard]] int raySphere(const RayQ &ray, const Vec3Mm &centreMmQ16, int32_t radiusMmQ16, Vec3Mm out[2]);

} // namespace mocapi::dsp
