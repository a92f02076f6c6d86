#pragma once
// calib.txt: the stereo calibration on disk. Plain text, one keyword per line,
// '#' starts a comment line, blank lines are ignored. Version 1:
//
//   mocapi-calib 1
//   camera left                    # starts a camera block: "left" then "right"
//   size W H                       # image size in pixels
//   dlt L1 L2 ... L11              # DLT, world mm -> undistorted pixel (calib_model.hpp), %.17g
//   distortion cx cy s k1 k2       # radial distortion about (cx, cy), r = |p - c| / s
//   rms_px R                       # RMS reprojection residual of the calibration points
//   loo_rms_px R                   # leave-one-out RMS residual (0 if unknown)
//   points N                       # number of calibration points used
//   camera right
//   ...                            # the same seven fields
//
// The first non-comment line must be the version line. Within a block the fields may
// come in any order but each exactly once. Loading rejects unknown keywords, missing or
// repeated fields, non-finite numbers and absurd values (size outside 16..16384, |k| > 1,
// s <= 0, a centre far outside the image, a singular DLT) with "PATH:LINE: message".
// Saving writes PATH.tmp and renames it over PATH, so readers never see half a file.
#include <string>

#include "calib/calib_model.hpp"

namespace mocapi::fw {

inline constexpr int kCalibFileVersion = 1;

[[nodiscard]] bool loadCalibration(const std::string &path, Calibration *cal, std::string *err);
[[nodiscard]] bool saveCalibration(const std::string &path, const Calibration &cal, std::string *err);
// The text saveCalibration writes (useful for tests and for printing).
[[nodiscard]] std::string formatCalibration(const Calibration &cal);
// Parses calibration text; `name` is used in messages in place of a path.
[[nodiscard]] bool parseCalibration(const std::string &text, const std::string &name, Calibration *cal,
				    std::string *err);

} // namespace mocapi::fw
