// systemd notification without libsystemd (hal/notify.hpp): datagrams to a path socket and to
// an abstract one ('@' name), the environment variables, the watchdog interval.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "hal/notify.hpp"
#include "support/temp_dir.hpp"

namespace {

// A datagram socket bound to `name` ("@..." abstract, else a path).
int bindNotifySocket(const std::string &name)
{
	const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
	sockaddr_un a{};
	a.sun_family = AF_UNIX;
	std::memcpy(a.sun_path, name.data(), name.size());
	socklen_t len = socklen_t(offsetof(sockaddr_un, sun_path) + name.size());
	if (name[0] == '@')
		a.sun_path[0] = '\0';
	else
		len += 1;
	if (::bind(fd, reinterpret_cast<sockaddr *>(&a), len) != 0) {
		::close(fd);
		return -1;
	}
	timeval tv{2, 0};
	::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
	return fd;
}

std::string receive(int fd)
{
	char buf[512];
	const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
	return n > 0 ? std::string(buf, size_t(n)) : std::string();
}

} // namespace

TEST(Notify, AbstractSocketFromTheEnvironmentGetsReadyStatusWatchdogStopping)
{
	const std::string name = "@mocapi-notify-test-" + std::to_string(::getpid());
	const int fd = bindNotifySocket(name);
	ASSERT_GE(fd, 0);
	::setenv("NOTIFY_SOCKET", name.c_str(), 1);
	::setenv("WATCHDOG_USEC", "3000000", 1);
	::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
	mocapi::hal::SystemdNotifier n;
	std::string err;
	ASSERT_TRUE(n.openFromEnvironment(&err)) << err;
	EXPECT_TRUE(n.enabled());
	EXPECT_EQ(n.watchdogUsec(), 3000000u);
	EXPECT_TRUE(n.send("READY=1"));
	EXPECT_EQ(receive(fd), "READY=1");
	EXPECT_TRUE(n.send("STATUS=tracking, 30 fps"));
	EXPECT_EQ(receive(fd), "STATUS=tracking, 30 fps");
	EXPECT_TRUE(n.send("WATCHDOG=1"));
	EXPECT_EQ(receive(fd), "WATCHDOG=1");
	EXPECT_TRUE(n.send("STOPPING=1"));
	EXPECT_EQ(receive(fd), "STOPPING=1");
	EXPECT_EQ(n.failures(), 0u);
	// A watchdog meant for another process is not ours.
	::setenv("WATCHDOG_PID", "1", 1);
	mocapi::hal::SystemdNotifier other;
	ASSERT_TRUE(other.openFromEnvironment(&err)) << err;
	EXPECT_EQ(other.watchdogUsec(), 0u);
	::unsetenv("NOTIFY_SOCKET");
	::unsetenv("WATCHDOG_USEC");
	::unsetenv("WATCHDOG_PID");
	::close(fd);
}

TEST(Notify, PathSocketAndNoSocketAtAll)
{
	const std::string path = mocapi::test::tempPath("notify.sock").string();
	::unlink(path.c_str());
	const int fd = bindNotifySocket(path);
	ASSERT_GE(fd, 0);
	mocapi::hal::SystemdNotifier n;
	std::string err;
	ASSERT_TRUE(n.open(path, 0, &err)) << err;
	EXPECT_TRUE(n.send("READY=1\nSTATUS=learning background"));
	EXPECT_EQ(receive(fd), "READY=1\nSTATUS=learning background");
	::close(fd);
	::unlink(path.c_str());
	// Nobody listens any more: the send fails and is counted, never blocks.
	EXPECT_FALSE(n.send("WATCHDOG=1"));
	EXPECT_EQ(n.failures(), 1u);

	::unsetenv("NOTIFY_SOCKET");
	mocapi::hal::SystemdNotifier none;
	ASSERT_TRUE(none.openFromEnvironment(&err));
	EXPECT_FALSE(none.enabled());
	EXPECT_TRUE(none.send("READY=1"));
	mocapi::hal::SystemdNotifier bad;
	EXPECT_FALSE(bad.open("relative/path", 0, &err));
	EXPECT_NE(err.find("NOTIFY_SOCKET"), std::string::npos);
}
