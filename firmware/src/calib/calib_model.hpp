#pragma once
// The calibration of a stereo pair in real numbers (host side and load time only;
// the per-frame path uses dsp::CameraQ made from this once).
//
// Camera model (shared with dsp/geometry.hpp and tools/synth):
//  - DLT, 11 parameters L1..L11, maps a world point X (mm) to an undistorted pixel
//      u = (L1 X + L2 Y + L3 Z + L4) / (L9 X + L10 Y + L11 Z + 1)
//      v = (L5 X + L6 Y + L7 Z + L8) / (L9 X + L10 Y + L11 Z + 1)
//  - Radial lens distortion about c = (cx, cy) with scale s (pixels):
//      observed = c + (p - c) * (1 + k1 r^2 + k2 r^4),  r = |p - c| / s
//    k1 = k2 = 0 means no distortion. Barrel distortion has k1 < 0.
//  - Pixel centres are at integer coordinates.
#include <array>
#include <string>
#include <vector>

namespace mocapi::fw {

struct CalibCamera {
	std::string name;            // "left" or "right"
	int width = 0;
	int height = 0;
	std::array<double, 11> dlt{};  // L1..L11
	double cx = 0, cy = 0, scale = 1, k1 = 0, k2 = 0;
	double rmsPx = 0;              // RMS reprojection residual at calibration, pixels
	double looRmsPx = 0;           // leave-one-out RMS residual at calibration, pixels (0: unknown)
	int points = 0;                // calibration points used
};

struct Calibration {
	CalibCamera cam[2];  // [0] left, [1] right
};

struct Pixel {
	double u = 0, v = 0;
};

// Area (px^2) of the convex hull of the pixels: how much of an image a set of calibration
// points covers. 0 for fewer than three.
double hullArea(std::vector<Pixel> points);

// World point (mm) -> undistorted pixel. Returns false when the point is on or behind
// the camera's principal plane (denominator <= 0 with the DLT's sign convention
// normalised so that points in front have a positive denominator).
[[nodiscard]] bool projectUndistorted(const CalibCamera &c, const double X[3], Pixel *out);
// Undistorted pixel -> observed (distorted) pixel.
[[nodiscard]] Pixel distort(const CalibCamera &c, Pixel p);
// Observed pixel -> undistorted pixel (fixed-point iteration; converges for mild distortion).
[[nodiscard]] Pixel undistort(const CalibCamera &c, Pixel d);
// World point -> observed pixel.
[[nodiscard]] bool project(const CalibCamera &c, const double X[3], Pixel *out);

// Camera centre (mm) of the DLT: the point where all three DLT rows vanish. False when
// the 3x3 part is singular.
[[nodiscard]] bool cameraCentre(const CalibCamera &c, double C[3]);
// Linear two-view triangulation from observed (distorted) pixels: undistorts, then solves
// the four DLT equations in least squares. False when the system is singular.
[[nodiscard]] bool triangulate(const Calibration &cal, Pixel left, Pixel right, double X[3]);

} // namespace mocapi::fw
