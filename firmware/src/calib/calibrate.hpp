#pragma once
// The calibration of a take from TAKE/calib_points.csv (no pipeline needed): the part of
// `mocapi calibrate` that tests can drive directly.
#include <string>

#include "calib/calib_model.hpp"
#include "calib/calib_points.hpp"
#include "calib/dlt_fit.hpp"
#include "io/output_guard.hpp"

namespace mocapi::fw {

struct CalibrateOptions {
	std::string takeDir;
	int width = 0, height = 0;   // from --size; 0: take it from TAKE/left.y4m
	bool distortion = true;      // false: --no-distortion
	std::string output;          // empty: TAKE/calib.txt
};

// Image size: TAKE/left.y4m (and right.y4m, which must agree) when present, else the
// option's size; an error when neither is known or they disagree.
[[nodiscard]] bool takeImageSize(const CalibrateOptions &opt, int *width, int *height, std::string *err);

// The calibration file a run writes: opt.output, or TAKE/calib.txt.
[[nodiscard]] std::string calibrationOutputPath(const CalibrateOptions &opt);
// Declares that file in *outs (the take's other files protected as inputs, so -o cannot
// name one of them); *tmpPath is where to write it before outs->commit().
[[nodiscard]] bool declareCalibrationOutput(const CalibrateOptions &opt, RunOutputs *outs,
					    std::string *tmpPath, std::string *err);

// Loads the points, fits both cameras and writes the calibration file. Appends the
// human-readable report to *log. False with *err on any error (nothing is written then).
[[nodiscard]] bool calibrateTake(const CalibrateOptions &opt, Calibration *cal,
				 std::vector<CalibPoint> *points, std::string *log, std::string *err);

} // namespace mocapi::fw
