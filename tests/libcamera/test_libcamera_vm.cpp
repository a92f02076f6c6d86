// The libcamera source on the kernel's vimc driver in the test VM (tools/vm/README.md,
// --setup vimc): libcamera 0.0.3's vimc pipeline gives packed RGB, which the source converts
// to YUYV; vimc has no exposure controls, so the source leaves it as it is. Also: the camera
// unbound and bound again (reopened by id), and `mocapi cameras` listing it.
#include <gtest/gtest.h>

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "hal/clock.hpp"
#include "hal/libcamera_source.hpp"
#include "support/thread_allocs.hpp"

using namespace mocapi::hal;

// Allocations are counted on this test's thread (libcamera's own threads are not counted).
using mocapi::test::threadAllocations;

namespace {

constexpr uint64_t kMs = 1'000'000;

struct Capture {
	int frames = 0;
	uint64_t firstNs = 0, lastNs = 0;
	uint32_t firstSeq = 0, lastSeq = 0;
	bool increasing = true;
	bool future = false;   // a capture time after the moment next() returned it
	uint64_t maxAgeNs = 0; // the oldest frame next() returned, by its capture time
	long nextAllocs = 0, releaseAllocs = 0;
	int yMin = 255, yMax = 0;
	int bar[8][3] = {}; // Y, U, V at the centre of each eighth of the middle row (last frame)
};

Capture capture(LibcameraSource &src, const FrameFormat &got, int n)
{
	Capture r;
	for (int i = 0; i < n; ++i) {
		Frame f;
		std::string err;
		const long a0 = threadAllocations();
		const SourceEvent e = src.next(2000, &f, &err);
		r.nextAllocs += threadAllocations() - a0;
		EXPECT_EQ(e, SourceEvent::kFrame) << err;
		if (e != SourceEvent::kFrame)
			break;
		const uint64_t now = monotonicNs();
		EXPECT_EQ(f.format, PixelFormat::kYuyv);
		EXPECT_EQ(f.width, got.width);
		EXPECT_EQ(f.height, got.height);
		EXPECT_EQ(f.stride[0], got.stride);
		if (f.captureNs > now)
			r.future = true;
		else
			r.maxAgeNs = std::max(r.maxAgeNs, now - f.captureNs);
		if (r.frames > 0 && (f.captureNs <= r.lastNs || f.sequence <= r.lastSeq))
			r.increasing = false;
		if (r.frames == 0) {
			r.firstNs = f.captureNs;
			r.firstSeq = f.sequence;
		}
		r.lastNs = f.captureNs;
		r.lastSeq = f.sequence;
		// Luma along the middle row.
		const uint8_t *row = f.plane[0] + size_t(f.height / 2) * size_t(f.stride[0]);
		for (int x = 0; x < f.width; ++x) {
			r.yMin = std::min<int>(r.yMin, row[2 * x]);
			r.yMax = std::max<int>(r.yMax, row[2 * x]);
		}
		for (int b = 0; b < 8; ++b) {
			const int x =
			    ((2 * b + 1) * f.width / 16) & ~1; // even: the pair's first pixel
			r.bar[b][0] = row[2 * x];
			r.bar[b][1] = row[2 * x + 1];
			r.bar[b][2] = row[2 * x + 3];
		}
		const long a1 = threadAllocations();
		src.release(f);
		r.releaseAllocs += threadAllocations() - a1;
		++r.frames;
	}
	return r;
}

} // namespace

TEST(LibcameraVm, CapturesFromVimc)
{
	ASSERT_NE(std::getenv("MOCAPI_VM"), nullptr)
	    << "runs inside the test VM only (tools/vm/run.sh --setup vimc)";
	std::vector<std::string> ids;
	std::string err;
	ASSERT_TRUE(listLibcameraCameras(&ids, &err)) << err;
	ASSERT_FALSE(ids.empty());
	std::printf("%s, cameras:", libcameraBackend().c_str());
	for (const auto &id : ids)
		std::printf(" '%s'", id.c_str());
	std::printf("\n");

	auto src = makeLibcameraSource(ids[0], &err);
	ASSERT_TRUE(src) << err;
	FrameFormat want;
	want.width = 640;
	want.height = 480;
	want.format = PixelFormat::kYuyv;
	FrameFormat got;
	ASSERT_TRUE(src->open(want, &got, &err)) << err;
	std::printf("negotiated %dx%d %s from %s\n", got.width, got.height,
		    pixelFormatName(got.format), pixelFormatName(got.wire));
	EXPECT_EQ(got.format, PixelFormat::kYuyv);
	EXPECT_GT(got.width, 0);
	EXPECT_GT(got.height, 0);
	EXPECT_LE(std::abs(got.width - 640), 8);
	EXPECT_EQ(got.height, 480);
	EXPECT_EQ(got.stride, 2 * got.width); // YUYV converted from RGB
	EXPECT_GE(got.wireBytes, uint32_t(3 * got.width * got.height)) << "packed RGB from vimc";
	EXPECT_EQ(src->pollFd() >= 0, true);

	ASSERT_TRUE(src->start(&err)) << err;
	pollfd p{src->pollFd(), POLLIN, 0};
	EXPECT_EQ(poll(&p, 1, 3000), 1) << "pollFd readable when a frame waits";
	const Capture r = capture(*src, got, 60);
	ASSERT_EQ(r.frames, 60);
	EXPECT_TRUE(r.increasing);
	EXPECT_FALSE(r.future) << "capture times are CLOCK_MONOTONIC, before their delivery";
	// Four requests at ~20 fps: a frame waits at most a few periods (more if the host stalls
	// the VM, hence the wide bound).
	EXPECT_LT(r.maxAgeNs, 2000 * kMs);
	std::printf("oldest frame delivered %.1f ms after its capture\n", double(r.maxAgeNs) / 1e6);
	const double fps = (r.frames - 1) / (double(r.lastNs - r.firstNs) / 1e9);
	std::printf(
	    "60 frames at %.1f fps, sequence %u..%u, gaps %llu, luma %d..%d on the middle row\n",
	    fps, r.firstSeq, r.lastSeq, (unsigned long long)src->stats().sequenceGaps, r.yMin,
	    r.yMax);
	EXPECT_GT(fps, 5.0);
	EXPECT_LT(fps, 70.0);
	EXPECT_EQ(src->stats().frames, 60u);
	EXPECT_EQ(src->stats().sequenceGaps, uint64_t(r.lastSeq - r.firstSeq + 1) - 60u);
	EXPECT_EQ(src->stats().backwardsTime, 0u);
	// vimc's sensor draws a test pattern: the row is not flat, and stays in the limited range.
	EXPECT_GT(r.yMax - r.yMin, 40);
	EXPECT_GE(r.yMin, 16);
	EXPECT_LE(r.yMax, 235);
	EXPECT_EQ(src->exposureState(), ExposureState::kNotAdjustable);
	// next() (waiting, taking the request over, converting) allocates nothing; release()
	// requeues the request, and what libcamera allocates inside queueRequest() is its own.
	std::printf("allocations on the caller's thread per frame: next() %.2f, release() %.2f\n",
		    double(r.nextAllocs) / r.frames, double(r.releaseAllocs) / r.frames);
	EXPECT_EQ(r.nextAllocs, 0);
	// Its default pattern is 75% colour bars: white, yellow, cyan, green, magenta, red, blue,
	// black, softened by vimc's debayering. White and black come through exactly (BT.601
	// limited range: Y 180 and 16, no chroma); in the coloured bars red and blue show on the
	// right side (V > U where red is strong, U > V where blue is), so R and B are not swapped.
	std::printf("bars (Y,U,V):");
	for (const auto &b : r.bar)
		std::printf(" (%d,%d,%d)", b[0], b[1], b[2]);
	std::printf("\n");
	constexpr int kWhite[3] = {180, 128, 128}, kBlack[3] = {16, 128, 128};
	for (int c = 0; c < 3; ++c) {
		EXPECT_NEAR(r.bar[0][c], kWhite[c], 3) << "white, component " << c;
		EXPECT_NEAR(r.bar[7][c], kBlack[c], 3) << "black, component " << c;
	}
	EXPECT_GT(r.bar[1][2] - r.bar[1][1], 60) << "yellow: V above U";
	EXPECT_GT(r.bar[2][1] - r.bar[2][2], 30) << "cyan: U above V";
	EXPECT_GT(r.bar[5][2] - r.bar[5][1], 60) << "red: V above U";
	EXPECT_GT(r.bar[6][1] - r.bar[6][2], 60) << "blue: U above V";

	// Stop and start again: the same requests and buffers go round once more.
	src->stop();
	Frame f;
	EXPECT_EQ(src->next(0, &f, &err), SourceEvent::kError) << "next() after stop()";
	ASSERT_TRUE(src->start(&err)) << err;
	const Capture again = capture(*src, got, 10);
	EXPECT_EQ(again.frames, 10);

	// Frames held, none released: every request completes once, pollFd() is readable exactly
	// while completed frames wait, and then next() times out.
	std::vector<Frame> held;
	for (;;) {
		Frame h;
		const SourceEvent e = src->next(1500, &h, &err);
		if (e != SourceEvent::kFrame) {
			EXPECT_EQ(e, SourceEvent::kTimeout) << err;
			break;
		}
		held.push_back(h);
		ASSERT_LE(held.size(), 64u);
		if (held.size() == 1)
			usleep(1000 * 1000); // the rest complete meanwhile
		pollfd q{src->pollFd(), POLLIN, 0};
		const int ready = poll(&q, 1, 0);
		// Readable now unless this was the last request.
		if (ready == 0) {
			EXPECT_EQ(src->next(0, &h, &err), SourceEvent::kTimeout);
			break;
		}
	}
	std::printf("requests in flight: %zu\n", held.size());
	EXPECT_GE(held.size(), 4u);
	for (const Frame &h : held)
		src->release(h);
	EXPECT_EQ(capture(*src, got, 5).frames, 5);
	src->stop();
}

TEST(LibcameraVm, UnknownCameraIdNamesTheOnesFound)
{
	ASSERT_NE(std::getenv("MOCAPI_VM"), nullptr);
	std::string err;
	auto src = makeLibcameraSource("no-such-camera", &err);
	ASSERT_TRUE(src) << err;
	FrameFormat got;
	EXPECT_FALSE(src->open(FrameFormat{}, &got, &err));
	EXPECT_NE(err.find("has no camera of that id (found: "), std::string::npos) << err;
}

TEST(LibcameraVm, SecondOpenOfTheSameCameraIsBusy)
{
	ASSERT_NE(std::getenv("MOCAPI_VM"), nullptr);
	std::string err;
	auto a = makeLibcameraSource("", &err);
	auto b = makeLibcameraSource("", &err);
	FrameFormat got;
	ASSERT_TRUE(a->open(FrameFormat{}, &got, &err)) << err;
	EXPECT_FALSE(b->open(FrameFormat{}, &got, &err));
	EXPECT_NE(err.find("in use"), std::string::npos) << err;
}

namespace {

// vimc's platform device under its driver ("vimc.0"), for unbinding it as an unplug would.
std::string vimcDevice()
{
	const std::string dir = "/sys/bus/platform/drivers/vimc";
	for (const auto &e : std::filesystem::directory_iterator(dir))
		if (e.path().filename().string().rfind("vimc", 0) == 0)
			return e.path().filename().string();
	return "";
}

bool writeSys(const std::string &path, const std::string &text)
{
	std::FILE *f = std::fopen(path.c_str(), "w");
	if (!f)
		return false;
	const bool ok = std::fputs(text.c_str(), f) >= 0;
	return std::fclose(f) == 0 && ok;
}

} // namespace

// `mocapi cameras` lists vimc's libcamera camera: its id, model and the pixel layouts with
// their sizes.
TEST(LibcameraVm, CamerasCommandListsTheLibcameraCamera)
{
	ASSERT_NE(std::getenv("MOCAPI_VM"), nullptr);
	std::vector<LibcameraCameraInfo> cams;
	std::string err;
	ASSERT_TRUE(describeLibcameraCameras(&cams, &err)) << err;
	ASSERT_FALSE(cams.empty());
	const LibcameraCameraInfo &c = cams[0];
	EXPECT_FALSE(c.model.empty());
	ASSERT_FALSE(c.formats.empty()) << c.error;
	bool readable = false;
	for (const auto &f : c.formats) {
		readable = readable || f.read;
		EXPECT_GT(f.max.width, 0) << f.name;
		EXPECT_GE(f.max.width, f.min.width) << f.name;
	}
	EXPECT_TRUE(readable) << "a layout mocapi reads (vimc: packed RGB)";
#ifdef MOCAPI_BIN // the program is built beside this test (tests/libcamera/CMakeLists.txt)
	const std::string out = "/tmp/mocapi-cameras.out";
	const int rc = std::system((std::string("'") + MOCAPI_BIN + "' cameras >" + out + " 2>&1").c_str());
	std::string text;
	if (std::FILE *f = std::fopen(out.c_str(), "r")) {
		char buf[4096];
		size_t n;
		while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
			text.append(buf, n);
		std::fclose(f);
	}
	std::printf("%s", text.c_str());
	ASSERT_EQ(rc, 0) << text;
	EXPECT_NE(text.find("libcamera " + c.id + "\n"), std::string::npos) << text;
	EXPECT_NE(text.find("  model \"" + c.model + "\""), std::string::npos) << text;
	EXPECT_NE(text.find("(converted to YUYV)"), std::string::npos) << text;
	EXPECT_NE(text.find("         sizes "), std::string::npos) << text;
	// vimc's raw video nodes are V4L2 capture devices too, listed first.
	EXPECT_NE(text.find("driver vimc"), std::string::npos) << text;
#endif
}

#ifdef MOCAPI_BIN
// The camera goes away while streaming (vimc's device unbound from its driver: the media and
// video nodes are removed under libcamera's open descriptors, as when a camera is unplugged)
// and comes back (bound again, the udev stand-ins remade). libcamera learns of removed and added
// devices only from udev's monitor, and the guest runs no udevd: libcamera keeps the dead
// camera, its requests never complete, and the source reports the loss once from that stall,
// then waits (timeouts, reconnectError() naming udev) without stopping a camera whose stop
// libcamera 0.0.3 cannot complete. The process survives, the source closes (the dead camera
// kept, as libcamera cannot tear it down), and a new process finds the rebound camera under the
// same id. (With udev, Camera::disconnected arrives instead and the same source reopens the
// id with back-off.) Last in this program: libcamera is unusable in it afterwards.
TEST(LibcameraVm, UnboundCameraIsReportedOnceAndTheReboundOneIsFoundUnderTheSameId)
{
	ASSERT_NE(std::getenv("MOCAPI_VM"), nullptr);
	const std::string dev = vimcDevice();
	ASSERT_FALSE(dev.empty()) << "no vimc device under /sys/bus/platform/drivers/vimc";
	std::string err;
	auto src = makeLibcameraSource("", &err);
	ASSERT_TRUE(src) << err;
	FrameFormat want, got;
	want.width = 640;
	want.height = 480;
	ASSERT_TRUE(src->open(want, &got, &err)) << err;
	const std::string name = src->name();
	ASSERT_TRUE(src->start(&err)) << err;
	const Capture before = capture(*src, got, 10);
	ASSERT_EQ(before.frames, 10);

	ASSERT_TRUE(writeSys("/sys/bus/platform/drivers/vimc/unbind", dev)) << dev;
	const uint64_t t0 = monotonicNs();
	int disconnected = 0, timeouts = 0, framesAfterLoss = 0;
	while (monotonicNs() - t0 < 8000 * kMs && disconnected == 0) {
		Frame f;
		const SourceEvent e = src->next(500, &f, &err);
		if (e == SourceEvent::kFrame) {
			++framesAfterLoss; // those already completed when the device went
			src->release(f);
		} else if (e == SourceEvent::kDisconnected) {
			++disconnected;
			std::printf("lost %.0f ms after the unbind: %s\n",
				    double(monotonicNs() - t0) / 1e6, err.c_str());
		} else {
			ASSERT_EQ(e, SourceEvent::kTimeout) << err;
		}
	}
	ASSERT_EQ(disconnected, 1) << "the loss is reported (the 2 s stall bound)";
	EXPECT_LE(framesAfterLoss, 8);
	EXPECT_EQ(src->stats().disconnects, 1u);
	ASSERT_TRUE(writeSys("/sys/bus/platform/drivers/vimc/bind", dev)) << dev;
	ASSERT_EQ(std::system("/run/mocapi-vm/driver links"), 0);
	// Reported once: from now on only timeouts, libcamera never having heard of the change.
	const uint64_t t1 = monotonicNs();
	while (monotonicNs() - t1 < 1500 * kMs) {
		Frame f;
		const SourceEvent e = src->next(200, &f, &err);
		ASSERT_EQ(e, SourceEvent::kTimeout) << "reported once; away: " << err;
		++timeouts;
	}
	std::printf("then %d timeouts; %s\n", timeouts, src->reconnectError().c_str());
	EXPECT_NE(src->reconnectError().find("udev"), std::string::npos) << src->reconnectError();
	EXPECT_EQ(src->stats().disconnects, 1u);
	EXPECT_EQ(src->stats().reconnects, 0u);
	src->stop();
	src.reset(); // closes without libcamera aborting (its dead camera is kept, not torn down)
	// A fresh process (a new camera manager) sees the rebound camera under the same id.
	const int rc = std::system(
	    (std::string("'") + MOCAPI_BIN + "' cameras --dev /nonexistent >/tmp/rebound.out 2>&1").c_str());
	std::string text;
	if (std::FILE *f = std::fopen("/tmp/rebound.out", "r")) {
		char buf[4096];
		size_t n;
		while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
			text.append(buf, n);
		std::fclose(f);
	}
	EXPECT_EQ(rc, 0) << text;
	EXPECT_NE(text.find("libcamera " + name.substr(std::string("libcamera:").size()) + "\n"),
		  std::string::npos)
	    << text;
}
#endif
