#pragma once
// `mocapi cameras`: the V4L2 capture devices found, with their stable names, driver, card and
// bus, every format with its sizes and frame rates, and the controls mocapi sets; then the
// cameras libcamera finds (id, model, location, pixel layouts with their sizes), where mocapi
// is built with libcamera.
#include <cstdio>
#include <string>

#include "hal/v4l2_io.hpp"

namespace mocapi::fw {

// Lists the capture nodes under devDir (default /dev) and, with `libcamera`, libcamera's
// cameras on `out`; returns the exit code (1 with *err when there is none at all).
[[nodiscard]] int runCameras(hal::V4l2Io &io, const std::string &devDir, bool libcamera,
			     std::FILE *out, std::string *err);

} // namespace mocapi::fw
