// The run configuration (live/run_config.hpp): the documented example parses, the board file
// supplies devices, video mode, GPIO roles and outputs, the run file overrides them, and bad
// input is an error naming FILE:LINE, the section and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "live/run_config.hpp"
#include "support/temp_dir.hpp"

using namespace mocapi::fw;
namespace fs = std::filesystem;

namespace {

std::string parseError(const std::string &text)
{
	RunConfig c;
	std::string err;
	EXPECT_FALSE(parseRunConfig(text, "/etc/mocapi/run.conf", &c, &err));
	return err;
}

const char *kMinimal = "[run]\n"
		       "calibration = calib.txt\n"
		       "detection = mocapi.conf\n"
		       "background = bg\n"
		       "[camera.left]\n"
		       "source = replay\n"
		       "file = /takes/a/left.y4m\n"
		       "[camera.right]\n"
		       "source = replay\n"
		       "file = /takes/a/right.y4m\n";

} // namespace

TEST(RunConfig, DocumentedExampleParses)
{
	RunConfig c;
	std::string err;
	const std::string example =
	    std::string(MOCAPI_SOURCE_DIR) + "/firmware/src/live/run.conf.example";
	ASSERT_TRUE(loadRunConfig(example, &c, &err)) << err;
	EXPECT_EQ(c.camera[0].kind, SourceKind::kV4l2);
	EXPECT_EQ(c.video.width, 640);
	EXPECT_EQ(c.video.fpsNum, 30);
	EXPECT_EQ(c.controls.exposureUs, 8000);
	EXPECT_EQ(c.controls.powerLine, CameraControls::PowerLine::k50Hz);
	EXPECT_EQ(c.udp, "192.168.1.100:9763");
	EXPECT_TRUE(c.vmc.empty());
	EXPECT_EQ(c.bvhFrames, 18000u);
	// The board names the GPIO lines.
	EXPECT_TRUE(c.haveLed);
	EXPECT_EQ(c.led.line, "GPIO17");
	EXPECT_TRUE(c.haveButton);
	EXPECT_TRUE(c.button.activeLow);
	EXPECT_EQ(c.button.bias, mocapi::hal::GpioLineSpec::Bias::kPullUp);
}

TEST(RunConfig, MinimalReplayConfigAndRelativePaths)
{
	RunConfig c;
	std::string err;
	ASSERT_TRUE(parseRunConfig(kMinimal, "/etc/mocapi/run.conf", &c, &err)) << err;
	EXPECT_EQ(c.calibration, "/etc/mocapi/calib.txt");
	EXPECT_EQ(c.detection, "/etc/mocapi/mocapi.conf");
	EXPECT_EQ(c.leftBgPath(), "/etc/mocapi/bg/left_bg.y4m");
	EXPECT_EQ(c.camera[1].file, "/takes/a/right.y4m");
	EXPECT_TRUE(c.realtime);
	EXPECT_FALSE(c.loop);
	EXPECT_EQ(c.maxSkewNs, 0u);
	EXPECT_TRUE(c.startTracking);
	EXPECT_EQ(c.statusIntervalNs, 5'000'000'000u);
	EXPECT_FALSE(c.haveLed);
	EXPECT_TRUE(c.udp.empty());
	EXPECT_TRUE(c.vmc.empty());
	EXPECT_TRUE(c.bvh.empty());
	EXPECT_EQ(c.bvhFrames, 18000u);
}

TEST(RunConfig, ReplayTakeFillsTheCamerasAndFiles)
{
	const fs::path dir = mocapi::test::tempPath("runcfg");
	fs::create_directories(dir / "take");
	std::ofstream(dir / "take" / "left.ts") << "0\n";
	RunConfig c;
	std::string err;
	ASSERT_TRUE(
	    parseRunConfig("[run]\nbackground = bg\n[replay]\ntake = take\npace = max\nloop = on\n"
			   "[pairing]\nmax_skew_ms = 2.5\n[output]\nudp = 127.0.0.1:9\nserial = "
			   "/dev/ttyGS0@115200\n",
			   (dir / "run.conf").string(), &c, &err))
	    << err;
	EXPECT_EQ(c.camera[0].kind, SourceKind::kReplay);
	EXPECT_EQ(c.camera[0].file, (dir / "take" / "left.y4m").string());
	EXPECT_EQ(c.camera[0].timestamps, (dir / "take" / "left.ts").string());
	EXPECT_EQ(c.camera[1].timestamps, "") << "no right.ts: the frame rate";
	EXPECT_EQ(c.camera[1].empty, (dir / "take" / "right_bg.y4m").string());
	EXPECT_EQ(c.calibration, (dir / "take" / "calib.txt").string());
	EXPECT_EQ(c.detection, (dir / "take" / "mocapi.conf").string());
	EXPECT_FALSE(c.realtime);
	EXPECT_TRUE(c.loop);
	EXPECT_EQ(c.maxSkewNs, 2'500'000u);
	EXPECT_EQ(c.serial, "/dev/ttyGS0@115200");
	fs::remove_all(dir);
}

TEST(RunConfig, BoardSuppliesDefaultsAndTheRunFileOverrides)
{
	const std::string board = std::string(MOCAPI_SOURCE_DIR) + "/boards/rpi4/board.conf";
	RunConfig c;
	std::string err;
	ASSERT_TRUE(parseRunConfig(
	    "[run]\nboard = " + board +
		"\ncalibration = /c\ndetection = /d\nbackground = /b\n"
		"[camera.right]\ndevice = /dev/video7\n[video]\nfps = 60\nformat = mjpeg\n"
		"[output]\nudp = off\n",
	    "/x/run.conf", &c, &err))
	    << err;
	EXPECT_EQ(c.camera[0].kind, SourceKind::kV4l2);
	EXPECT_NE(c.camera[0].device.find("/dev/v4l/by-path/"), std::string::npos);
	EXPECT_EQ(c.camera[1].device, "/dev/video7");
	EXPECT_EQ(c.video.width, 640) << "from the board";
	EXPECT_EQ(c.video.fpsNum, 60) << "from the run file";
	EXPECT_EQ(c.video.format, mocapi::hal::PixelFormat::kMjpeg);
	EXPECT_TRUE(c.udp.empty()) << "turned off";
	EXPECT_EQ(c.serial, "/dev/serial0@115200");
	EXPECT_EQ(c.led.chip, "pinctrl-bcm2711");
	// host-sim's GPIO lines are the in-process fake chip; its fake serial is no output.
	ASSERT_TRUE(parseRunConfig(
	    "[run]\nboard = " + std::string(MOCAPI_SOURCE_DIR) +
		"/boards/host-sim/board.conf\nbackground = /b\n[replay]\ntake = /t\n",
	    "/x/run.conf", &c, &err))
	    << err;
	EXPECT_TRUE(c.haveLed);
	EXPECT_EQ(c.led.chip, "fake");
	EXPECT_TRUE(c.haveButton);
	EXPECT_TRUE(c.serial.empty());
	EXPECT_EQ(c.camera[0].kind, SourceKind::kReplay);
	EXPECT_EQ(c.camera[0].file, "/t/left.y4m");
}

TEST(RunConfig, VmcAndBvhOutputs)
{
	RunConfig c;
	std::string err;
	ASSERT_TRUE(parseRunConfig(std::string(kMinimal) +
				       "[output]\nvmc = 127.0.0.1:39539\nbvh = takes/last.bvh\n"
				       "bvh_frames = 300\n",
				   "/etc/mocapi/run.conf", &c, &err))
	    << err;
	EXPECT_EQ(c.vmc, "127.0.0.1:39539");
	EXPECT_EQ(c.bvh, "/etc/mocapi/takes/last.bvh");
	EXPECT_EQ(c.bvhFrames, 300u);
	ASSERT_TRUE(parseRunConfig(std::string(kMinimal) + "[output]\nvmc = off\nbvh = off\n",
				   "/etc/mocapi/run.conf", &c, &err))
	    << err;
	EXPECT_TRUE(c.vmc.empty());
	EXPECT_TRUE(c.bvh.empty());
	EXPECT_EQ(parseError(std::string(kMinimal) + "[output]\nbvh_frames = 0\n"),
		  "/etc/mocapi/run.conf:12: [output] bvh_frames: frames 1..10000000 (got '0')");
}

TEST(RunConfig, BadInputNamesFileLineSectionAndKey)
{
	EXPECT_EQ(parseError(std::string(kMinimal) + "[video]\nwidht = 640\n"),
		  "/etc/mocapi/run.conf:12: [video] widht: unknown key");
	EXPECT_EQ(parseError(std::string(kMinimal) + "[cameras]\n"
						     "x = 1\n"),
		  "/etc/mocapi/run.conf:12: [cameras]: unknown section");
	EXPECT_EQ(parseError(std::string(kMinimal) + "[video]\nfps = fast\n"),
		  "/etc/mocapi/run.conf:12: [video] fps: a frame rate (30, 30000:1001, 29.97) (got "
		  "'fast')");
	EXPECT_EQ(parseError(std::string(kMinimal) + "[controls]\npower_line = 55\n"),
		  "/etc/mocapi/run.conf:12: [controls] power_line: 50, 60 or off (got '55')");
	EXPECT_EQ(
	    parseError(std::string(kMinimal) + "[pairing]\nmax_skew_ms = -1\n"),
	    "/etc/mocapi/run.conf:12: [pairing] max_skew_ms: milliseconds 0..1000 (got '-1')");
	EXPECT_EQ(parseError("[run]\nstart = later\n"),
		  "/etc/mocapi/run.conf:2: [run] start: 'tracking' or 'idle' (got 'later')");
	EXPECT_EQ(parseError("[run]\nbackground = a\nbackground = b\n"),
		  "/etc/mocapi/run.conf:3: [run] background: duplicate key");
	EXPECT_EQ(parseError("[run]\n[run]\n"), "/etc/mocapi/run.conf:2: [run]: duplicate section");
	EXPECT_EQ(parseError("key = 1\n"), "/etc/mocapi/run.conf:1: key: outside any [section]");
	EXPECT_EQ(parseError("[run]\njust words\n"),
		  "/etc/mocapi/run.conf:2: 'just words' is not key = value");
	EXPECT_EQ(
	    parseError("[camera.left]\nsource = usb\n"),
	    "/etc/mocapi/run.conf:2: [camera.left] source: replay, v4l2 or libcamera (got 'usb')");
	EXPECT_EQ(parseError("[camera.left]\nsource = v4l2\nfile = x.y4m\n"),
		  "/etc/mocapi/run.conf:3: [camera.left] file: only a replay camera has a file "
		  "(got 'x.y4m')");
	EXPECT_EQ(parseError("[camera.left]\nsource = v4l2\n"),
		  "/etc/mocapi/run.conf: missing [camera.left] device (and the board names none)");
	EXPECT_EQ(parseError("[run]\nboard = nowhere.conf\n"),
		  "/etc/mocapi/run.conf:2: [run] board: no such board file (got 'nowhere.conf')");
	std::string noBg = kMinimal;
	noBg.erase(noBg.find("background = bg\n"), 16);
	EXPECT_EQ(parseError(noBg),
		  "/etc/mocapi/run.conf: missing [run] background (the directory of "
		  "left_bg.y4m, right_bg.y4m)");
}

TEST(RunConfig, V4l2InputAndExtraControls)
{
	RunConfig c;
	std::string err;
	ASSERT_TRUE(parseRunConfig("[run]\ncalibration = /c\ndetection = /d\nbackground = /b\n"
				   "[camera.left]\nsource = v4l2\ndevice = /dev/video0\ninput = 0\n"
				   "[camera.right]\nsource = v4l2\ndevice = /dev/video2\n"
				   "[controls]\nextra = 0xf0f025=1, 10094873 = -3\n",
				   "/x/run.conf", &c, &err))
	    << err;
	EXPECT_EQ(c.camera[0].input, 0);
	EXPECT_EQ(c.camera[1].input, -1);
	ASSERT_EQ(c.controls.extraCount, 2);
	EXPECT_EQ(c.controls.extra[0].id, 0xf0f025u);
	EXPECT_EQ(c.controls.extra[0].value, 1);
	EXPECT_EQ(c.controls.extra[1].id, 10094873u);
	EXPECT_EQ(c.controls.extra[1].value, -3);
	EXPECT_EQ(parseError("[controls]\nextra = brightness=3\n"),
		  "/etc/mocapi/run.conf:2: [controls] extra: ID=VALUE, ... (IDs decimal or 0x "
		  "hexadecimal) "
		  "(got 'brightness=3')");
	EXPECT_EQ(
	    parseError("[camera.left]\nsource = replay\nfile = a.y4m\ninput = 1\n"),
	    "/etc/mocapi/run.conf:4: [camera.left] input: a replay camera has a file, not a device "
	    "(got '1')");
}
