#pragma once
// Marker observations over a take, the input of `mocapi calibrate --refine`:
// per frame, the observed (distorted) pixel of each identified marker in each view.
// Produced by collectObservations (app/observations.hpp: the take through the pipeline),
// consumed by the calibration refinement (refine.hpp).
#include "calib/calib_model.hpp"

namespace mocapi::fw {

struct MarkerObservationFrame {
	// Index: dsp::Marker order (l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand).
	bool valid[6] = {};  // seen, unoccluded, identified in both views
	Pixel left[6];
	Pixel right[6];
};

} // namespace mocapi::fw
