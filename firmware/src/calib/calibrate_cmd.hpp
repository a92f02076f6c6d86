#pragma once
// `mocapi calibrate [--size WxH] [--no-distortion] [--refine] [-o FILE] TAKE`
// argv[0] is the subcommand name (ignored); returns the process exit code (0 on success,
// non-zero with a message on stderr on every error).
namespace mocapi::fw {

[[nodiscard]] int runCalibrate(int argc, char **argv);

} // namespace mocapi::fw
