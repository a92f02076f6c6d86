#pragma once
// `mocapi replay` and `mocapi bench`: the recorded-frame commands.
#include <cstdint>
#include <string>
#include <vector>

#include "app/pipeline.hpp"
#include "take/take.hpp"
#include "wire/outputs.hpp"

namespace mocapi::fw {

struct ReplayOptions {
	TakeInputs inputs;
	std::string csvPath;	// empty = TAKE/poses.csv
	std::string overlayDir; // --overlay DIR: one PNG per frame (needs libpng)
	unsigned overlayEvery = 1; // --overlay-every N: only frames 0, N, 2N, ...
	std::string plotPath;	// --plot FILE.svg: trajectories after the run
	std::string tracePath;	// --trace FILE: per-frame blobs and tracker decisions (app/trace.hpp)
	std::string bvhPath;	// --bvh FILE: the motion as BVH (take/bvh_writer.hpp)
	bool progress = true;	// draw a progress bar when stderr is a terminal
	// --udp, --udp-bind, --serial, --capture: one pose packet per frame pair (PROTOCOL.md).
	wire::OutputOptions wire;
	// Pace the packets by the take's timestamps (--rate realtime) or not (max). Unset: realtime
	// when --udp or --serial is given.
	enum class Rate { kDefault, kRealtime, kMax } rate = Rate::kDefault;
	// Extra per-frame observers (tests, future live tools); run after the built-in ones.
	std::vector<FrameCallback> callbacks;
};

// Runs the take, writes the CSV and the other outputs through RunOutputs (temporaries
// renamed only when the whole run succeeded; no output may name an input) and prints the
// summary to `summary`. Returns the process exit code (0 on success); errors go to *err.
[[nodiscard]] int runReplay(const ReplayOptions &opt, std::FILE *summary, std::string *err);

struct BenchOptions {
	TakeInputs inputs;
	dsp::PixelFormat layout = dsp::PixelFormat::kYuyv;
	int maxFrames = 120;		 // frames loaded into memory
	uint64_t minTimeNs = 1000000000; // each measurement repeats passes until this much time
	int minPasses = 3;
	// What to measure (--only): detection alone, the pipeline single-threaded, the pipeline
	// with both detections on two worker threads (and that its poses are the same bytes).
	bool detect = true;
	bool pipeline = true;
	bool twoThreads = true;
};

// Prints the timing lines; the last is exactly "per-frame: N ns detect, M ns pipeline"
// (0 for a part not measured), the single-threaded figures.
[[nodiscard]] int runBench(const BenchOptions &opt, std::FILE *out, std::string *err);

// "42.42 mm"-style helpers used by the summary (fixed point, no locale).
[[nodiscard]] std::string formatQ16(int64_t q16, int decimals);

} // namespace mocapi::fw
