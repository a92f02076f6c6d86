#pragma once
// A synthetic take ready for replay: rendered by tools/synth and calibrated in process by
// fw::calibrateTake (what `mocapi calibrate TAKE` runs), so TAKE/calib.txt is written.
#include <string>

#include "take.hpp"  // tools/synth: SynthOptions, writeTake

namespace mocapi::test {

// Renders a take as synth::writeTake does, through the cache named by $MOCAPI_TAKE_CACHE when it
// is set: a take rendered once (in CI, by the host build, natively) is copied for every later
// test that asks for the same options, the ARM builds under qemu-user among them, where the
// synthesizer runs about 100x slower than the pipeline it feeds. The key is every option that
// changes the frames; entries are published by rename, so concurrent tests never see half a
// take. tools/test.sh empties the cache when it starts: entries do not follow code changes.
[[nodiscard]] bool renderTake(const synth::SynthOptions &options, std::string *err);

// renderTake, then calibration. False with *err when rendering or calibration fails.
[[nodiscard]] bool writeCalibratedTake(const synth::SynthOptions &options, std::string *err);

// The small take the live and wire tests run: 320x240, the reach motion, 24 calibration
// points, quiet; `frames` frames into outDir.
[[nodiscard]] synth::SynthOptions smallReachTake(const std::string &outDir, int frames);

} // namespace mocapi::test
