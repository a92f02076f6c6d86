#pragma once
// Fitting the camera model of calib_model.hpp to calibration points (host side, double).
//
//  1. Checks of the point set: at least 6 points, no duplicated world positions, not
//     (nearly) coplanar.
//  2. Linear DLT per camera with Hartley conditioning (3D points centred and scaled to
//     mean distance sqrt(3), 2D to sqrt(2)), solved by SVD and de-normalised to L1..L11
//     with L12 = 1; refuses near-singular systems and points behind the camera.
//  3. Levenberg-Marquardt on observed-pixel residuals: 11 DLT parameters without
//     distortion, 13 (DLT + k1, k2 about the image centre, s = W/2) with distortion.
//  4. Leave-one-out (refit without point i, residual of point i) for no distortion, k1
//     alone, and k1 + k2. A distortion model is a candidate only where the points can
//     support it beyond their own cover (lensSupport below): at least 12 points, a lens map
//     that is monotone and bounded over the whole image, and a distortion at the image
//     corner that is significant against its own uncertainty. Among no distortion and the
//     candidates, the lowest LOO RMS wins.
//  5. The kept model must be representable by the per-frame geometry (makeCameraQ); if
//     a distortion model is not, plain DLT is kept instead.
#include <array>
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/calib_points.hpp"

namespace mocapi::fw {

inline constexpr int kMinCalibPoints = 6;
// Distortion terms fitted: 0 none (k1 = k2 = 0 kept), 1 k1 only, 2 k1 and k2.
inline constexpr int kMaxDistortionTerms = 2;
// Fewest points for which distortion (k1, or k1 and k2) is considered. With 8 points (4
// residual degrees of freedom for k1) k2 fits the noise (tests/calib: corner shifts of 170 px
// passing as significant), and even a significant k1 made the rendered 8-point box takes
// worse in 3D than plain DLT on two of three (tools/accuracy/calib-matrix.sh).
inline constexpr int kMinDistortionPoints = 12;

struct CameraFitReport {
	std::vector<double> residualPx;  // per point, |observed - projected|, pixels
	double rmsPx = 0;
	// Leave-one-out RMS (pixels) of the model with 0 (none), 1 (k1) and 2 (k1, k2)
	// distortion terms; < 0 when not computed (too few points, or --no-distortion).
	double looRmsPx[kMaxDistortionTerms + 1] = {-1, -1, -1};
	double looRmsNoDistortionPx = -1;  // = looRmsPx[0]
	double looRmsDistortionPx = -1;    // the better of looRmsPx[1], looRmsPx[2]
	// Per distortion model (index = terms, 1 or 2): whether it passed lensSupport, and why not.
	bool supported[kMaxDistortionTerms + 1] = {true, false, false};
	std::string supportWhy[kMaxDistortionTerms + 1];
	bool distortionTried = false;
	bool distortionKept = false;
	int distortionTerms = 0;         // terms kept: 0, 1 or 2
	std::string decision;            // one line explaining the distortion decision
	double bboxShare = 0;            // bounding box of the observations / image area
	double hullShare = 0;            // convex hull of the observations / image area
	int outsideImage = 0;            // observations outside [-0.5, W-0.5] x [-0.5, H-0.5]
};

struct StereoFitReport {
	CameraFitReport cam[2];
	double extentMm[3] = {};         // bounding box of the world points
	double flatness = 0;             // smallest / largest singular value of the centred cloud
	std::vector<std::string> advice; // warnings about the point set (spread, flatness, ...)
};

struct FitOptions {
	bool tryDistortion = true;
	bool leaveOneOut = true;         // needed for the distortion decision
};

// Point-set checks (count, duplicates, coplanarity). False with *err on a degenerate set.
[[nodiscard]] bool checkPointSet(const std::vector<CalibPoint> &pts, std::string *err);

// Linear normalised DLT for view `view` (0 left, 1 right). False with *err when the
// system is near-singular, the world origin is on/behind the camera's principal plane,
// or a point lies behind the camera.
[[nodiscard]] bool fitDltLinear(const std::vector<CalibPoint> &pts, int view,
				std::array<double, 11> *dlt, std::string *err);

// Levenberg-Marquardt on observed-pixel residuals from c's current dlt/k1/k2 (cx, cy,
// scale must be set), over the DLT and the first `terms` distortion coefficients.
[[nodiscard]] bool refineCamera(const std::vector<CalibPoint> &pts, int view, int terms, CalibCamera *c);

// Observed-pixel residual of one world point and its Jacobian with respect to the 13
// parameters (L1..L11, k1, k2); J may be null. False when behind the camera.
[[nodiscard]] bool pointResidual(const CalibCamera &c, const double X[3], Pixel obs, double r[2],
				 double J[2][13]);

// Linear DLT + LM with `terms` distortion coefficients for one view, image size w x h.
[[nodiscard]] bool fitCamera(const std::vector<CalibPoint> &pts, int view, int width, int height,
			     int terms, CalibCamera *c, std::string *err);

// What the points say about a fitted distortion model with `terms` coefficients.
struct LensSupport {
	bool ok = false;
	std::string why;               // the first failed check, or the figures when ok
	double cornerShiftPx = 0;      // radial shift the model puts at the farthest image corner
	double cornerSigmaPx = 0;      // its standard deviation from the fit's covariance
};

// The lens map of c over the whole image (to the farthest corner and 5 % beyond): false
// with *why when it stops being monotone (radial slope below 0.25) or bounded (scale outside
// 0.6..1.25: stronger barrel or any strong pincushion is not a webcam lens) there.
[[nodiscard]] bool lensMapSound(const CalibCamera &c, std::string *why);

// Checks a distortion model fitted to all points (c, with `terms` coefficients) against what
// the points can constrain: kMinDistortionPoints, lensMapSound, and the radial shift it puts
// at the farthest image corner at least sqrt(2) standard deviations (from the fit's
// covariance, the DLT's correlation included): extrapolated to the corners, the model is
// expected to do better than no distortion.
[[nodiscard]] LensSupport lensSupport(const std::vector<CalibPoint> &pts, int view, int width, int height,
				      int terms, const CalibCamera &c);

// Leave-one-out RMS (pixels) of fitCamera; -1 when N - 1 points cannot determine the
// model (fewer than 6, or no more residuals than parameters). Exact (N fits of N - 1
// points) up to kLooExactMaxPoints points; above, kCrossFolds-fold cross-validation (point
// i held out in fold i % kCrossFolds), so the cost is kCrossFolds fits instead of N: linear
// in N rather than quadratic.
inline constexpr int kLooExactMaxPoints = 200;
inline constexpr int kCrossFolds = 10;
[[nodiscard]] double leaveOneOutRms(const std::vector<CalibPoint> &pts, int view, int width,
				    int height, int terms);

// The whole calibration of both views. False with *err on any error.
[[nodiscard]] bool calibrateStereo(const std::vector<CalibPoint> &pts, int width, int height,
				   const FitOptions &opt, Calibration *cal, StereoFitReport *rep,
				   std::string *err);

// Human-readable report: per-point residuals, RMS, LOO figures and decisions, spread, advice.
[[nodiscard]] std::string formatReport(const std::vector<CalibPoint> &pts, const Calibration &cal,
				       const StereoFitReport &rep);

} // namespace mocapi::fw
