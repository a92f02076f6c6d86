#pragma once
// Calibration input of a take: TAKE/calib_points.csv and the image size.
//
// calib_points.csv: a header line `x,y,z,left_u,left_v,right_u,right_v`, then one
// point per line: world position in mm and the observed (distorted) pixel in each view,
// pixel centres at integers. Blank lines and lines starting with '#' are ignored.
#include <string>
#include <vector>

#include "calib/calib_model.hpp"

namespace mocapi::fw {

struct CalibPoint {
	double X[3] = {};  // world, mm
	Pixel obs[2];      // observed pixel in [0] left, [1] right
	int line = 0;      // source line (1-based) for messages; 0 when synthetic
};

// Parses calib_points.csv. False with *err = "FILE:LINE: what" on failure.
[[nodiscard]] bool loadCalibPoints(const std::string &path, std::vector<CalibPoint> *points,
				   std::string *err);
// Reads W and H from the first line of a YUV4MPEG2 file (`YUV4MPEG2 W640 H480 ...`).
[[nodiscard]] bool readY4mSize(const std::string &path, int *width, int *height, std::string *err);

} // namespace mocapi::fw
