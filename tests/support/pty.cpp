#include "support/pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

namespace mocapi::test {

bool Pty::open(bool rawReader)
{
	close();
	char n[128] = {};
	if (openpty(&master, &slave, n, nullptr, nullptr) != 0) {
		master = slave = -1;
		return false;
	}
	name = n;
	if (rawReader) {
		termios t{};
		const int flags = fcntl(master, F_GETFL);
		if (tcgetattr(master, &t) != 0 || (cfmakeraw(&t), tcsetattr(master, TCSANOW, &t)) != 0 ||
		    flags < 0 || fcntl(master, F_SETFL, flags | O_NONBLOCK) != 0) {
			close();
			return false;
		}
	}
	return true;
}

void Pty::close()
{
	if (master >= 0)
		::close(master);
	if (slave >= 0)
		::close(slave);
	master = slave = -1;
	name.clear();
}

} // namespace mocapi::test
