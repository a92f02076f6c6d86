// Arbitrary baud rates through termios2 (TCGETS2/TCSETS2, BOTHER). Its own translation
// unit: <asm/termbits.h> and <termios.h> both define struct termios.
#include <asm/termbits.h>
#include <cerrno>
#include <sys/ioctl.h>

namespace mocapi::hal::detail {

int setBaudTermios2(int fd, unsigned baud)
{
#if defined(TCGETS2) && defined(BOTHER)
	struct termios2 t {};
	if (ioctl(fd, TCGETS2, &t) != 0)
		return -errno;
	t.c_cflag &= ~tcflag_t(CBAUD);
	t.c_cflag |= BOTHER;
	t.c_ispeed = baud;
	t.c_ospeed = baud;
	t.c_cflag &= ~tcflag_t(CBAUD << IBSHIFT);
	t.c_cflag |= tcflag_t(BOTHER << IBSHIFT);
	if (ioctl(fd, TCSETS2, &t) != 0)
		return -errno;
	return 0;
#else
	(void)fd;
	(void)baud;
	return -EINVAL;
#endif
}

unsigned getBaudTermios2(int fd)
{
#if defined(TCGETS2)
	struct termios2 t {};
	if (ioctl(fd, TCGETS2, &t) != 0)
		return 0;
	return t.c_ospeed;
#else
	(void)fd;
	return 0;
#endif
}

} // namespace mocapi::hal::detail
