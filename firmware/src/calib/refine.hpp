#pragma once
// `mocapi calibrate --refine`: refines both cameras (DLT + distortion) from the actor's
// tracked markers over a take, using that bone lengths are constant.
//
// Parameters: 13 per camera (L1..L11, k1, k2) and the four bone lengths (l/r upper arm
// shoulder-elbow, l/r forearm elbow-hand). Residuals, all in pixels:
//  - the calibration points' reprojection residuals (they fix the world frame and scale),
//  - for each marker of a training frame, the reprojection residuals in both views of the
//    point triangulated (linearly, after undistortion) with the current parameters,
//  - boneWeightPxPerMm * (|marker a - marker b| - bone length) per bone and frame.
// Solved by Levenberg-Marquardt with a central-difference Jacobian. Frames alternate between
// training and held out; the refinement is accepted only when, on the held-out frames, the
// bone-length spread drops, the marker reprojection residual does not grow, and the
// calibration points' leave-one-out RMS (refinement redone without point i, residual of
// point i) drops below the plain fit's; see the accept rules in refine.cpp. rmsPx and
// looRmsPx of the output are the refined figures.
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/calib_points.hpp"
#include "calib/observations.hpp"

namespace mocapi::fw {

inline constexpr int kNumBones = 4;
// Marker indices (dsp::Marker order) of each bone's ends: l_upper, l_fore, r_upper, r_fore.
inline constexpr int kBoneEnds[kNumBones][2] = {{0, 1}, {1, 2}, {3, 4}, {4, 5}};

struct RefineOptions {
	double boneWeightPxPerMm = 0.3;  // ~ 1 px per 3 mm: one pixel at 1.8 m with f = 550 px
	// Weight of the calibration points' residuals against the markers' (1: pixels alike);
	// 0: balance their totals (sqrt(marker residuals / point residuals)). Balancing makes a
	// few points overfit again (worse on the synthetic tests); with weight 1, biased marker
	// centroids can drag the world frame, which the leave-one-out accept rule catches.
	double calibPointWeight = 1;
	double gatePx = 4.0;             // drop observations reprojecting worse than this at the start
	int maxFrames = 300;             // frames used (training + held out), spread over the take
	int maxIterations = 30;
	int leaveOneOutIterations = 8;   // per left-out calibration point (started from the result)
	bool refineDistortion = true;
};

struct RefineMeasures {
	double calibRmsPx[2] = {};        // calibration points, per camera
	double calibLooRmsPx[2] = {-1, -1};  // calibration-point leave-one-out, per camera (< 0: n/a)
	double markerRmsPx = 0;           // training frames' markers
	double heldOutMarkerRmsPx = 0;    // held-out frames' markers
	double heldOutBoneSpreadMm = 0;   // RMS deviation of held-out bone lengths from their means
	double boneLengthMm[kNumBones] = {};  // mean held-out bone lengths
};

struct RefineReport {
	int framesTraining = 0;
	int framesHeldOut = 0;
	int observations = 0;             // marker observations kept (training + held out)
	int gated = 0;                    // marker observations dropped by the gate
	int iterations = 0;
	RefineMeasures before, after;
	bool accepted = false;
	std::string reason;               // why accepted or rejected
	Calibration candidate;            // the refined calibration, accepted or not (diagnostics)
};

// Refines `cal` with calibration points `pts` and marker observations `frames`. *out
// receives the refined calibration when accepted, else a copy of `cal`. False with
// report->reason set when there is nothing to refine with (too few usable frames).
[[nodiscard]] bool refineCalibration(const Calibration &cal, const std::vector<CalibPoint> &pts,
				     const std::vector<MarkerObservationFrame> &frames, Calibration *out,
				     RefineReport *report, const RefineOptions &opt = RefineOptions{});

[[nodiscard]] std::string formatRefineReport(const RefineReport &r);

} // namespace mocapi::fw
