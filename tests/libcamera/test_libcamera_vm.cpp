// The libcamera source on the kernel's vimc driver in the test VM (tools/vm/README.md,
// --setup vimc): libcamera 0.0.3's vimc pipeline gives packed RGB, which the source converts
// to YUYV; vimc has no exposure controls, so the source leaves it as it is.
#include <gtest/gtest.h>

#include <poll.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hal/clock.hpp"
#include "hal/libcamera_source.hpp"

using namespace mocapi::hal;

namespace {

constexpr uint64_t kMs = 1'000'000;

struct Capture {
	int frames = 0;
	uint64_t firstNs = 0, lastNs = 0;
	uint32_t firstSeq = 0, lastSeq = 0;
	bool increasing = true;
	bool recent = true; // every capture time before the moment next() returned, within 1 s
	int yMin = 255, yMax = 0;
};

Capture capture(LibcameraSource &src, const FrameFormat &got, int n)
{
	Capture r;
	for (int i = 0; i < n; ++i) {
		Frame f;
		std::string err;
		const SourceEvent e = src.next(2000, &f, &err);
		EXPECT_EQ(e, SourceEvent::kFrame) << err;
		if (e != SourceEvent::kFrame)
			break;
		const uint64_t now = monotonicNs();
		EXPECT_EQ(f.format, PixelFormat::kYuyv);
		EXPECT_EQ(f.width, got.width);
		EXPECT_EQ(f.height, got.height);
		EXPECT_GE(f.stride[0], 2 * f.width);
		if (f.captureNs > now || f.captureNs + 1000 * kMs < now)
			r.recent = false;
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
		src.release(f);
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
	EXPECT_EQ(src->pollFd() >= 0, true);

	ASSERT_TRUE(src->start(&err)) << err;
	pollfd p{src->pollFd(), POLLIN, 0};
	EXPECT_EQ(poll(&p, 1, 3000), 1) << "pollFd readable when a frame waits";
	const Capture r = capture(*src, got, 60);
	ASSERT_EQ(r.frames, 60);
	EXPECT_TRUE(r.increasing);
	EXPECT_TRUE(r.recent);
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

	// Stop and start again: the same requests and buffers go round once more.
	src->stop();
	Frame f;
	EXPECT_EQ(src->next(0, &f, &err), SourceEvent::kError) << "next() after stop()";
	ASSERT_TRUE(src->start(&err)) << err;
	const Capture again = capture(*src, got, 10);
	EXPECT_EQ(again.frames, 10);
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
