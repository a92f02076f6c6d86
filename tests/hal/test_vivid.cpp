// The V4L2 backend against the real vivid driver, inside the test VM (tools/vm, label vm):
// two vivid instances, each with an HDMI capture node (input 0) and an HDMI output node
// (output 0) that loops back to it.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <map>
#include <sys/ioctl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "hal/clock.hpp"
#include "hal/v4l2_source.hpp"
#include "support/vivid.hpp"
#include "take/y4m.hpp"
#include "tiny_take.hpp"
#include "want_format.hpp"

namespace mocapi {
namespace {

using namespace hal; // the subject under test
using test::wantFormat;

using test::kVividDisconnect;
using test::kVividDvSignalMode;
using test::kVividDvTimings;
using test::kVividLoopVideo;
using test::kVividOsdTextMode;
using test::kVividPercDropped;

std::string captureNode(int n)
{
	return test::vividNode(n, 0);
}

class Vivid : public ::testing::Test {
protected:
	void SetUp() override
	{
		if (!std::getenv("MOCAPI_VM"))
			GTEST_FAIL() << "runs inside the test VM (tools/vm/run.sh --setup vivid)";
		ASSERT_EQ(access(captureNode(0).c_str(), F_OK), 0)
		    << "no vivid: " << captureNode(0);
	}
};

hal::V4l2Options hdmi(int n)
{
	hal::V4l2Options o;
	o.path = captureNode(n);
	o.input = 0;
	return o;
}

void addExtra(hal::V4l2Options *o, uint32_t id, int32_t v)
{
	ASSERT_LT(o->settings.extraCount, hal::CameraSettings::kMaxExtra);
	o->settings.extra[size_t(o->settings.extraCount++)] = {id, v};
}

// Sets one control through a descriptor of its own, closed again.
int setControl(const std::string &node, uint32_t id, int32_t value)
{
	const int fd = ::open(node.c_str(), O_RDWR | O_NONBLOCK);
	if (fd < 0)
		return -errno;
	v4l2_control c{id, value};
	const int r = ::ioctl(fd, VIDIOC_S_CTRL, &c) < 0 ? -errno : 0;
	::close(fd);
	return r;
}

int32_t getControl(const std::string &node, uint32_t id)
{
	const int fd = ::open(node.c_str(), O_RDWR | O_NONBLOCK);
	v4l2_control c{id, -12345};
	if (fd >= 0) {
		(void)::ioctl(fd, VIDIOC_G_CTRL, &c);
		::close(fd);
	}
	return c.value;
}

TEST_F(Vivid, CamerasListsBothCaptureNodesWithTheirStableNames)
{
	const std::vector<hal::CameraInfo> cams = hal::listCameras(hal::systemV4l2Io());
	ASSERT_EQ(cams.size(), 2u) << "the two output nodes are left out";
	for (int n = 0; n < 2; ++n) {
		const hal::CameraInfo &c = cams[size_t(n)];
		EXPECT_EQ(c.error, "");
		EXPECT_EQ(c.driver, "vivid");
		EXPECT_EQ(c.bus, "platform:vivid-00" + std::to_string(n));
		// The VM names each node by path and by id (tools/vm/README.md); the by-path one
		// must be among them.
		ASSERT_GE(c.stableNames.size(), 1u);
		EXPECT_NE(std::find(c.stableNames.begin(), c.stableNames.end(), captureNode(n)),
			  c.stableNames.end())
		    << "stable names of " << c.node << " lack " << captureNode(n);
		ASSERT_GE(c.inputs.size(), 2u);
		EXPECT_TRUE(c.inputs[0].dvTimings);
		EXPECT_FALSE(c.inputs[1].dvTimings);
		const bool yuyv =
		    std::any_of(c.formats.begin(), c.formats.end(), [](const auto &f) {
			    return f.fourcc == V4L2_PIX_FMT_YUYV && !f.sizes.empty();
		    });
		EXPECT_TRUE(yuyv);
		for (const hal::CameraControlInfo &k : c.controls) {
			if (k.id == V4L2_CID_GAIN || k.id == V4L2_CID_AUTOGAIN ||
			    k.id == V4L2_CID_BRIGHTNESS) {
				EXPECT_TRUE(k.present) << k.name;
			}
			if (k.id == V4L2_CID_EXPOSURE_ABSOLUTE ||
			    k.id == V4L2_CID_WHITE_BALANCE_TEMPERATURE) {
				EXPECT_FALSE(k.present) << k.name;
			}
		}
	}
}

TEST_F(Vivid, NegotiatesSizeLayoutAndRateOnTheHdmiInput)
{
	hal::V4l2Source src(hdmi(0));
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	EXPECT_EQ(got.width, 640);
	EXPECT_EQ(got.height, 480);
	EXPECT_EQ(got.format, PixelFormat::kYuyv);
	EXPECT_EQ(got.stride, 1280);
	EXPECT_EQ(got.wireBytes, 640u * 480 * 2);
	const double fps = double(got.fpsNum) / got.fpsDen;
	EXPECT_NEAR(fps, 59.94, 0.01) << got.fpsNum << "/" << got.fpsDen << " (CEA 640x480p59.94)";
	std::printf("vivid HDMI: %dx%d %s, stride %d, %u bytes, %d/%d fps\n", got.width, got.height,
		    hal::pixelFormatName(got.format), got.stride, got.wireBytes, got.fpsNum,
		    got.fpsDen);

	// Another size and layout on the other instance (this one's buffers are taken).
	hal::V4l2Source nv12(hdmi(1));
	ASSERT_TRUE(nv12.open(wantFormat(1280, 720, 60, PixelFormat::kNv12), &got, &err)) << err;
	EXPECT_EQ(got.width, 1280);
	EXPECT_EQ(got.height, 720);
	EXPECT_EQ(got.format, PixelFormat::kNv12);
	EXPECT_EQ(got.stride, 1280);
	EXPECT_EQ(got.wireBytes, 1280u * 720 * 3 / 2);
	EXPECT_NEAR(double(got.fpsNum) / got.fpsDen, 60.0, 0.01);
	hal::V4l2Source busy(hdmi(1));
	EXPECT_FALSE(busy.open(wantFormat(640, 480, 60), &got, &err))
	    << "another reader streams it";
	std::printf("second reader: %s\n", err.c_str());

	hal::V4l2Source mjpeg(hdmi(0));
	EXPECT_FALSE(mjpeg.open(wantFormat(640, 480, 60, PixelFormat::kMjpeg), &got, &err));
	EXPECT_NE(err.find("offers YUYV"), std::string::npos) << err;

	hal::V4l2Source odd(hdmi(0));
	EXPECT_FALSE(odd.open(wantFormat(641, 480, 60), &got, &err));
	EXPECT_NE(err.find("no progressive DV timings of 641x480"), std::string::npos) << err;
}

TEST_F(Vivid, TheWebcamInputGivesTheRateItListsForTheSize)
{
	hal::V4l2Options o = hdmi(1);
	o.input = 1; // vivid's webcam: discrete sizes, each with its own frame intervals
	FrameFormat got;
	std::string err;
	{
		hal::V4l2Source src(o);
		ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
		EXPECT_EQ(got.width, 640);
		EXPECT_EQ(got.height, 480);
		EXPECT_LT(double(got.fpsNum) / got.fpsDen, 59.0)
		    << "640x480 is slower on this input";
		std::printf("vivid webcam 640x480: %d/%d fps\n", got.fpsNum, got.fpsDen);
	}
	hal::V4l2Source fast(o);
	ASSERT_TRUE(fast.open(wantFormat(320, 180, 60), &got, &err)) << err;
	EXPECT_EQ(got.width, 320);
	EXPECT_EQ(got.height, 180);
	EXPECT_NEAR(double(got.fpsNum) / got.fpsDen, 60.0, 0.01);
	ASSERT_TRUE(fast.start(&err)) << err;
	Frame f;
	ASSERT_EQ(fast.next(1000, &f, &err), SourceEvent::kFrame) << err;
	EXPECT_EQ(f.width, 320);
	EXPECT_EQ(f.stride[0], 640);
	fast.release(f);
}

TEST_F(Vivid, SixtyFramesASecondWithMonotonicTimestamps)
{
	hal::V4l2Source src(hdmi(0));
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	ASSERT_TRUE(src.start(&err)) << err;
	constexpr int kFrames = 240;
	std::vector<uint64_t> ts;
	std::vector<uint32_t> seq;
	Frame f;
	uint64_t wall0 = 0;
	while (int(ts.size()) < kFrames) {
		const SourceEvent e = src.next(1000, &f, &err);
		ASSERT_EQ(e, SourceEvent::kFrame) << err;
		if (ts.empty())
			wall0 = hal::monotonicNs();
		EXPECT_EQ(f.width, 640);
		EXPECT_EQ(f.stride[0], 1280);
		ts.push_back(f.captureNs);
		seq.push_back(f.sequence);
		src.release(f);
	}
	const uint64_t wall = hal::monotonicNs() - wall0;
	src.stop();
	// Spacing per sequence step: the driver's rate, whatever the (possibly starved) guest
	// dequeued; vivid stamps each frame with the kernel's monotonic time as it fills it.
	const double periodMs = 4200.0 / 251750.0 * 1e3; // 1 / (25.175 MHz / (800 x 525))
	int stalled = 0;
	uint64_t jumps = 0;
	std::vector<double> perStep;
	for (size_t i = 1; i < ts.size(); ++i) {
		ASSERT_GT(ts[i], ts[i - 1]) << "frame " << i;
		const uint32_t step = seq[i] - seq[i - 1];
		stalled += step == 0;
		jumps += step;
		if (step)
			perStep.push_back(double(ts[i] - ts[i - 1]) / 1e6 / step);
	}
	std::sort(perStep.begin(), perStep.end());
	const double p5 = perStep[perStep.size() / 20], p50 = perStep[perStep.size() / 2],
		     p95 = perStep[perStep.size() * 19 / 20];
	const double spacingMs = double(ts.back() - ts.front()) / double(jumps) / 1e6;
	const double dequeuedFps = double(kFrames - 1) / (double(wall) / 1e9);
	std::printf("vivid 640x480p59.94: %d frames; timestamps %.4f ms apart per sequence step "
		    "(%.3f fps; p5/p50/p95 %.2f/%.2f/%.2f ms); dequeued by the guest at %.2f fps, "
		    "%llu sequence gaps (%.1f%% lost to a starved guest), %d repeated sequence "
		    "number(s)\n",
		    kFrames, spacingMs, 1e3 / spacingMs, p5, p50, p95, dequeuedFps,
		    (unsigned long long)src.stats().sequenceGaps,
		    100.0 * double(src.stats().sequenceGaps) / double(jumps + 1), stalled);
	::testing::Test::RecordProperty("fps_driver", std::to_string(1e3 / spacingMs));
	::testing::Test::RecordProperty("fps_dequeued", std::to_string(dequeuedFps));
	EXPECT_NEAR(spacingMs, periodMs, periodMs * 0.005);
	EXPECT_NEAR(p50, periodMs, 1.0);
	EXPECT_EQ(src.stats().backwardsTime, 0u);
	EXPECT_EQ(src.stats().corrupt, 0u);
	// Every frame lost between two delivered ones is counted.
	EXPECT_EQ(uint64_t(seq.back() - seq.front()) + stalled,
		  uint64_t(kFrames - 1) + src.stats().sequenceGaps);
	// Bounded below only loosely: the guest runs under TCG on a shared machine.
	EXPECT_GT(dequeuedFps, 10.0);
}

TEST_F(Vivid, ControlsAreSetByIdAndReadBack)
{
	hal::V4l2Options o = hdmi(0);
	o.settings.gain = 77;
	o.settings.exposure = 100;	 // vivid has none: reported missing
	o.settings.whiteBalanceK = 5000; // likewise
	o.settings.powerLineHz = 50;	 // likewise
	addExtra(&o, V4L2_CID_BRIGHTNESS, 100);
	addExtra(&o, V4L2_CID_CONTRAST, 200);
	addExtra(&o, V4L2_CID_SATURATION, 50);
	addExtra(&o, V4L2_CID_HUE, -20);
	hal::V4l2Source src(o);
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	std::map<uint32_t, hal::ControlResult> byId;
	for (const hal::ControlResult &c : src.controls()) {
		byId[c.id] = c;
		std::printf("  %-26s want %6d got %6d  %s\n", c.name, c.want, c.got,
			    hal::controlStatusName(c.status));
	}
	EXPECT_EQ(byId[V4L2_CID_AUTOGAIN].status, ControlStatus::kSet);
	EXPECT_EQ(byId[V4L2_CID_GAIN].status, ControlStatus::kSet);
	EXPECT_EQ(byId[V4L2_CID_GAIN].got, 77);
	for (uint32_t id :
	     {V4L2_CID_BRIGHTNESS, V4L2_CID_CONTRAST, V4L2_CID_SATURATION, V4L2_CID_HUE})
		EXPECT_EQ(byId[id].status, ControlStatus::kSet) << id;
	for (uint32_t id :
	     {uint32_t(V4L2_CID_EXPOSURE_AUTO), uint32_t(V4L2_CID_EXPOSURE_ABSOLUTE),
	      uint32_t(V4L2_CID_AUTO_WHITE_BALANCE), uint32_t(V4L2_CID_WHITE_BALANCE_TEMPERATURE),
	      uint32_t(V4L2_CID_EXPOSURE_AUTO_PRIORITY), uint32_t(V4L2_CID_FOCUS_AUTO),
	      uint32_t(V4L2_CID_POWER_LINE_FREQUENCY)})
		EXPECT_EQ(byId[id].status, ControlStatus::kMissing) << id;
	// What the driver holds, seen through another descriptor.
	EXPECT_EQ(getControl(captureNode(0), V4L2_CID_AUTOGAIN), 0);
	EXPECT_EQ(getControl(captureNode(0), V4L2_CID_GAIN), 77);
	EXPECT_EQ(getControl(captureNode(0), V4L2_CID_BRIGHTNESS), 100);
	EXPECT_EQ(getControl(captureNode(0), V4L2_CID_CONTRAST), 200);
	EXPECT_EQ(getControl(captureNode(0), V4L2_CID_HUE), -20);
}

TEST_F(Vivid, ARecordedTakeComesBackBitExactThroughTheLoopbackOnBothInstances)
{
	test::TinyTakeOptions t;
	t.width = 640;
	t.height = 480;
	t.frames = 20;
	const std::string dir = "/tmp/mocapi-vivid-take";
	test::writeTinyTake(dir, t);
	int w = 0, h = 0;
	const std::vector<std::vector<uint8_t>> frames[2] = {
	    test::yuyvFrames(dir + "/left.y4m", &w, &h),
	    test::yuyvFrames(dir + "/right.y4m", &w, &h)};
	ASSERT_EQ(frames[0].size(), 20u);
	ASSERT_EQ(w, 640);
	ASSERT_NE(frames[0][0], frames[1][0]);

	std::unique_ptr<hal::V4l2Source> src[2];
	test::VividOutput out[2];
	std::string err;
	for (int n = 0; n < 2; ++n) {
		hal::V4l2Options o = hdmi(n);
		addExtra(&o, kVividLoopVideo, 1);
		addExtra(&o, kVividOsdTextMode, 2);
		src[n] = std::make_unique<hal::V4l2Source>(o);
		FrameFormat got;
		ASSERT_TRUE(src[n]->open(wantFormat(640, 480, 60), &got, &err)) << err;
		ASSERT_TRUE(out[n].open(n, 6, &err)) << err;
		ASSERT_TRUE(src[n]->start(&err)) << err;
	}
	// Each take frame is queued on the output three times in a row (3 output periods), so
	// the capture, which copies the output's current frame, shows every one at least once.
	constexpr int kRepeat = 3;
	int pushed[2] = {0, 0};
	std::vector<int> seen[2]; // take frame index of each captured frame, -1 for no match
	const uint64_t t0 = hal::monotonicNs();
	while (hal::monotonicNs() - t0 < 20'000'000'000) {
		bool done = true;
		for (int n = 0; n < 2; ++n) {
			const int total = int(frames[n].size()) * kRepeat;
			while (
			    pushed[n] < total + 6 && out[n].ready() &&
			    out[n].push(frames[n][size_t(std::min(pushed[n], total - 1) / kRepeat)],
					&err))
				++pushed[n];
			Frame f;
			const SourceEvent e = src[n]->next(5, &f, &err);
			ASSERT_NE(e, SourceEvent::kError) << err;
			if (e == SourceEvent::kFrame) {
				int match = -1;
				for (size_t k = 0; k < frames[n].size() && match < 0; ++k)
					if (f.plane[0][1000] == frames[n][k][1000] &&
					    std::memcmp(f.plane[0], frames[n][k].data(),
							frames[n][k].size()) == 0)
						match = int(k);
				seen[n].push_back(match);
				src[n]->release(f);
			}
			done = done && !seen[n].empty() &&
			       std::count(seen[n].begin(), seen[n].end(),
					  int(frames[n].size()) - 1) >= 2;
		}
		if (done)
			break;
	}
	for (int n = 0; n < 2; ++n) {
		const auto first =
		    std::find_if(seen[n].begin(), seen[n].end(), [](int k) { return k >= 0; });
		ASSERT_NE(first, seen[n].end()) << "instance " << n << ": no frame came back";
		const auto last = std::find(first, seen[n].end(), int(frames[n].size()) - 1);
		ASSERT_NE(last, seen[n].end())
		    << "instance " << n << ": the last frame never came back";
		// From the first frame that came back to the last: every captured frame is one of
		// the take's, bit for bit, in order, none missing.
		std::vector<int> run(first, last + 1);
		EXPECT_EQ(run.front(), 0) << "instance " << n;
		int prev = run.front(), exact = 0;
		for (int k : run) {
			ASSERT_GE(k, prev)
			    << "instance " << n
			    << ": a captured frame matches no take frame or goes back";
			ASSERT_LE(k, prev + 1) << "instance " << n << ": take frame " << prev + 1
					       << " never came back";
			prev = k;
			++exact;
		}
		std::printf(
		    "instance %d: %d captured frames bit-exact, covering all %zu take frames; "
		    "%llu sequence gaps\n",
		    n, exact, frames[n].size(), (unsigned long long)src[n]->stats().sequenceGaps);
	}
}

TEST_F(Vivid, DisconnectMidStreamIsReportedOnceAndRecovered)
{
	hal::V4l2Options o = hdmi(1);
	addExtra(&o, V4L2_CID_BRIGHTNESS, 90);
	hal::V4l2Source src(o);
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	ASSERT_TRUE(src.start(&err)) << err;
	Frame f;
	uint32_t lastSeq = 0;
	for (int i = 0; i < 30; ++i) {
		ASSERT_EQ(src.next(1000, &f, &err), SourceEvent::kFrame) << err;
		lastSeq = f.sequence;
		src.release(f);
	}
	// Somebody else resets the brightness, then the driver "unplugs".
	ASSERT_EQ(setControl(captureNode(1), V4L2_CID_BRIGHTNESS, 128), 0);
	ASSERT_EQ(setControl(captureNode(1), kVividDisconnect, 0), 0);
	int disconnected = 0, timeouts = 0, frames = 0;
	uint64_t lostAt = 0, backAt = 0;
	const uint64_t t0 = hal::monotonicNs();
	while (frames < 30 && hal::monotonicNs() - t0 < 15'000'000'000) {
		const SourceEvent e = src.next(200, &f, &err);
		ASSERT_NE(e, SourceEvent::kError) << err;
		if (e == SourceEvent::kDisconnected) {
			++disconnected;
			lostAt = hal::monotonicNs();
			std::printf("disconnected: %s\n", err.c_str());
		}
		timeouts += e == SourceEvent::kTimeout;
		if (e == SourceEvent::kFrame) {
			if (disconnected && !backAt)
				backAt = hal::monotonicNs();
			if (disconnected)
				++frames;
			else
				lastSeq = f.sequence;
			src.release(f);
		}
	}
	ASSERT_EQ(disconnected, 1);
	ASSERT_EQ(frames, 30) << "no frames after the disconnect: " << src.reconnectError();
	EXPECT_EQ(src.stats().disconnects, 1u);
	EXPECT_EQ(src.stats().reconnects, 1u);
	EXPECT_GT(f.sequence, lastSeq) << "the sequence goes on";
	EXPECT_EQ(getControl(captureNode(1), V4L2_CID_BRIGHTNESS), 90) << "controls applied again";
	std::printf("back %.0f ms after the disconnect was seen, %d timeouts in between\n",
		    double(backAt - lostAt) / 1e6, timeouts);
}

TEST_F(Vivid, DroppedFramesAreCountedAsSequenceGaps)
{
	hal::V4l2Options o = hdmi(1);
	addExtra(&o, kVividPercDropped, 25);
	hal::V4l2Source src(o);
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	ASSERT_TRUE(src.start(&err)) << err;
	Frame f;
	uint32_t first = 0, last = 0;
	int repeats = 0; // a starved guest's vivid may stamp two frames with one number
	constexpr int kFrames = 150;
	for (int i = 0; i < kFrames; ++i) {
		ASSERT_EQ(src.next(1000, &f, &err), SourceEvent::kFrame) << err;
		if (i == 0)
			first = f.sequence;
		repeats += i > 0 && f.sequence == last;
		last = f.sequence;
		src.release(f);
	}
	const uint64_t gaps = src.stats().sequenceGaps;
	const double share = double(gaps) / double(gaps + kFrames);
	std::printf("25%% dropped by vivid: %llu gaps in %u sequence numbers (%.1f%%)\n",
		    (unsigned long long)gaps, last - first + 1, 100 * share);
	EXPECT_EQ(uint64_t(last - first + 1) + uint64_t(repeats), kFrames + gaps);
	EXPECT_GT(share, 0.12);
	EXPECT_LT(share, 0.60); // the drops plus what a starved guest loses
	ASSERT_EQ(setControl(captureNode(1), kVividPercDropped, 0), 0);
}

TEST_F(Vivid, ASignalChangeIsReportedAndTheFormatRestoredWhenItReturns)
{
	hal::V4l2Source src(hdmi(0));
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	ASSERT_TRUE(src.start(&err)) << err;
	Frame f;
	for (int i = 0; i < 10; ++i) {
		ASSERT_EQ(src.next(1000, &f, &err), SourceEvent::kFrame) << err;
		src.release(f);
	}
	// The HDMI source switches to 1280x720p60 (vivid: "selected DV timings").
	int menu720 = -1;
	{
		const int fd = ::open(captureNode(0).c_str(), O_RDWR | O_NONBLOCK);
		ASSERT_GE(fd, 0);
		for (uint32_t i = 0; i < 200 && menu720 < 0; ++i) {
			v4l2_querymenu m{};
			m.id = kVividDvTimings;
			m.index = i;
			if (::ioctl(fd, VIDIOC_QUERYMENU, &m) == 0 &&
			    std::strncmp(reinterpret_cast<char *>(m.name), "1280x720p60", 11) == 0)
				menu720 = int(i);
		}
		::close(fd);
	}
	ASSERT_GE(menu720, 0) << "vivid lists no 1280x720p60 timings";
	ASSERT_EQ(setControl(captureNode(0), kVividDvTimings, menu720), 0);
	ASSERT_EQ(setControl(captureNode(0), kVividDvSignalMode, 4), 0);
	SourceEvent e;
	int n = 0;
	while ((e = src.next(200, &f, &err)) == SourceEvent::kFrame && ++n < 100)
		src.release(f);
	ASSERT_EQ(e, SourceEvent::kError) << "no change reported";
	std::printf("reported: %s\n", err.c_str());
	EXPECT_NE(err.find("1280x720"), std::string::npos) << err;
	for (int i = 0; i < 5; ++i)
		EXPECT_EQ(src.next(200, &f, &err), SourceEvent::kTimeout);
	EXPECT_NE(src.reconnectError().find("1280x720"), std::string::npos) << src.reconnectError();
	// The source goes back to 640x480: the backend follows by itself.
	ASSERT_EQ(setControl(captureNode(0), kVividDvSignalMode, 0), 0);
	n = 0;
	while ((e = src.next(500, &f, &err)) == SourceEvent::kTimeout && ++n < 40) {
	}
	ASSERT_EQ(e, SourceEvent::kFrame) << err << " / " << src.reconnectError();
	EXPECT_EQ(f.width, 640);
	src.release(f);
	EXPECT_EQ(src.stats().reconnects, 1u);
}

} // namespace
} // namespace mocapi
