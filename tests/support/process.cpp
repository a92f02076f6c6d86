#include "support/process.hpp"

#include "support/files.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <thread>

extern char **environ;

namespace mocapi::test {

pid_t spawnShell(const std::string &cmd, const std::vector<std::string> &extraEnv)
{
	std::vector<std::string> envStore(extraEnv);
	std::vector<char *> envp;
	for (char **e = environ; *e; ++e)
		envp.push_back(*e);
	for (std::string &s : envStore)
		envp.push_back(s.data());
	envp.push_back(nullptr);
	const char *argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
	pid_t pid = -1;
	if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char **>(argv), envp.data()) != 0)
		return -1;
	return pid;
}

int waitExit(pid_t pid, int timeoutSeconds)
{
	const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(timeoutSeconds);
	for (;;) {
		int st = 0;
		if (waitpid(pid, &st, WNOHANG) == pid)
			return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
		if (std::chrono::steady_clock::now() > end) {
			kill(pid, SIGKILL);
			waitpid(pid, &st, 0);
			return -1;
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(5));
	}
}

int runShell(const std::string &cmd, int timeoutSeconds)
{
	const pid_t pid = spawnShell(cmd);
	return pid < 0 ? -1 : waitExit(pid, timeoutSeconds);
}

CapturedRun runCaptured(const std::string &cmd, const std::string &outBase, int timeoutSeconds)
{
	const std::string out = outBase + ".out", err = outBase + ".err";
	CapturedRun r;
	r.code = runShell(cmd + " >'" + out + "' 2>'" + err + "'", timeoutSeconds);
	r.out = readFile(out);
	r.err = readFile(err);
	std::remove(out.c_str());
	std::remove(err.c_str());
	return r;
}

} // namespace mocapi::test
