// `mocapi setup` (firmware/src/app/setup.hpp) against a fake machine: a folder with /dev,
// sysfs and the udev database of two USB cameras (one of them with its metadata node), a
// fake V4L2 kernel for the listing, and recorded helper programs. Checks the udev rule and the
// configuration edit byte for byte, the interactive path fed by a stream, and that no file
// is changed or replaced when a check fails.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "app/setup.hpp"
#include "fake_v4l2.hpp"
#include "hal/udev_info.hpp"
#include "live/run_config.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace mocapi;

namespace {

// A configuration in the shape of run.conf.example: comments, a commented-out device line
// in [camera.left], none in [camera.right], an inline comment.
const char *const kConfig = "# run configuration\n"
			    "[run]\n"
			    "calibration = calib.txt\n"
			    "\n"
			    "[camera.left]\n"
			    "# v4l2: the node, preferably a stable link\n"
			    "# device = /dev/v4l/by-path/example\n"
			    "source = v4l2\n"
			    "# trailing comment of the left camera\n"
			    "\n"
			    "[camera.right]\n"
			    "source = replay   # the board's stand-in\n"
			    "\n"
			    "[video]\n"
			    "width = 640\n"
			    "height = 480\n";

const char *const kConfigAfter = "# run configuration\n"
				 "[run]\n"
				 "calibration = calib.txt\n"
				 "\n"
				 "[camera.left]\n"
				 "# v4l2: the node, preferably a stable link\n"
				 "# device = /dev/v4l/by-path/example\n"
				 "device = /dev/mocapi/cam-left\n"
				 "source = v4l2\n"
				 "# trailing comment of the left camera\n"
				 "\n"
				 "[camera.right]\n"
				 "device = /dev/mocapi/cam-right\n"
				 "source = v4l2   # the board's stand-in\n"
				 "\n"
				 "[video]\n"
				 "width = 640\n"
				 "height = 480\n";

const char *const kRulesByPath =
    "# mocapi cameras: written by `mocapi setup` (run it again to change them).\n"
    "# Each camera's capture node (ATTR{index} 0; a UVC camera's second node carries metadata)\n"
    "# gets a stable name under /dev/mocapi, matched by its USB port (ID_PATH) or serial (ID_SERIAL).\n"
    "SUBSYSTEM==\"video4linux\", ATTR{index}==\"0\", ENV{ID_PATH}==\"pci-0000:00:14.0-usb-0:2:1.0\", "
    "SYMLINK+=\"mocapi/cam-left\", GROUP=\"video\"\n"
    "SUBSYSTEM==\"video4linux\", ATTR{index}==\"0\", ENV{ID_PATH}==\"pci-0000:00:14.0-usb-0:1:1.0\", "
    "SYMLINK+=\"mocapi/cam-right\", GROUP=\"video\"\n";

class Setup : public ::testing::Test {
protected:
	void SetUp() override
	{
		root = mocapi::test::tempPath(std::string("setup_") +
					      ::testing::UnitTest::GetInstance()->current_test_info()->name());
		fs::remove_all(root);
		// Camera A on USB port 1: video0 (capture) and video1 (metadata); camera B on port 2:
		// video2, video3.
		const char *port[2] = {"pci-0000:00:14.0-usb-0:1:1.0", "pci-0000:00:14.0-usb-0:2:1.0"};
		const char *serial[2] = {"046d_HD_Pro_Webcam_C920_AAA111", "046d_HD_Pro_Webcam_C920_BBB222"};
		for (int n = 0; n < 4; ++n) {
			const std::string name = "video" + std::to_string(n);
			mocapi::test::writeFile(root / "dev" / name, "");
			mocapi::test::writeFile(root / "sys/class/video4linux" / name / "dev", "81:" + std::to_string(n) + "\n");
			mocapi::test::writeFile(root / "sys/class/video4linux" / name / "index", std::to_string(n % 2) + "\n");
			mocapi::test::writeFile(root / ("udev/data/c81:" + std::to_string(n)),
			     "I:123\nE:ID_PATH=" + std::string(port[n / 2]) + "\nE:ID_SERIAL=" +
				 serial[n / 2] + "\nE:ID_SERIAL_SHORT=" +
				 std::string(serial[n / 2]).substr(std::string(serial[n / 2]).rfind('_') + 1) +
				 "\nG:uaccess\n");
		}
		fs::create_directories(root / "dev/v4l");
		fs::create_directories(root / "rules.d");
		mocapi::test::writeFile(root / "etc/mocapi.conf", kConfig);
		::chmod((root / "etc/mocapi.conf").c_str(), 0640);
		fake.paths = {(root / "dev/video0").string(), (root / "dev/video2").string()};
		fake.modes = {{V4L2_PIX_FMT_YUYV, 640, 480, {30}}};
		opt.configPath = (root / "etc/mocapi.conf").string();
		opt.rulesPath = (root / "rules.d/61-mocapi-cameras.rules").string();
		opt.devDir = (root / "dev").string();
		opt.dirs = {(root / "sys").string(), (root / "udev").string(), (root / "dev/v4l").string()};
		opt.have = [this](const std::string &p) { return p == "udevadm" ? haveUdevadm : haveSystemctl; };
		opt.run = [this](const std::vector<std::string> &argv, std::string *) {
			std::string line;
			for (const std::string &a : argv)
				line += (line.empty() ? "" : " ") + a;
			ran.push_back(line);
			return 0;
		};
	}
	void TearDown() override { fs::remove_all(root); }

	int run(const std::string &input = "")
	{
		std::FILE *in = fmemopen(const_cast<char *>(input.data()), input.size() + 1, "r");
		if (input.empty()) {
			std::fclose(in);
			in = std::tmpfile(); // empty: end of input at the first prompt
		}
		char *buf = nullptr;
		size_t len = 0;
		std::FILE *out = open_memstream(&buf, &len);
		err.clear();
		const int rc = fw::runSetup(opt, fake, in, out, &err);
		std::fclose(out);
		std::fclose(in);
		output.assign(buf, len);
		std::free(buf);
		return rc;
	}
	std::string dev(int n) const { return (root / "dev" / ("video" + std::to_string(n))).string(); }

	fs::path root;
	test::FakeV4l2 fake;
	fw::SetupOptions opt;
	bool haveUdevadm = true, haveSystemctl = true;
	std::vector<std::string> ran;
	std::string err, output;
};

TEST_F(Setup, NonInteractiveByPathWritesTheRuleAndEditsTheConfig)
{
	opt.left = dev(2);
	opt.right = dev(0);
	opt.yes = true;
	ASSERT_EQ(run(), 0) << err << "\n" << output;
	EXPECT_EQ(mocapi::test::readFile(opt.rulesPath), kRulesByPath);
	EXPECT_EQ(mocapi::test::readFile(opt.configPath), kConfigAfter);
	// The configuration keeps its mode (the service's user reads it through its group).
	EXPECT_EQ(fs::status(opt.configPath).permissions() & fs::perms::mask,
		  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
	EXPECT_EQ(fs::status(opt.rulesPath).permissions() & fs::perms::mask,
		  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
		      fs::perms::others_read);
	const std::vector<std::string> want = {
	    "udevadm control --reload-rules",
	    "udevadm trigger --action=change --subsystem-match=video4linux",
	    "udevadm settle --timeout=10"};
	EXPECT_EQ(ran, want);
	EXPECT_NE(output.find("[camera.left] device = /dev/mocapi/cam-left (was not set)"), std::string::npos) << output;
	EXPECT_NE(output.find("[camera.right] source = v4l2 (was replay)"), std::string::npos) << output;
	EXPECT_NE(output.find("mocapi calibrate ~/calib --size 640x480"), std::string::npos) << output;
	EXPECT_NE(output.find("sudo cp ~/calib/calib.txt " + (root / "etc/calib.txt").string()), std::string::npos) << output;
	EXPECT_NE(output.find("sudo systemctl enable --now mocapi"), std::string::npos) << output;
	// No temporaries left beside the files.
	for (const fs::path &d : {root / "etc", root / "rules.d"})
		for (const auto &e : fs::directory_iterator(d))
			EXPECT_EQ(e.path().extension(), e.path().filename() == "mocapi.conf" ? ".conf" : ".rules")
			    << e.path();

	// Run again: nothing to write, the files stay the same inodes.
	struct stat before{}, after{};
	ASSERT_EQ(::stat(opt.configPath.c_str(), &before), 0);
	ran.clear();
	ASSERT_EQ(run(), 0) << err;
	ASSERT_EQ(::stat(opt.configPath.c_str(), &after), 0);
	EXPECT_EQ(after.st_ino, before.st_ino);
	EXPECT_NE(output.find("already says this"), std::string::npos) << output;
	EXPECT_NE(output.find("already names them"), std::string::npos) << output;
}

TEST_F(Setup, BySerial)
{
	opt.left = dev(0);
	opt.right = dev(2);
	opt.by = "serial";
	opt.yes = true;
	ASSERT_EQ(run(), 0) << err;
	EXPECT_EQ(mocapi::test::readFile(opt.rulesPath),
		  std::string("# mocapi cameras: written by `mocapi setup` (run it again to change them).\n"
			      "# Each camera's capture node (ATTR{index} 0; a UVC camera's second node carries metadata)\n"
			      "# gets a stable name under /dev/mocapi, matched by its USB port (ID_PATH) or serial (ID_SERIAL).\n") +
		      "SUBSYSTEM==\"video4linux\", ATTR{index}==\"0\", ENV{ID_SERIAL}==\"046d_HD_Pro_Webcam_C920_AAA111\", "
		      "SYMLINK+=\"mocapi/cam-left\", GROUP=\"video\"\n"
		      "SUBSYSTEM==\"video4linux\", ATTR{index}==\"0\", ENV{ID_SERIAL}==\"046d_HD_Pro_Webcam_C920_BBB222\", "
		      "SYMLINK+=\"mocapi/cam-right\", GROUP=\"video\"\n");
}

TEST_F(Setup, InteractiveFedByStdin)
{
	// A wrong answer first, then camera 2 (video2) left, 1 (video0) right, default port, yes.
	ASSERT_EQ(run("7\n2\n1\n\ny\n"), 0) << err << "\n" << output;
	EXPECT_EQ(mocapi::test::readFile(opt.rulesPath), kRulesByPath);
	EXPECT_EQ(mocapi::test::readFile(opt.configPath), kConfigAfter);
	EXPECT_NE(output.find("  1) " + dev(0)), std::string::npos) << output;
	EXPECT_NE(output.find("  2) " + dev(2)), std::string::npos) << output;
	// The fake kernel answers only on the capture nodes: the others are not offered.
	EXPECT_EQ(output.find(dev(1)), std::string::npos) << output;
	EXPECT_NE(output.find("a number from 1 to 2"), std::string::npos) << output;
	EXPECT_NE(output.find("serial 046d_HD_Pro_Webcam_C920_AAA111"), std::string::npos) << output;
}

TEST_F(Setup, AnsweringNoOrEndOfInputChangesNothing)
{
	EXPECT_EQ(run("1\n2\nserial\nn\n"), 1);
	EXPECT_EQ(err, "setup: nothing changed");
	EXPECT_EQ(run("1\n"), 1);
	EXPECT_NE(err.find("end of the input"), std::string::npos) << err;
	EXPECT_FALSE(fs::exists(opt.rulesPath));
	EXPECT_EQ(mocapi::test::readFile(opt.configPath), kConfig);
	EXPECT_TRUE(ran.empty());
}

TEST_F(Setup, RefusesWhatCannotWork)
{
	opt.yes = true;
	opt.left = dev(0);
	opt.right = dev(0);
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("the same device"), std::string::npos) << err;
	opt.right = dev(1);
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("is node index 1 of its device, not the capture node"), std::string::npos) << err;
	opt.right = dev(2);
	// Two cameras without serial numbers have one ID_SERIAL: only their ports tell them apart.
	mocapi::test::writeFile(root / "udev/data/c81:0", "E:ID_PATH=a\nE:ID_SERIAL=046d_C270\n");
	mocapi::test::writeFile(root / "udev/data/c81:2", "E:ID_PATH=b\nE:ID_SERIAL=046d_C270\n");
	opt.by = "serial";
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("has no serial number"), std::string::npos) << err;
	mocapi::test::writeFile(root / "udev/data/c81:0", "E:ID_PATH=a*\n");
	opt.by = "path";
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("cannot be matched exactly"), std::string::npos) << err;
	opt.left = (root / "nowhere").string();
	EXPECT_EQ(run(), 1);
	opt.left.clear();
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("give both --left and --right"), std::string::npos) << err;
	EXPECT_FALSE(fs::exists(opt.rulesPath));
	EXPECT_EQ(mocapi::test::readFile(opt.configPath), kConfig);
	EXPECT_TRUE(ran.empty());
}

TEST_F(Setup, NeverReplacesARulesFileItDidNotWrite)
{
	mocapi::test::writeFile(opt.rulesPath, "# the user's own rules\n");
	opt.left = dev(0);
	opt.right = dev(2);
	opt.yes = true;
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("was not written by mocapi setup"), std::string::npos) << err;
	EXPECT_EQ(mocapi::test::readFile(opt.rulesPath), "# the user's own rules\n");
	EXPECT_EQ(mocapi::test::readFile(opt.configPath), kConfig);
	opt.configPath = (root / "etc/missing.conf").string();
	fs::remove(opt.rulesPath);
	EXPECT_EQ(run(), 1);
	EXPECT_NE(err.find("missing.conf"), std::string::npos) << err;
	EXPECT_FALSE(fs::exists(opt.rulesPath)) << "nothing is written when the config is missing";
}

TEST_F(Setup, EnableStartsTheServiceOnlyWithACalibration)
{
	opt.left = dev(0);
	opt.right = dev(2);
	opt.yes = true;
	opt.enable = true;
	haveUdevadm = false;
	ASSERT_EQ(run(), 0) << err;
	EXPECT_EQ(ran, std::vector<std::string>{"systemctl enable mocapi.service"});
	EXPECT_NE(output.find("udevadm not found"), std::string::npos) << output;
	EXPECT_NE(output.find("not started: " + (root / "etc/calib.txt").string() + " is missing"), std::string::npos) << output;
	mocapi::test::writeFile(root / "etc/calib.txt", "calibration\n");
	ran.clear();
	ASSERT_EQ(run(), 0) << err;
	EXPECT_EQ(ran, std::vector<std::string>{"systemctl enable --now mocapi.service"});
}

TEST(SetupIni, EditsKeepEveryOtherByte)
{
	std::string t = "a = 1\n[s]\n; k = example\nk2 = x\n[t]\nk = 9 ; note\n";
	std::string old;
	EXPECT_TRUE(fw::setIniValue(&t, "t", "k", "10", &old));
	EXPECT_EQ(old, "9");
	EXPECT_EQ(t, "a = 1\n[s]\n; k = example\nk2 = x\n[t]\nk = 10 ; note\n");
	EXPECT_FALSE(fw::setIniValue(&t, "t", "k", "10", &old));
	EXPECT_TRUE(fw::setIniValue(&t, "s", "k", "v", &old));
	EXPECT_EQ(old, "");
	EXPECT_EQ(t, "a = 1\n[s]\n; k = example\nk = v\nk2 = x\n[t]\nk = 10 ; note\n");
	EXPECT_TRUE(fw::setIniValue(&t, "u", "k", "w", &old));
	EXPECT_EQ(t, "a = 1\n[s]\n; k = example\nk = v\nk2 = x\n[t]\nk = 10 ; note\n\n[u]\nk = w\n");
	EXPECT_EQ(fw::iniValue(t, "t", "k"), "10");
	EXPECT_EQ(fw::iniValue(t, "s", "k2"), "x");
	EXPECT_EQ(fw::iniValue(t, "s", "nope"), "");
	std::string noNewline = "[s]\nk = 1";
	EXPECT_TRUE(fw::setIniValue(&noNewline, "s", "k", "2", &old));
	EXPECT_EQ(noNewline, "[s]\nk = 2\n");
}

// The packaged configuration (run.conf.example) edited by setup is still one the daemon's
// reader accepts, and names the stable cameras; only the two device lines are added.
TEST(SetupIni, TheRunExampleStaysValid)
{
	const std::string path = std::string(MOCAPI_SOURCE_DIR) + "/firmware/src/live/run.conf.example";
	const std::string before = mocapi::test::readFile(path);
	std::string t = before, old;
	for (const char *side : {"left", "right"}) {
		fw::setIniValue(&t, std::string("camera.") + side, "device",
				std::string("/dev/mocapi/cam-") + side, &old);
		fw::setIniValue(&t, std::string("camera.") + side, "source", "v4l2", &old);
	}
	EXPECT_EQ(t.size(), before.size() + 2 * std::string("device = /dev/mocapi/cam-left\n").size() + 1);
	fw::RunConfig cfg;
	std::string err;
	ASSERT_TRUE(fw::parseRunConfig(t, path, &cfg, &err)) << err;
	EXPECT_EQ(cfg.camera[0].device, "/dev/mocapi/cam-left");
	EXPECT_EQ(cfg.camera[1].device, "/dev/mocapi/cam-right");
}

TEST(SetupUdev, IdentityFromTheByPathLinkWithoutADatabase)
{
	const fs::path root = mocapi::test::tempPath("setup_link");
	fs::remove_all(root);
	mocapi::test::writeFile(root / "dev/video4", "");
	mocapi::test::writeFile(root / "sys/class/video4linux/video4/dev", "81:4\n");
	mocapi::test::writeFile(root / "sys/class/video4linux/video4/index", "0\n");
	fs::create_directories(root / "dev/v4l/by-path");
	fs::create_symlink("../../video4", root / "dev/v4l/by-path/platform-vivid-000-video-index0");
	hal::DeviceIdentity id;
	std::string err;
	ASSERT_TRUE(hal::identifyDevice((root / "dev/v4l/by-path/platform-vivid-000-video-index0").string(),
					{(root / "sys").string(), (root / "udev").string(), (root / "dev/v4l").string()},
					&id, &err))
	    << err;
	EXPECT_EQ(id.node, (root / "dev/video4").string());
	EXPECT_EQ(id.index, 0);
	EXPECT_EQ(id.idPath, "platform-vivid-000");
	EXPECT_FALSE(id.fromDatabase);
	EXPECT_TRUE(id.idSerial.empty());
	fs::remove_all(root);
}

} // namespace
