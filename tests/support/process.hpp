#pragma once
// Child processes for the tests that run the mocapi program: `/bin/sh -c CMD` started with
// posix_spawn, waited for with a deadline so a hung child fails its test instead of the suite.
#include <sys/types.h>

#include <string>
#include <vector>

namespace mocapi::test {

// Starts `/bin/sh -c cmd` with this process's environment plus extraEnv ("NAME=value"
// entries, after the inherited ones). The child's pid, or -1 when it could not be started.
[[nodiscard]] pid_t spawnShell(const std::string &cmd, const std::vector<std::string> &extraEnv = {});

// The child's exit status; -1 when a signal ended it, or when it was still running after
// timeoutSeconds (it is then killed with SIGKILL and reaped). Polls every 5 ms.
[[nodiscard]] int waitExit(pid_t pid, int timeoutSeconds);

// spawnShell then waitExit: the exit status of `sh -c cmd`, -1 as waitExit says or when it
// could not be started.
[[nodiscard]] int runShell(const std::string &cmd, int timeoutSeconds);

// How a command ended and what it printed (runCaptured).
struct CapturedRun {
	int code = -1;  // exit status; -1 as waitExit says
	std::string out, err;
};

// runShell of `cmd >OUT 2>ERR` with OUT = outBase + ".out" and ERR = outBase + ".err"; both
// files are read into the result and removed.
[[nodiscard]] CapturedRun runCaptured(const std::string &cmd, const std::string &outBase, int timeoutSeconds);

} // namespace mocapi::test
