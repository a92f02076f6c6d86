#pragma once
// `mocapi calibrate [--size WxH] [--no-distortion] [--refine] [-o FILE] TAKE`, a subcommand of
// the program's one CLI11 parser (main.cpp): addCalibrateCommand declares it and its options,
// runCalibrate runs it once the parser has filled the arguments.
#include <string>

#include "calib/calibrate.hpp"

namespace CLI {
class App;
}

namespace mocapi::fw {

struct CalibrateArgs {
	CalibrateOptions opt;
	std::string size; // --size WxH, parsed by runCalibrate
	bool noDistortion = false;
	bool refine = false;
};

// Adds the `calibrate` subcommand to app, writing into *args; returns it.
CLI::App *addCalibrateCommand(CLI::App *app, CalibrateArgs *args);

// The process exit code: 0 on success, non-zero with a message on stderr on every error.
[[nodiscard]] int runCalibrate(const CalibrateArgs &args);

} // namespace mocapi::fw
