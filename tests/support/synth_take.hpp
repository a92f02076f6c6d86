#pragma once
// A synthetic take ready for replay: rendered by tools/synth and calibrated in process by
// fw::calibrateTake (what `mocapi calibrate TAKE` runs), so TAKE/calib.txt is written.
#include <string>

#include "take.hpp"  // tools/synth: SynthOptions, writeTake

namespace mocapi::test {

// False with *err when rendering or calibration fails.
[[nodiscard]] bool writeCalibratedTake(const synth::SynthOptions &options, std::string *err);

} // namespace mocapi::test
