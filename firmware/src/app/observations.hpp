#pragma once
// The marker observations of a take (calib/observations.hpp), gathered by running it through
// the replay pipeline: the input of `mocapi calibrate --refine`.
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/observations.hpp"

namespace mocapi::fw {

// Runs the take's frames through detection and identity with calibration `calib` and
// collects the observations. False with *err set on failure.
[[nodiscard]] bool collectObservations(const std::string &takeDir, const Calibration &calib,
				       std::vector<MarkerObservationFrame> *frames,
				       std::string *err);

} // namespace mocapi::fw
