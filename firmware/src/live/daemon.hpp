#pragma once
// `mocapi run`, `mocapi background`, `mocapi record`: the live commands. One capture thread per
// camera (live/capture.hpp), a poll-driven main loop on this thread that pairs frames and runs
// the pipeline (live/core.hpp), states idle -> learning background -> tracking (and fault),
// clean stop on SIGTERM/SIGINT/SIGHUP, systemd notification and watchdog, a status line
// every few seconds on stderr. Documented in live/README.md.
#include <cstdint>
#include <cstdio>
#include <string>

namespace mocapi::fw {

struct LiveOptions {
	std::string configPath;
	// record: the take directory to write; frames: stop after this many pairs (0 = until
	// stopped or the sources end).
	std::string recordDir;
	uint64_t frames = 0;
};

// Each returns the process exit code (0: stopped by a signal, by --frames or at the end of
// recorded sources); errors go to *err, the status lines to `log`.
[[nodiscard]] int runLive(const LiveOptions &opt, std::FILE *log, std::string *err);
[[nodiscard]] int runBackgroundCommand(const LiveOptions &opt, std::FILE *log, std::string *err);
[[nodiscard]] int runRecord(const LiveOptions &opt, std::FILE *log, std::string *err);

} // namespace mocapi::fw
