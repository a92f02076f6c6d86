#pragma once
// `mocapi cameras`: the V4L2 capture devices found, with their stable names, driver, card and
// bus, every format with its sizes and frame rates, and the controls mocapi sets.
#include <cstdio>
#include <string>

#include "hal/v4l2_io.hpp"

namespace mocapi::fw {

// Lists the capture nodes under devDir (default /dev) on `out`; returns the exit code (1 with
// *err when there is none).
[[nodiscard]] int runCameras(hal::V4l2Io &io, const std::string &devDir, std::FILE *out,
			     std::string *err);

} // namespace mocapi::fw
