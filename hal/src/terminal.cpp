#include "hal/terminal.hpp"

#include <unistd.h>

namespace mocapi::hal {

bool isTerminal(int fd)
{
	return ::isatty(fd) == 1;
}

} // namespace mocapi::hal
