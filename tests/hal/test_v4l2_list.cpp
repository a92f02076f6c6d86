// `mocapi cameras`' discovery against the fake kernel and a made-up /dev.
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <gtest/gtest.h>

#include "app/cameras.hpp"
#include "fake_v4l2.hpp"
#include "hal/v4l2_source.hpp"
#include "support/temp_dir.hpp"

namespace mocapi {
namespace {

namespace fs = std::filesystem;
using test::FakeV4l2;

TEST(V4l2List, ListsCaptureNodesWithStableNamesFormatsRatesAndControls)
{
	const fs::path dev = mocapi::test::freshTempDir("dev");
	fs::create_directories(dev / "v4l/by-id");
	for (const char *n : {"video0", "video1", "video10", "videoX", "media0"})
		std::ofstream(dev / n).put('x');
	fs::create_symlink("../../video10", dev / "v4l/by-id/usb-Cam-video-index0");

	FakeV4l2 fake;
	fake.paths = {(dev / "video10").string()};
	fake.modes = {{V4L2_PIX_FMT_YUYV, 640, 480, {15, 30}},
		      {V4L2_PIX_FMT_MJPEG, 640, 480, {60, 30}},
		      {V4L2_PIX_FMT_MJPEG, 1280, 720, {30}}};
	fake.controls[V4L2_CID_EXPOSURE_AUTO] = {0, 3, 1, 3, 3, V4L2_CTRL_TYPE_MENU};
	fake.controls[V4L2_CID_GAIN] = {0, 100, 1, 10, 20};
	const std::vector<hal::CameraInfo> cams = hal::listCameras(fake, dev.string());
	// video0, video1: not openable here (the fake knows only video10): listed with the error.
	ASSERT_EQ(cams.size(), 3u);
	EXPECT_EQ(cams[0].node, (dev / "video0").string());
	EXPECT_FALSE(cams[0].error.empty());
	const hal::CameraInfo &c = cams[2];
	EXPECT_EQ(c.node, (dev / "video10").string());
	EXPECT_EQ(c.error, "");
	ASSERT_EQ(c.stableNames.size(), 1u);
	EXPECT_NE(c.stableNames[0].find("by-id/usb-Cam-video-index0"), std::string::npos);
	EXPECT_EQ(c.driver, "fake");
	EXPECT_EQ(c.card, "Fake Camera");
	EXPECT_EQ(c.bus, "platform:fake");
	ASSERT_EQ(c.formats.size(), 2u);
	EXPECT_EQ(hal::fourccName(c.formats[0].fourcc), "YUYV");
	EXPECT_EQ(hal::fourccName(c.formats[1].fourcc), "MJPG");
	EXPECT_TRUE(c.formats[1].compressed);
	ASSERT_EQ(c.formats[1].sizes.size(), 2u);
	EXPECT_EQ(c.formats[1].sizes[1].width, 1280);
	ASSERT_EQ(c.formats[0].sizes.size(), 1u);
	ASSERT_EQ(c.formats[0].sizes[0].fps.size(), 2u);
	EXPECT_EQ(c.formats[0].sizes[0].fps[0][0], 30u) << "fastest first";
	bool sawAe = false, sawGain = false, sawWb = false;
	for (const hal::CameraControlInfo &k : c.controls) {
		if (k.id == V4L2_CID_EXPOSURE_AUTO) {
			sawAe = k.present;
			EXPECT_EQ(k.value, 3);
			EXPECT_EQ(k.menu.size(), 4u);
		}
		if (k.id == V4L2_CID_GAIN) {
			sawGain = k.present;
			EXPECT_EQ(k.maximum, 100);
			EXPECT_EQ(k.value, 20);
		}
		if (k.id == V4L2_CID_WHITE_BALANCE_TEMPERATURE)
			sawWb = !k.present;
	}
	EXPECT_TRUE(sawAe && sawGain && sawWb);
	EXPECT_EQ(fake.openDescriptors(), 0);

	// What `mocapi cameras` prints of it.
	std::FILE *f = std::tmpfile();
	std::string err;
	ASSERT_EQ(fw::runCameras(fake, dev.string(), false, f, &err), 0) << err;
	std::rewind(f);
	std::string printed(8192, '\0');
	printed.resize(std::fread(printed.data(), 1, printed.size(), f));
	std::fclose(f);
	for (const char *want : {"stable name   ", "by-id/usb-Cam-video-index0",
				 "driver fake, card \"Fake Camera\", bus platform:fake",
				 "YUYV fake format\n       640x480 @ 30, 15 fps",
				 "MJPG fake format, compressed\n       640x480 @ 60, 30 fps\n       1280x720 @ 30 fps",
				 "gain                     20 (0..100 step 1, default 10)",
				 "white balance (K)        absent", "3: item 3", "cannot use it: "})
		EXPECT_NE(printed.find(want), std::string::npos) << want << "\n--\n" << printed;

	// An output-only node is left out.
	fake.caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
	EXPECT_EQ(hal::listCameras(fake, dev.string()).size(), 2u);
	fs::remove_all(dev);
}

} // namespace
} // namespace mocapi
