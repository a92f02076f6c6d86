#pragma once
// A pseudo-terminal pair for the serial tests: the test reads and writes the master end, the
// program under test opens the slave's path. Both ends are closed on destruction.
#include <string>

namespace mocapi::test {

struct Pty {
	int master = -1;
	int slave = -1;
	std::string name;  // the slave's device path (/dev/pts/N)

	Pty() = default;
	Pty(const Pty &) = delete;
	Pty &operator=(const Pty &) = delete;
	~Pty() { close(); }

	// Opens a pair. With rawReader the master is made raw (cfmakeraw: bytes pass unchanged)
	// and non-blocking, as a test polling a running program's output wants it. False with the
	// pair closed on failure.
	[[nodiscard]] bool open(bool rawReader = false);
	void close();
};

} // namespace mocapi::test
