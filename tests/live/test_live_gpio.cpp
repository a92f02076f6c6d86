// `mocapi run` with the status LED and the button on gpio-sim lines, inside the test VM
// (tools/vm/run.sh --setup vivid,gpio-sim): the run configuration names boards/vm-sim, whose
// cameras are vivid's two capture nodes and whose LED (GPIO17, active high) and button (GPIO27,
// active low, pull-up) are gpio-sim lines found by name. The test presses the button through
// the simulator (pull-down on the line = pressed) and reads the LED back from what the output
// drives (sim_gpio0/value): learning the background at start-up (LED blinking at 1 Hz), then
// tracking (LED on, packets), a short press stops streaming (packets stop, LED off), another
// starts it (packets begin, LED on), a long press learns the background again (LED
// blinking at 1 Hz, then tracking: LED on), a camera disconnected (vivid's Disconnect control)
// is a fault (LED blinking at 5 Hz) until the camera is reopened (tracking, LED on). SIGTERM
// stops the daemon with exit 0.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <signal.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hal/clock.hpp"
#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "support/files.hpp"
#include "support/process.hpp"
#include "tiny_take.hpp"

extern char **environ;

namespace {

namespace fs = std::filesystem;
const std::string kMocapi = MOCAPI_BIN;
constexpr uint64_t kMs = 1'000'000;

// vivid's own controls (drivers/media/test-drivers/vivid/vivid-ctrls.c).
constexpr uint32_t kVividBase = 0x00f00000 | 0xf000;
constexpr uint32_t kOsdTextMode = kVividBase + 1; // 2: no text over the picture
constexpr uint32_t kDisconnect = kVividBase + 65;
constexpr uint32_t kTestPattern = 0x009f0903; // V4L2_CID_TEST_PATTERN; vivid's 5: 100% black

std::string env(const char *name)
{
	const char *v = std::getenv(name);
	return v ? v : "";
}

pid_t spawn(const std::string &cmd)
{
	const char *argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
	pid_t pid = -1;
	return posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char **>(argv), environ) ==
		       0
		   ? pid
		   : -1;
}

// The simulator's side of line `offset`.
std::string simFile(int offset, const char *what)
{
	return env("MOCAPI_VM_GPIO_SIM") + "/sim_gpio" + std::to_string(offset) + "/" + what;
}

int ledValue()
{
	const std::string v = mocapi::test::readFile(simFile(0, "value"));
	return v.empty() ? -1 : v[0] - '0';
}

// The button (offset 1, active low): pressed = pulled down.
void press(bool down)
{
	std::ofstream(simFile(1, "pull")) << (down ? "pull-down" : "pull-up");
}

// The LED's level over `ms`, sampled every 5 ms: the times (ms from the start) of its changes.
struct LedTrace {
	int first = -1;
	int last = -1;
	std::vector<double> changesMs;
	int samples = 0;
	// Half periods: the spans between consecutive changes.
	[[nodiscard]] std::vector<double> halves() const
	{
		std::vector<double> h;
		for (size_t i = 1; i < changesMs.size(); ++i)
			h.push_back(changesMs[i] - changesMs[i - 1]);
		return h;
	}
	[[nodiscard]] double medianHalfMs() const
	{
		std::vector<double> h = halves();
		if (h.empty())
			return 0;
		std::sort(h.begin(), h.end());
		return h[h.size() / 2];
	}
};

LedTrace traceLed(int ms, const std::function<void()> &meanwhile = {})
{
	LedTrace t;
	const uint64_t t0 = mocapi::hal::monotonicNs();
	int prev = -1;
	while (mocapi::hal::monotonicNs() - t0 < uint64_t(ms) * kMs) {
		const int v = ledValue();
		if (t.first < 0)
			t.first = v;
		if (prev >= 0 && v != prev)
			t.changesMs.push_back(double(mocapi::hal::monotonicNs() - t0) / 1e6);
		prev = v;
		t.last = v;
		++t.samples;
		if (meanwhile)
			meanwhile();
		std::this_thread::sleep_for(std::chrono::milliseconds(5));
	}
	return t;
}

std::string describe(const LedTrace &t)
{
	char b[160];
	std::snprintf(b, sizeof b, "first %d last %d, %zu changes, median half period %.0f ms",
		      t.first, t.last, t.changesMs.size(), t.medianHalfMs());
	return b;
}

} // namespace

TEST(LiveGpio, ButtonStartsAndStopsStreamingAndTheLedFollowsTheStates)
{
	ASSERT_NE(env("MOCAPI_VM"), "") << "runs inside the test VM (--setup vivid,gpio-sim)";
	ASSERT_NE(env("MOCAPI_VM_GPIO_SIM"), "") << "no gpio-sim (--setup gpio-sim)";
	ASSERT_EQ(env("MOCAPI_VM_GPIO_LABEL"), "vm-sim") << "the label boards/vm-sim names";
	const std::string dir = "/tmp/mocapi-live-gpio";
	fs::remove_all(dir);
	mocapi::test::TinyTakeOptions t;
	t.width = 320;
	t.height = 180;
	t.frames = 2;
	mocapi::test::writeTinyTake(dir + "/take", t);
	mocapi::hal::UdpReceiver udp;
	std::string err;
	ASSERT_TRUE(udp.open("127.0.0.1:0", &err)) << err;
	// The board's cameras (vivid's capture nodes, their webcam input 1 at 320x180 and 30 fps,
	// showing a plain black test pattern without text, so that learning and tracking a pair
	// take little of the one emulated CPU) and GPIO lines; packets to this test's port. No
	// background yet: the daemon learns it first.
	char controls[96];
	std::snprintf(controls, sizeof controls, "0x%x=5, 0x%x=2", kTestPattern, kOsdTextMode);
	mocapi::test::writeFile(
	    dir + "/gpio.conf",
	    std::string("[run]\nboard = ") + MOCAPI_SOURCE_DIR +
		"/boards/vm-sim/board.conf\n"
		"calibration = take/calib.txt\ndetection = take/mocapi.conf\n"
		"background = bg\nbackground_frames = 100\nstatus_interval_s = 1\n"
		"[camera.left]\ninput = 1\n[camera.right]\ninput = 1\n"
		"[video]\nwidth = 320\nheight = 180\nfps = 30\nformat = yuyv\n[controls]\nextra = " +
		controls + "\n[output]\nudp = 127.0.0.1:" + std::to_string(udp.port()) + "\n");
	press(false);
	const pid_t pid =
	    spawn("exec '" + kMocapi + "' run --config '" + dir + "/gpio.conf' 2>'" + dir + "/run.out'");
	ASSERT_GT(pid, 0);

	size_t packets = 0;
	auto drain = [&] {
		uint8_t buf[4096];
		long n;
		while ((n = udp.receive(buf, sizeof(buf), 0)) > 0) {
			mc_pose p;
			if (mc_parse(buf, size_t(n), &p) == MC_OK)
				++packets;
		}
	};
	// Waits for `text` in the daemon's log past its first `from` bytes.
	auto waitLog = [&](const std::string &text, int ms, size_t from = 0) {
		const uint64_t t0 = mocapi::hal::monotonicNs();
		while (mocapi::hal::monotonicNs() - t0 < uint64_t(ms) * kMs) {
			drain();
			if (mocapi::test::readFile(dir + "/run.out").find(text, from) != std::string::npos)
				return true;
			std::this_thread::sleep_for(std::chrono::milliseconds(10));
		}
		return false;
	};
	auto count = [&](int ms) {
		const size_t before = packets;
		const uint64_t t0 = mocapi::hal::monotonicNs();
		while (mocapi::hal::monotonicNs() - t0 < uint64_t(ms) * kMs) {
			drain();
			std::this_thread::sleep_for(std::chrono::milliseconds(5));
		}
		return packets - before;
	};
	auto shortPress = [&] {
		press(true);
		std::this_thread::sleep_for(std::chrono::milliseconds(150));
		press(false);
	};

	ASSERT_TRUE(waitLog("; learning background\n", 60000)) << mocapi::test::readFile(dir + "/run.out");
	// The LED and the button opened (else a warning names the board file and the line).
	EXPECT_EQ(mocapi::test::readFile(dir + "/run.out").find("board.conf: status LED"), std::string::npos)
	    << mocapi::test::readFile(dir + "/run.out");
	EXPECT_EQ(mocapi::test::readFile(dir + "/run.out").find("board.conf: button"), std::string::npos)
	    << mocapi::test::readFile(dir + "/run.out");
	// 1 Hz: 500 ms on, 500 ms off, sampled every 5 ms by a process sharing one vCPU with the
	// daemon; the daemon sets the LED between pairs, so a change comes late by up to one pair's
	// work, and a guest emulated on a loaded machine stalls now and then for a few hundred ms.
	// The bounds tell slow blinking from fast blinking and from steady; the patterns' exact
	// timing on gpio-sim is tests/gpio's (GpioVm.LedPatternsTimedOnTheLine).
	auto expectSlowBlink = [&](const LedTrace &l, const char *what) {
		std::printf("%s: %s\n", what, describe(l).c_str());
		EXPECT_GE(l.changesMs.size(), 2u) << what << ": " << describe(l);
		if (l.changesMs.size() >= 2) {
			EXPECT_GE(l.medianHalfMs(), 350) << what << ": " << describe(l);
			EXPECT_LE(l.medianHalfMs(), 1100) << what << ": " << describe(l);
		}
	};
	auto expectSteady = [&](const LedTrace &l, int level, const char *what) {
		std::printf("%s: %s\n", what, describe(l).c_str());
		EXPECT_EQ(l.first, level) << what << ": " << describe(l);
		EXPECT_TRUE(l.changesMs.empty()) << what << ": " << describe(l);
	};

	// Learning the background at start-up: slow blink; then tracking: on, packets flow.
	expectSlowBlink(traceLed(2500, drain), "learning at start-up");
	ASSERT_TRUE(waitLog("background learned", 90000)) << mocapi::test::readFile(dir + "/run.out");
	std::this_thread::sleep_for(std::chrono::milliseconds(400));
	expectSteady(traceLed(600, drain), 1, "tracking");
	const size_t streamed = count(1000);
	std::printf("tracking: %zu packets in 1 s\n", streamed);
	EXPECT_GT(streamed, 5u) << mocapi::test::readFile(dir + "/run.out");

	// Short press: idle, packets stop, LED off.
	size_t mark = mocapi::test::readFile(dir + "/run.out").size();
	shortPress();
	ASSERT_TRUE(waitLog("button: idle", 5000, mark)) << mocapi::test::readFile(dir + "/run.out");
	(void)count(200); // packets of pairs already in the pipeline
	EXPECT_EQ(count(800), 0u) << "packets stop";
	expectSteady(traceLed(600, drain), 0, "idle");

	// Short press again: tracking, packets begin, LED on.
	mark = mocapi::test::readFile(dir + "/run.out").size();
	shortPress();
	ASSERT_TRUE(waitLog("button: tracking", 5000, mark)) << mocapi::test::readFile(dir + "/run.out");
	std::this_thread::sleep_for(std::chrono::milliseconds(400));
	expectSteady(traceLed(500, drain), 1, "tracking again");
	EXPECT_GT(count(1000), 5u) << "packets begin";

	// Long press (held 2 s): learning the background (slow blink), then tracking (on). The
	// LED stays on until the hold reaches 1.5 s and the daemon has made fresh detectors.
	const size_t logBefore = mocapi::test::readFile(dir + "/run.out").size();
	press(true);
	const LedTrace held = traceLed(2000, drain);
	press(false);
	std::printf("held: %s\n", describe(held).c_str());
	EXPECT_EQ(held.first, 1) << describe(held);
	if (!held.changesMs.empty()) {
		EXPECT_GE(held.changesMs[0], 1450) << describe(held);
	}
	ASSERT_TRUE(waitLog("button: learning the background", 20000, logBefore))
	    << mocapi::test::readFile(dir + "/run.out");
	expectSlowBlink(traceLed(2500, drain), "learning after a long press");
	ASSERT_TRUE(waitLog("background learned (100 pairs)\n", 90000, logBefore))
	    << mocapi::test::readFile(dir + "/run.out");
	EXPECT_EQ(mocapi::test::readFile(dir + "/run.out").substr(logBefore).find("button: idle"), std::string::npos)
	    << "the long press's release is no short press";
	std::this_thread::sleep_for(std::chrono::milliseconds(400));
	expectSteady(traceLed(500, drain), 1, "tracking after learning");
	EXPECT_GT(count(500), 2u) << "tracking after learning";

	// A fault: the left camera disconnected (vivid unregisters its nodes); fast blink.
	{
		const int fd = ::open("/dev/v4l/by-path/platform-vivid-000-video-index0", O_RDWR);
		ASSERT_GE(fd, 0);
		v4l2_control c{kDisconnect, 0};
		EXPECT_EQ(::ioctl(fd, VIDIOC_S_CTRL, &c), 0) << std::strerror(errno);
		::close(fd);
	}
	ASSERT_TRUE(waitLog("fault: ", 5000)) << mocapi::test::readFile(dir + "/run.out");
	const LedTrace fault = traceLed(1500, drain);
	std::printf("fault: %s\n", describe(fault).c_str());
	ASSERT_GE(fault.changesMs.size(), 8u) << describe(fault);
	EXPECT_GE(fault.medianHalfMs(), 60) << describe(fault);
	EXPECT_LE(fault.medianHalfMs(), 250) << describe(fault);
	// The V4L2 source reopens the camera by its stable name (vivid brings the node back on
	// open): tracking again 1 s after frames flow, the LED on.
	ASSERT_TRUE(waitLog("cameras back: tracking", 20000)) << mocapi::test::readFile(dir + "/run.out");
	std::this_thread::sleep_for(std::chrono::milliseconds(400));
	expectSteady(traceLed(500, drain), 1, "tracking after the fault");
	EXPECT_GT(count(500), 2u) << "packets again after the fault";

	ASSERT_EQ(kill(pid, SIGTERM), 0);
	const int rc = mocapi::test::waitExit(pid, 20);
	const std::string log = mocapi::test::readFile(dir + "/run.out");
	std::printf("%s", log.c_str());
	EXPECT_EQ(rc, 0) << log;
	EXPECT_NE(log.find("stopped (SIGTERM)"), std::string::npos);
}
