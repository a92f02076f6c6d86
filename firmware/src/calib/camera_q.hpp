#pragma once
// Load-time conversion of a calibrated camera (real numbers) into dsp::CameraQ, the
// fixed-point form the per-frame geometry uses. This is the only place where real
// numbers become fixed point for the geometry (layout: dsp/geometry.hpp).
#include <string>

#include "calib/calib_model.hpp"
#include "dsp/geometry.hpp"

namespace mocapi::fw {

// False with *err set when the camera cannot be represented: degenerate DLT, camera
// centre or scale out of range, lens coefficients too strong, or a lens map that folds
// (stops being monotone) before it reaches the image corners.
[[nodiscard]] bool makeCameraQ(const CalibCamera &c, dsp::CameraQ *out, std::string *err);

} // namespace mocapi::fw
