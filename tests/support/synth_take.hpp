#pragma once
// A synthetic take ready for replay: rendered by tools/synth and calibrated in process by
// fw::calibrateTake (what `mocapi calibrate TAKE` runs), so TAKE/calib.txt is written.
#include <string>

#include "take.hpp"  // tools/synth: SynthOptions, writeTake

namespace mocapi::test {

// False with *err when rendering or calibration fails.
[[nodiscard]] bool writeCalibratedTake(const synth::SynthOptions &options, std::string *err);

// The small take the live and wire tests run: 320x240, the reach motion, 24 calibration
// points, quiet; `frames` frames into outDir.
[[nodiscard]] synth::SynthOptions smallReachTake(const std::string &outDir, int frames);

} // namespace mocapi::test
