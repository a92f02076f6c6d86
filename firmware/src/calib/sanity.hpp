#pragma once
// Plausibility checks on a calibration and its points that do not stop a run but deserve a
// warning: camera labels that look swapped, points that look like metres.
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/calib_points.hpp"

namespace mocapi::fw {

// Where the cameras sit relative to each other, from the DLTs alone: the camera centres
// C = -M^-1 p4 and each camera's image +u direction in the world (the gradient of u on its
// principal axis). The cameras are named as a person behind them sees them (in the
// synthesizer's rig the left camera is at x = -baseline/2, on the actor's right, since
// [body] left = +x): the right camera lies on the +u side of the left camera's image and the
// left camera on the -u side of the right one's. +1 when both hold, -1 when both are the
// other way round (labels swapped), 0 when the two disagree or the geometry is degenerate.
// Independent of the world axes.
[[nodiscard]] int cameraOrder(const Calibration &cal);

// A warning (empty when none) for camera labels that look swapped; `source` names the file.
[[nodiscard]] std::string swappedCamerasWarning(const Calibration &cal, const std::string &source);

// A warning (empty when none) for calibration points whose extent suggests metres (the whole
// set spans less than kMinPlausibleExtentMm along every axis).
inline constexpr double kMinPlausibleExtentMm = 20.0;
[[nodiscard]] std::string unitsWarning(const std::vector<CalibPoint> &pts, const std::string &source);

} // namespace mocapi::fw
