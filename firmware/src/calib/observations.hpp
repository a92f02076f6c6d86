#pragma once
// Marker observations over a take, the input of `mocapi calibrate --refine`:
// per frame, the observed (distorted) pixel of each identified marker in each view.
// Produced by running the take through the pipeline (firmware/src/app), consumed by
// the calibration refinement (firmware/src/calib).
#include <string>
#include <vector>

#include "calib/calib_model.hpp"

namespace mocapi::fw {

struct MarkerObservationFrame {
	// Index: dsp::Marker order (l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand).
	bool valid[6] = {};  // seen, unoccluded, identified in both views
	Pixel left[6];
	Pixel right[6];
};

// Runs the take's frames through detection and identity with calibration `calib` and
// collects the observations. False with *err set on failure.
[[nodiscard]] bool collectObservations(const std::string &takeDir, const Calibration &calib,
				       std::vector<MarkerObservationFrame> *frames, std::string *err);

} // namespace mocapi::fw
