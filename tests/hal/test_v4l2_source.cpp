// The V4L2 backend against a fake kernel: negotiation, controls, streaming, and the faults no
// real driver produces on demand.
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>

#include <gtest/gtest.h>

#include "fake_v4l2.hpp"
#include "hal/v4l2_source.hpp"
#include "support/temp_dir.hpp"
#include "want_format.hpp"

#ifdef MOCAPI_HAVE_TURBOJPEG
#include <turbojpeg.h>
#endif

// Allocation counters while `g_counting` is set: every operator new in this binary, and (not
// under the sanitizers, which own the allocator) every malloc, libraries' included.
#if defined(__SANITIZE_ADDRESS__)
#define MOCAPI_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MOCAPI_SANITIZED 1
#endif
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
std::atomic<long> g_mallocs{0};
} // namespace

#ifdef MOCAPI_SANITIZED
static void *rawAlloc(size_t n)
{
	return std::malloc(n);
}
static void rawFree(void *p)
{
	std::free(p);
}
#else
extern "C" void *__libc_malloc(size_t);
extern "C" void __libc_free(void *);
extern "C" void *malloc(size_t n)
{
	if (g_counting)
		++g_mallocs;
	return __libc_malloc(n);
}
static void *rawAlloc(size_t n)
{
	return __libc_malloc(n);
}
static void rawFree(void *p)
{
	__libc_free(p);
}
#endif

void *operator new(size_t n)
{
	if (g_counting)
		++g_allocs;
	if (void *p = rawAlloc(n ? n : 1))
		return p;
	throw std::bad_alloc();
}
void *operator new[](size_t n)
{
	return operator new(n);
}
void operator delete(void *p) noexcept
{
	rawFree(p);
}
void operator delete[](void *p) noexcept
{
	rawFree(p);
}
void operator delete(void *p, size_t) noexcept
{
	rawFree(p);
}
void operator delete[](void *p, size_t) noexcept
{
	rawFree(p);
}

namespace mocapi {
namespace {

using namespace hal; // the subject under test
using test::FakeV4l2;
using test::wantFormat;
using Step = FakeV4l2::Step;

std::vector<uint8_t> yuyv(uint32_t w, uint32_t h, uint32_t seed, uint32_t stride = 0)
{
	stride = stride ? stride : 2 * w;
	std::vector<uint8_t> v(size_t(stride) * h);
	for (size_t i = 0; i < v.size(); ++i)
		v[i] = uint8_t(i * 7 + seed * 13);
	return v;
}

hal::V4l2Options options(FakeV4l2 *fake)
{
	hal::V4l2Options o;
	o.path = "/dev/video0";
	o.io = fake;
	o.v4lDir = "/nonexistent/v4l";
	return o;
}

struct Opened {
	std::unique_ptr<hal::V4l2Source> src;
	FrameFormat got;
};

Opened openAndStart(const FrameFormat &w, hal::V4l2Options o)
{
	Opened r;
	r.src = std::make_unique<hal::V4l2Source>(std::move(o));
	std::string err;
	EXPECT_TRUE(r.src->open(w, &r.got, &err)) << err;
	EXPECT_TRUE(r.src->start(&err)) << err;
	return r;
}

TEST(V4l2Source, NegotiatesYuyvAndReportsWhatTheDriverSet)
{
	FakeV4l2 fake;
	fake.strideExtra = 64; // a padded row
	hal::V4l2Source src(options(&fake));
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 30), &got, &err)) << err;
	EXPECT_EQ(got.width, 640);
	EXPECT_EQ(got.height, 480);
	EXPECT_EQ(got.format, PixelFormat::kYuyv);
	EXPECT_EQ(got.wire, PixelFormat::kYuyv);
	EXPECT_EQ(got.stride, 640 * 2 + 64);
	EXPECT_EQ(got.wireBytes, uint32_t((640 * 2 + 64) * 480));
	EXPECT_EQ(got.fpsNum, 30);
	EXPECT_EQ(got.fpsDen, 1);
	EXPECT_EQ(fake.fourcc(), uint32_t(V4L2_PIX_FMT_YUYV));
	EXPECT_EQ(src.buffers(), 4);
	EXPECT_EQ(src.card(), "Fake Camera");
}

TEST(V4l2Source, ReportsTheSlowerRateTheCameraCanDo)
{
	FakeV4l2 fake;
	hal::V4l2Source src(options(&fake));
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 60), &got, &err)) << err;
	EXPECT_EQ(got.width, 640);
	EXPECT_EQ(got.fpsNum, 30) << "the fake lists 30 and 15 fps at 640x480";
}

TEST(V4l2Source, PrefersTheWantedLayoutAndFallsBackToAnother)
{
	FakeV4l2 fake;
	fake.modes = {{V4L2_PIX_FMT_YUYV, 640, 480, {30}}, {V4L2_PIX_FMT_NV12, 640, 480, {30}}};
	{
		hal::V4l2Source src(options(&fake));
		FrameFormat got;
		std::string err;
		ASSERT_TRUE(src.open(wantFormat(640, 480, 30, PixelFormat::kNv12), &got, &err))
		    << err;
		EXPECT_EQ(got.format, PixelFormat::kNv12);
		EXPECT_EQ(got.stride, 640);
		EXPECT_EQ(got.wireBytes, 640u * 480 * 3 / 2);
	}
	{
		hal::V4l2Source src(options(&fake));
		FrameFormat got;
		std::string err;
		ASSERT_TRUE(src.open(wantFormat(640, 480, 30, PixelFormat::kUyvy), &got, &err))
		    << err;
		EXPECT_EQ(got.format, PixelFormat::kYuyv) << "UYVY is not listed: the first other";
	}
}

TEST(V4l2Source, ChoosesMjpegOnlyWhenItIsTheWayToTheRate)
{
	FakeV4l2 fake;
	fake.modes = {{V4L2_PIX_FMT_YUYV, 640, 480, {30}},
		      {V4L2_PIX_FMT_MJPEG, 640, 480, {60, 30}}};
	{
		hal::V4l2Source src(options(&fake));
		FrameFormat got;
		std::string err;
		ASSERT_TRUE(src.open(wantFormat(640, 480, 30), &got, &err)) << err;
		EXPECT_EQ(got.wire, PixelFormat::kYuyv);
	}
	FrameFormat got;
	std::string err;
	{
		hal::V4l2Source src(options(&fake));
		const bool ok = src.open(wantFormat(640, 480, 60), &got, &err);
#ifdef MOCAPI_HAVE_TURBOJPEG
		ASSERT_TRUE(ok) << err;
		EXPECT_EQ(got.wire, PixelFormat::kMjpeg);
		EXPECT_EQ(got.format, PixelFormat::kI422);
		EXPECT_EQ(got.fpsNum, 60);
		EXPECT_EQ(got.stride, 640);
#else
		EXPECT_FALSE(ok);
		EXPECT_NE(err.find("libjpeg-turbo"), std::string::npos) << err;
#endif
	}
	hal::V4l2Options noMjpeg = options(&fake);
	noMjpeg.allowMjpeg = false;
	hal::V4l2Source plain(noMjpeg);
	ASSERT_TRUE(plain.open(wantFormat(640, 480, 60), &got, &err)) << err;
	EXPECT_EQ(got.wire, PixelFormat::kYuyv);
	EXPECT_EQ(got.fpsNum, 30);
}

TEST(V4l2Source, RefusesWhatItCannotRead)
{
	{
		FakeV4l2 fake;
		fake.caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_READWRITE;
		hal::V4l2Source src(options(&fake));
		FrameFormat got;
		std::string err;
		EXPECT_FALSE(src.open(wantFormat(640, 480, 30), &got, &err));
		EXPECT_NE(err.find("no streaming I/O"), std::string::npos) << err;
		EXPECT_EQ(fake.openDescriptors(), 0);
	}
	{
		FakeV4l2 fake;
		fake.caps = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
		hal::V4l2Source src(options(&fake));
		FrameFormat got;
		std::string err;
		EXPECT_FALSE(src.open(wantFormat(640, 480, 30), &got, &err));
		EXPECT_NE(err.find("not a video capture node"), std::string::npos) << err;
	}
	{
		FakeV4l2 fake;
		fake.modes = {{v4l2_fourcc('R', 'G', 'B', '3'), 640, 480, {30}}};
		hal::V4l2Source src(options(&fake));
		FrameFormat got;
		std::string err;
		EXPECT_FALSE(src.open(wantFormat(640, 480, 30), &got, &err));
		EXPECT_NE(err.find("offers RGB3"), std::string::npos) << err;
	}
	{
		FakeV4l2 fake;
		hal::V4l2Options o = options(&fake);
		o.path = "/dev/video7";
		hal::V4l2Source src(o);
		FrameFormat got;
		std::string err;
		EXPECT_FALSE(src.open(wantFormat(640, 480, 30), &got, &err));
		EXPECT_NE(err.find("/dev/video7"), std::string::npos) << err;
	}
}

void addUvcControls(FakeV4l2 *fake)
{
	using C = FakeV4l2::Control;
	C ae{0, 3, 1, V4L2_EXPOSURE_APERTURE_PRIORITY, 0, V4L2_CTRL_TYPE_MENU};
	fake->controls[V4L2_CID_EXPOSURE_AUTO] = ae;
	fake->controls[V4L2_CID_EXPOSURE_AUTO_PRIORITY] = C{0, 1, 1, 1, 0, V4L2_CTRL_TYPE_BOOLEAN};
	fake->controls[V4L2_CID_EXPOSURE_ABSOLUTE] = C{3, 2047, 1, 250};
	fake->controls[V4L2_CID_GAIN] = C{0, 255, 1, 0};
	fake->controls[V4L2_CID_AUTO_WHITE_BALANCE] = C{0, 1, 1, 1, 0, V4L2_CTRL_TYPE_BOOLEAN};
	fake->controls[V4L2_CID_WHITE_BALANCE_TEMPERATURE] = C{2800, 6500, 10, 4600};
	fake->controls[V4L2_CID_POWER_LINE_FREQUENCY] = C{0, 2, 1, 2, 0, V4L2_CTRL_TYPE_MENU};
	for (auto &[id, c] : fake->controls)
		c.value = c.def;
}

hal::CameraSettings settings()
{
	hal::CameraSettings s;
	s.exposure = 100;
	s.gain = 40;
	s.whiteBalanceK = 4005; // off the 10 K step: the camera holds 4000
	s.powerLineHz = 50;
	return s;
}

const hal::ControlResult *find(const hal::V4l2Source &src, uint32_t id)
{
	for (const hal::ControlResult &c : src.controls())
		if (c.id == id)
			return &c;
	return nullptr;
}

TEST(V4l2Source, SetsEveryControlAutoModesFirstAndReadsThemBack)
{
	FakeV4l2 fake;
	addUvcControls(&fake);
	hal::V4l2Options o = options(&fake);
	o.settings = settings();
	hal::V4l2Source src(o);
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 30), &got, &err)) << err;
	EXPECT_EQ(fake.controls[V4L2_CID_EXPOSURE_AUTO].value, V4L2_EXPOSURE_MANUAL);
	EXPECT_EQ(fake.controls[V4L2_CID_EXPOSURE_AUTO_PRIORITY].value, 0);
	EXPECT_EQ(fake.controls[V4L2_CID_EXPOSURE_ABSOLUTE].value, 100)
	    << "set after auto exposure was off (the fake refuses it before, as UVC does)";
	EXPECT_EQ(fake.controls[V4L2_CID_GAIN].value, 40);
	EXPECT_EQ(fake.controls[V4L2_CID_AUTO_WHITE_BALANCE].value, 0);
	EXPECT_EQ(fake.controls[V4L2_CID_WHITE_BALANCE_TEMPERATURE].value, 4000);
	EXPECT_EQ(fake.controls[V4L2_CID_POWER_LINE_FREQUENCY].value,
		  V4L2_CID_POWER_LINE_FREQUENCY_50HZ);
	ASSERT_NE(find(src, V4L2_CID_EXPOSURE_ABSOLUTE), nullptr);
	EXPECT_EQ(find(src, V4L2_CID_EXPOSURE_ABSOLUTE)->status, ControlStatus::kSet);
	EXPECT_EQ(find(src, V4L2_CID_EXPOSURE_ABSOLUTE)->got, 100);
	const hal::ControlResult *wb = find(src, V4L2_CID_WHITE_BALANCE_TEMPERATURE);
	ASSERT_NE(wb, nullptr);
	EXPECT_EQ(wb->status, ControlStatus::kAdjusted);
	EXPECT_EQ(wb->want, 4005);
	EXPECT_EQ(wb->got, 4000);
	// This camera has no auto gain: a warning, everything else still applied.
	ASSERT_NE(find(src, V4L2_CID_AUTOGAIN), nullptr);
	EXPECT_EQ(find(src, V4L2_CID_AUTOGAIN)->status, ControlStatus::kMissing);
	ASSERT_NE(find(src, V4L2_CID_FOCUS_AUTO), nullptr);
	EXPECT_EQ(find(src, V4L2_CID_FOCUS_AUTO)->status, ControlStatus::kMissing);
	EXPECT_EQ(src.controls().size(), 9u);
}

TEST(V4l2Source, ReportsReadOnlyAndStubbornControls)
{
	FakeV4l2 fake;
	addUvcControls(&fake);
	fake.controls[V4L2_CID_GAIN].readOnly = true;
	fake.controls[V4L2_CID_AUTO_WHITE_BALANCE].ignoresWrites = true;
	hal::V4l2Options o = options(&fake);
	o.settings = settings();
	o.settings.extra[0] = {V4L2_CID_BRIGHTNESS, 10}; // not on this camera
	o.settings.extraCount = 1;
	hal::V4l2Source src(o);
	FrameFormat got;
	std::string err;
	ASSERT_TRUE(src.open(wantFormat(640, 480, 30), &got, &err)) << err;
	EXPECT_EQ(find(src, V4L2_CID_GAIN)->status, ControlStatus::kRefused);
	EXPECT_EQ(find(src, V4L2_CID_GAIN)->got, 0);
	EXPECT_EQ(find(src, V4L2_CID_AUTO_WHITE_BALANCE)->status, ControlStatus::kAdjusted);
	EXPECT_EQ(find(src, V4L2_CID_AUTO_WHITE_BALANCE)->got, 1);
	EXPECT_EQ(find(src, V4L2_CID_BRIGHTNESS)->status, ControlStatus::kMissing);
	EXPECT_EQ(find(src, V4L2_CID_EXPOSURE_ABSOLUTE)->status, ControlStatus::kSet);
}

TEST(V4l2Source, DeliversFramesWithDriverTimestampsAndCountsGaps)
{
	FakeV4l2 fake;
	for (int i = 0; i < 6; ++i) {
		Step s{Step::kFrame, yuyv(640, 480, uint32_t(i))};
		s.timestampNs = 5'000'000'000 + uint64_t(i) * 33'333'333;
		s.sequence = i < 3 ? i : i + 2; // 0 1 2 5 6 7: two frames lost
		fake.script.push_back(s);
	}
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	for (int i = 0; i < 6; ++i) {
		Frame f;
		ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
		EXPECT_EQ(f.format, PixelFormat::kYuyv);
		EXPECT_EQ(f.width, 640);
		EXPECT_EQ(f.stride[0], 1280);
		EXPECT_EQ(f.captureNs, 5'000'000'000 + uint64_t(i) * 33'333'333 / 1000 * 1000);
		EXPECT_EQ(f.sequence, uint32_t(i < 3 ? i : i + 2));
		const std::vector<uint8_t> ref = yuyv(640, 480, uint32_t(i));
		EXPECT_EQ(std::memcmp(f.plane[0], ref.data(), ref.size()), 0);
		o.src->release(f);
	}
	EXPECT_EQ(o.src->stats().frames, 6u);
	EXPECT_EQ(o.src->stats().sequenceGaps, 2u);
	EXPECT_EQ(o.src->stats().corrupt, 0u);
	EXPECT_EQ(o.src->stats().backwardsTime, 0u);
	Frame f;
	EXPECT_EQ(o.src->next(50, &f, &err), SourceEvent::kTimeout);
	EXPECT_EQ(o.src->stats().timeouts, 1u);
}

TEST(V4l2Source, FallsBackToDequeueTimeWithoutMonotonicTimestamps)
{
	FakeV4l2 fake;
	Step s{Step::kFrame, yuyv(640, 480, 1)};
	s.flags = V4L2_BUF_FLAG_TIMESTAMP_COPY;
	s.timestampNs = 42'000'000'000; // a copied, meaningless time
	fake.script.push_back(s);
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	fake.now = 7'000'000'000;
	Frame f;
	std::string err;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
	EXPECT_EQ(f.captureNs, 7'000'000'000u);
	o.src->release(f);
}

TEST(V4l2Source, DropsShortAndFlaggedBuffersAndCountsTimeGoingBackwards)
{
	FakeV4l2 fake;
	Step good{Step::kFrame, yuyv(640, 480, 1)};
	good.timestampNs = 2'000'000'000;
	Step shortBuf = good;
	shortBuf.bytesUsed = 640 * 2 * 479;
	Step flagged = good;
	flagged.flags |= V4L2_BUF_FLAG_ERROR;
	Step back = good;
	back.timestampNs = 1'990'000'000;
	Step same = back;
	Step later = good;
	later.timestampNs = 2'100'000'000;
	fake.script = {good, shortBuf, flagged, back, same, later};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	std::vector<uint32_t> seqs;
	for (int i = 0; i < 4; ++i) {
		Frame f;
		ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
		seqs.push_back(f.sequence);
		o.src->release(f);
	}
	EXPECT_EQ(o.src->stats().corrupt, 2u);
	EXPECT_EQ(o.src->stats().frames, 4u);
	EXPECT_EQ(o.src->stats().backwardsTime, 2u);
	EXPECT_EQ(o.src->stats().sequenceGaps, 0u) << "the driver lost nothing";
	EXPECT_EQ(seqs, (std::vector<uint32_t>{0, 3, 4, 5})) << "dropped buffers show as jumps";
}

TEST(V4l2Source, SurvivesAnEagainStormWithinTheTimeout)
{
	FakeV4l2 fake;
	Step storm{Step::kEagain};
	storm.count = 100000;
	fake.script = {storm, Step{Step::kFrame, yuyv(640, 480, 3)}};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	Frame f;
	const uint64_t t0 = fake.now;
	EXPECT_EQ(o.src->next(20, &f, &err), SourceEvent::kTimeout);
	EXPECT_GE(fake.now - t0, 20'000'000u);
	EXPECT_LT(fake.now - t0, 30'000'000u) << "no longer than the timeout";
	EXPECT_EQ(o.src->next(0, &f, &err), SourceEvent::kTimeout);
	int calls = 0;
	SourceEvent e;
	while ((e = o.src->next(1000, &f, &err)) == SourceEvent::kTimeout && ++calls < 200) {
	}
	ASSERT_EQ(e, SourceEvent::kFrame) << err;
	o.src->release(f);
	EXPECT_EQ(o.src->stats().frames, 1u);
}

TEST(V4l2Source, ReportsAnUnplugOnceAndReopensWithBackoffRestoringEverything)
{
	FakeV4l2 fake;
	addUvcControls(&fake);
	hal::V4l2Options opt = options(&fake);
	opt.settings = settings();
	Step unplug{Step::kUnplug};
	unplug.absentNs = 2'000'000'000; // back after 2 s
	fake.script = {Step{Step::kFrame, yuyv(640, 480, 1)}, Step{Step::kFrame, yuyv(640, 480, 2)},
		       unplug, Step{Step::kFrame, yuyv(640, 480, 3)}};
	Opened o = openAndStart(wantFormat(640, 480, 30), opt);
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->release(f);
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->release(f);
	const uint64_t lostAt = fake.now;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kDisconnected);
	EXPECT_NE(err.find("/dev/video0"), std::string::npos) << err;
	EXPECT_EQ(o.src->pollFd(), -1);
	EXPECT_EQ(fake.openDescriptors(), 0) << "the lost descriptor is closed";
	EXPECT_EQ(fake.controls[V4L2_CID_EXPOSURE_AUTO].value, V4L2_EXPOSURE_APERTURE_PRIORITY)
	    << "the replugged camera starts with its defaults";
	const int opensBefore = fake.opens;
	int disconnects = 1, timeouts = 0;
	SourceEvent e;
	while ((e = o.src->next(50, &f, &err)) != SourceEvent::kFrame && timeouts < 1000) {
		disconnects += e == SourceEvent::kDisconnected;
		timeouts += e == SourceEvent::kTimeout;
		ASSERT_NE(e, SourceEvent::kError) << err;
	}
	ASSERT_EQ(e, SourceEvent::kFrame);
	EXPECT_EQ(disconnects, 1) << "reported once";
	EXPECT_EQ(f.sequence, 2u) << "the sequence goes on";
	o.src->release(f);
	// Attempts at 0.1, 0.3, 0.7, 1.5 s (failing: gone), then 3.1 s (back since 2 s).
	ASSERT_EQ(fake.openTimes.size(), size_t(opensBefore + 1));
	const uint64_t backAt = fake.openTimes.back() - lostAt;
	EXPECT_GE(backAt, 2'000'000'000u);
	EXPECT_LE(backAt, 3'200'000'000u);
	EXPECT_EQ(o.src->stats().disconnects, 1u);
	EXPECT_EQ(o.src->stats().reconnects, 1u);
	EXPECT_EQ(o.src->reconnectError(), "");
	// Format and every control applied again.
	EXPECT_EQ(fake.fourcc(), uint32_t(V4L2_PIX_FMT_YUYV));
	EXPECT_EQ(fake.width(), 640u);
	EXPECT_EQ(fake.controls[V4L2_CID_EXPOSURE_AUTO].value, V4L2_EXPOSURE_MANUAL);
	EXPECT_EQ(fake.controls[V4L2_CID_EXPOSURE_ABSOLUTE].value, 100);
	EXPECT_EQ(fake.controls[V4L2_CID_GAIN].value, 40);
	EXPECT_EQ(fake.controls[V4L2_CID_POWER_LINE_FREQUENCY].value, 1);
	EXPECT_EQ(find(*o.src, V4L2_CID_GAIN)->status, ControlStatus::kSet);
	EXPECT_EQ(fake.streamons, 2);
}

TEST(V4l2Source, BacksOffDoublingToFiveSeconds)
{
	FakeV4l2 fake;
	fake.script = {Step{Step::kFrame, yuyv(640, 480, 1)}, Step{Step::kUnplug}};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->release(f);
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kDisconnected);
	const uint64_t lostAt = fake.now;
	const size_t first = fake.openTimes.size();
	while (fake.now - lostAt < 30'000'000'000)
		ASSERT_EQ(o.src->next(250, &f, &err), SourceEvent::kTimeout);
	// The fake counts only successful opens; attempts show in the gaps between timeouts.
	EXPECT_EQ(fake.openTimes.size(), first);
	EXPECT_NE(o.src->reconnectError(), "");
	fake.replug();
	SourceEvent e = SourceEvent::kTimeout;
	const uint64_t plugged = fake.now;
	while (e == SourceEvent::kTimeout && fake.now - plugged < 10'000'000'000)
		e = o.src->next(250, &f, &err);
	EXPECT_EQ(e, SourceEvent::kTimeout) << "nothing scripted after the replug";
	EXPECT_EQ(o.src->stats().reconnects, 1u);
	EXPECT_LE(fake.openTimes.back() - plugged, 5'100'000'000u) << "at most 5 s apart";
}

TEST(V4l2Source, AHeldFrameStaysReadableAcrossAnUnplug)
{
	FakeV4l2 fake;
	Step unplug{Step::kUnplug};
	unplug.absentNs = 1;
	fake.script = {Step{Step::kFrame, yuyv(640, 480, 9)}, unplug,
		       Step{Step::kFrame, yuyv(640, 480, 10)}};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	Frame held, f;
	ASSERT_EQ(o.src->next(100, &held, &err), SourceEvent::kFrame);
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kDisconnected);
	for (int i = 0; i < 20; ++i)
		EXPECT_EQ(o.src->next(100, &f, &err), SourceEvent::kTimeout)
		    << "no reopen while the old frame is held";
	const std::vector<uint8_t> ref = yuyv(640, 480, 9);
	EXPECT_EQ(std::memcmp(held.plane[0], ref.data(), ref.size()), 0);
	EXPECT_EQ(fake.mappings(), 1);
	o.src->release(held);
	EXPECT_EQ(fake.mappings(), 0);
	SourceEvent e;
	int n = 0;
	while ((e = o.src->next(100, &f, &err)) == SourceEvent::kTimeout && ++n < 100) {
	}
	ASSERT_EQ(e, SourceEvent::kFrame) << err;
	o.src->release(f);
}

TEST(V4l2Source, AFormatTheDriverChangedIsReportedAndRestored)
{
	FakeV4l2 fake;
	fake.script = {Step{Step::kFrame, yuyv(640, 480, 1)}};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->release(f);
	fake.changeFormat(320, 240, false);
	fake.script.push_back(Step{Step::kFrame, yuyv(640, 480, 2)});
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kError);
	EXPECT_NE(err.find("changed the format from YUYV 640x480 to YUYV 320x240"),
		  std::string::npos)
	    << err;
	SourceEvent e;
	int n = 0;
	while ((e = o.src->next(100, &f, &err)) == SourceEvent::kTimeout && ++n < 100) {
	}
	ASSERT_EQ(e, SourceEvent::kFrame) << err;
	EXPECT_EQ(f.width, 640);
	EXPECT_EQ(fake.width(), 640u);
	o.src->release(f);
	EXPECT_EQ(o.src->stats().disconnects, 0u);
	EXPECT_EQ(o.src->stats().reconnects, 1u);
}

TEST(V4l2Source, AFormatTheDriverWillNotGiveBackIsRetriedNotAccepted)
{
	FakeV4l2 fake;
	fake.modes.push_back({V4L2_PIX_FMT_YUYV, 1280, 720, {30}});
	fake.script = {Step{Step::kFrame, yuyv(640, 480, 1)}};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->release(f);
	fake.changeFormat(1280, 720, true);
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kError);
	for (int i = 0; i < 30; ++i)
		ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kTimeout);
	EXPECT_NE(o.src->reconnectError().find("1280x720"), std::string::npos)
	    << o.src->reconnectError();
	EXPECT_EQ(o.src->stats().reconnects, 0u);
}

TEST(V4l2Source, StopAndStartAgain)
{
	FakeV4l2 fake;
	fake.script = {Step{Step::kFrame, yuyv(640, 480, 1)},
		       Step{Step::kFrame, yuyv(640, 480, 2)}};
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->stop();
	o.src->release(f); // after stop: queued again at start
	Frame g;
	EXPECT_EQ(o.src->next(100, &g, &err), SourceEvent::kError);
	ASSERT_TRUE(o.src->start(&err)) << err;
	ASSERT_EQ(o.src->next(100, &g, &err), SourceEvent::kFrame) << err;
	EXPECT_EQ(g.sequence, 1u);
	o.src->release(g);
	o.src.reset();
	EXPECT_EQ(fake.mappings(), 0);
	EXPECT_EQ(fake.openDescriptors(), 0);
}

TEST(V4l2Source, FindsAndKeepsTheStableName)
{
	namespace fs = std::filesystem;
	const fs::path dir = mocapi::test::freshTempDir("v4l2");
	fs::create_directories(dir / "v4l/by-path");
	fs::create_directories(dir / "v4l/by-id");
	std::ofstream(dir / "video0").put('x');
	std::ofstream(dir / "video1").put('x');
	fs::create_symlink("../../video0", dir / "v4l/by-id/usb-Cam_1234-video-index0");
	fs::create_symlink("../../video0",
			   dir / "v4l/by-path/pci-0000:00:14.0-usb-0:2:1.0-video-index0");
	fs::create_symlink("../../video1",
			   dir / "v4l/by-path/pci-0000:00:14.0-usb-0:3:1.0-video-index0");
	const std::vector<std::string> names =
	    hal::stableNames((dir / "video0").string(), (dir / "v4l").string());
	ASSERT_EQ(names.size(), 2u);
	EXPECT_NE(names[0].find("by-path/pci-0000:00:14.0-usb-0:2:1.0"), std::string::npos);
	EXPECT_NE(names[1].find("by-id/usb-Cam_1234"), std::string::npos);

	FakeV4l2 fake;
	fake.paths = {names[0]};
	hal::V4l2Options o = options(&fake);
	o.path = (dir / "video0").string();
	o.v4lDir = (dir / "v4l").string();
	FrameFormat got;
	std::string err;
	{
		hal::V4l2Source src(o);
		ASSERT_TRUE(src.open(wantFormat(640, 480, 30), &got, &err)) << err;
		EXPECT_EQ(src.stablePath(), names[0]);
	}

	// A link the caller named (the name `mocapi setup`'s udev rule makes) is kept: with the
	// camera matched by serial, a by-path link would name the old port after a move.
	fs::create_directories(dir / "mocapi");
	fs::create_symlink("../video0", dir / "mocapi/cam-left");
	fake.paths = {(dir / "mocapi/cam-left").string()};
	o.path = (dir / "mocapi/cam-left").string();
	hal::V4l2Source named(o);
	ASSERT_TRUE(named.open(wantFormat(640, 480, 30), &got, &err)) << err;
	EXPECT_EQ(named.stablePath(), o.path);
	fs::remove_all(dir);
}

TEST(V4l2Source, AllocatesNothingPerFrame)
{
	FakeV4l2 fake;
	for (int i = 0; i < 40; ++i) {
		Step s{Step::kFrame, yuyv(640, 480, uint32_t(i))};
		if (i % 5 == 1)
			s.bytesUsed = 100; // dropped: the drop path allocates nothing either
		if (i % 7 == 2)
			s.timestampNs = 1;
		fake.script.push_back(s);
	}
	Step storm{Step::kEagain};
	storm.count = 50;
	fake.script.insert(fake.script.begin() + 20, storm);
	Opened o = openAndStart(wantFormat(640, 480, 30), options(&fake));
	std::string err;
	err.reserve(256);
	Frame f;
	g_allocs = 0;
	g_mallocs = 0;
	g_counting = true;
	int frames = 0;
	for (int i = 0; i < 60; ++i)
		if (o.src->next(100, &f, &err) == SourceEvent::kFrame) {
			++frames;
			o.src->release(f);
		}
	g_counting = false;
	EXPECT_EQ(g_allocs, 0);
	EXPECT_EQ(g_mallocs, 0);
	EXPECT_EQ(frames, 32);
	EXPECT_EQ(o.src->stats().corrupt, 8u);
}

#ifdef MOCAPI_HAVE_TURBOJPEG

// A test picture as planar 4:2:x and its JPEG.
struct Jpeg {
	std::vector<uint8_t> y, u, v, bytes;
};

Jpeg makeJpeg(int w, int h, int subsamp, int seed, int quality = 90)
{
	Jpeg j;
	const int cw = subsamp == TJSAMP_GRAY ? 0 : subsamp == TJSAMP_444 ? w : w / 2;
	const int ch = subsamp == TJSAMP_420 ? h / 2 : subsamp == TJSAMP_GRAY ? 0 : h;
	j.y.resize(size_t(w) * h);
	j.u.resize(size_t(cw) * ch);
	j.v.resize(size_t(cw) * ch);
	for (int r = 0; r < h; ++r)
		for (int c = 0; c < w; ++c)
			j.y[size_t(r) * w + c] = uint8_t(16 + ((r / 8 + c / 8 + seed) % 2) * 200);
	for (size_t i = 0; i < j.u.size(); ++i) {
		j.u[i] = uint8_t(64 + (i / size_t(cw) / 16 + seed) % 2 * 128);
		j.v[i] = uint8_t(200 - (i % size_t(cw) / 16) % 2 * 100);
	}
	tjhandle t = tjInitCompress();
	const unsigned char *planes[3] = {j.y.data(), j.u.data(), j.v.data()};
	int strides[3] = {w, cw, cw};
	unsigned char *out = nullptr;
	unsigned long size = 0;
	EXPECT_EQ(
	    tjCompressFromYUVPlanes(t, planes, w, strides, h, subsamp, &out, &size, quality, 0), 0)
	    << tjGetErrorStr2(t);
	j.bytes.assign(out, out + size);
	tjFree(out);
	tjDestroy(t);
	return j;
}

// What libjpeg-turbo itself decodes the JPEG to, in its own subsampling.
std::vector<uint8_t> reference(const std::vector<uint8_t> &jpeg, int w, int h, int subsamp)
{
	tjhandle t = tjInitDecompress();
	std::vector<uint8_t> out(size_t(tjBufSizeYUV2(w, 1, h, subsamp)));
	EXPECT_EQ(tjDecompressToYUV2(t, jpeg.data(), jpeg.size(), out.data(), w, 1, h, 0), 0);
	tjDestroy(t);
	return out;
}

FakeV4l2 mjpegCamera()
{
	FakeV4l2 fake;
	fake.modes = {{V4L2_PIX_FMT_MJPEG, 640, 480, {60, 30}}};
	return fake;
}

TEST(V4l2Mjpeg, Decodes422StraightToPlanar422)
{
	FakeV4l2 fake = mjpegCamera();
	const Jpeg j = makeJpeg(640, 480, TJSAMP_422, 1);
	fake.frame(j.bytes);
	Opened o = openAndStart(wantFormat(640, 480, 60), options(&fake));
	ASSERT_EQ(o.got.format, PixelFormat::kI422);
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
	const std::vector<uint8_t> ref = reference(j.bytes, 640, 480, TJSAMP_422);
	EXPECT_EQ(f.format, PixelFormat::kI422);
	EXPECT_EQ(f.stride[0], 640);
	EXPECT_EQ(f.stride[1], 320);
	EXPECT_EQ(std::memcmp(f.plane[0], ref.data(), 640 * 480), 0);
	EXPECT_EQ(std::memcmp(f.plane[1], ref.data() + 640 * 480, 320 * 480), 0);
	EXPECT_EQ(std::memcmp(f.plane[2], ref.data() + 640 * 480 + 320 * 480, 320 * 480), 0);
	o.src->release(f);
}

TEST(V4l2Mjpeg, Converts420And422ChromaToTheReportedLayout)
{
	{
		FakeV4l2 fake = mjpegCamera();
		const Jpeg j = makeJpeg(640, 480, TJSAMP_420, 2);
		fake.frame(j.bytes);
		Opened o = openAndStart(wantFormat(640, 480, 60), options(&fake));
		std::string err;
		Frame f;
		ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
		const std::vector<uint8_t> ref = reference(j.bytes, 640, 480, TJSAMP_420);
		const uint8_t *refU = ref.data() + 640 * 480;
		for (int r = 0; r < 480; ++r)
			ASSERT_EQ(std::memcmp(f.plane[1] + r * 320, refU + (r / 2) * 320, 320), 0)
			    << "row " << r << " repeats 4:2:0 row " << r / 2;
		o.src->release(f);
	}
	{
		FakeV4l2 fake = mjpegCamera();
		const Jpeg j = makeJpeg(640, 480, TJSAMP_422, 3);
		fake.frame(j.bytes);
		Opened o =
		    openAndStart(wantFormat(640, 480, 60, PixelFormat::kI420), options(&fake));
		ASSERT_EQ(o.got.format, PixelFormat::kI420);
		ASSERT_EQ(o.got.wire, PixelFormat::kMjpeg);
		std::string err;
		Frame f;
		ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
		EXPECT_EQ(f.format, PixelFormat::kI420);
		const std::vector<uint8_t> ref = reference(j.bytes, 640, 480, TJSAMP_422);
		const uint8_t *refV = ref.data() + 640 * 480 + 320 * 480;
		for (int r = 0; r < 240; ++r)
			for (int c = 0; c < 320; ++c)
				ASSERT_EQ(
				    f.plane[2][r * 320 + c],
				    (refV[2 * r * 320 + c] + refV[(2 * r + 1) * 320 + c] + 1) / 2);
		o.src->release(f);
	}
}

TEST(V4l2Mjpeg, CorruptJpegIsCountedAndDroppedNeverACrash)
{
	FakeV4l2 fake = mjpegCamera();
	const Jpeg good = makeJpeg(640, 480, TJSAMP_422, 4);
	std::vector<uint8_t> truncated(good.bytes.begin(),
				       good.bytes.begin() + good.bytes.size() / 2);
	std::vector<uint8_t> garbage(good.bytes.size());
	for (size_t i = 0; i < garbage.size(); ++i)
		garbage[i] = uint8_t(i * 2654435761u >> 13);
	std::vector<uint8_t> scrambled = good.bytes;
	for (size_t i = scrambled.size() / 3; i < scrambled.size() * 2 / 3; i += 7)
		scrambled[i] ^= 0x5a;
	std::vector<uint8_t> headerOnly(good.bytes.begin(), good.bytes.begin() + 20);
	const Jpeg small = makeJpeg(320, 240, TJSAMP_422, 4);
	const Jpeg chroma444 = makeJpeg(640, 480, TJSAMP_444, 4);
	fake.frame(truncated);
	fake.frame(garbage);
	fake.frame(scrambled);
	fake.frame(headerOnly);
	fake.frame(small.bytes);
	fake.frame(chroma444.bytes);
	fake.frame({});
	fake.frame(good.bytes);
	Opened o = openAndStart(wantFormat(640, 480, 60), options(&fake));
	std::string err;
	Frame f;
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame) << err;
	EXPECT_EQ(f.sequence, 7u);
	const std::vector<uint8_t> ref = reference(good.bytes, 640, 480, TJSAMP_422);
	EXPECT_EQ(std::memcmp(f.plane[0], ref.data(), 640 * 480), 0);
	o.src->release(f);
	EXPECT_EQ(o.src->stats().corrupt, 7u);
	EXPECT_EQ(o.src->stats().frames, 1u);
}

TEST(V4l2Mjpeg, MutatedJpegsEitherDecodeOrAreCounted)
{
	FakeV4l2 fake = mjpegCamera();
	const Jpeg good = makeJpeg(640, 480, TJSAMP_422, 7);
	uint32_t rng = 12345;
	const auto next = [&rng] { return rng = rng * 1664525u + 1013904223u; };
	constexpr int kCases = 300;
	for (int i = 0; i < kCases; ++i) {
		std::vector<uint8_t> b = good.bytes;
		switch (i % 3) {
		case 0: // flipped bits anywhere, the headers included
			for (int k = 0; k < 1 + i % 7; ++k)
				b[next() % b.size()] ^= uint8_t(1u << (next() % 8));
			break;
		case 1: // cut short
			b.resize(next() % b.size());
			break;
		case 2: // a run of garbage
			for (size_t k = next() % b.size(), e = std::min(b.size(), k + 64); k < e;
			     ++k)
				b[k] = uint8_t(next());
			break;
		}
		fake.frame(b);
	}
	Opened o = openAndStart(wantFormat(640, 480, 60), options(&fake));
	std::string err;
	Frame f;
	SourceEvent e;
	while ((e = o.src->next(10, &f, &err)) == SourceEvent::kFrame) {
		EXPECT_EQ(f.width, 640);
		o.src->release(f);
	}
	EXPECT_EQ(e, SourceEvent::kTimeout);
	EXPECT_EQ(o.src->stats().frames + o.src->stats().corrupt, uint64_t(kCases));
	EXPECT_GT(o.src->stats().corrupt, uint64_t(kCases) / 2);
	std::printf("%d mutated JPEGs: %llu decoded, %llu dropped as corrupt\n", kCases,
		    (unsigned long long)o.src->stats().frames,
		    (unsigned long long)o.src->stats().corrupt);
}

TEST(V4l2Mjpeg, DecodingAllocatesNothingPerFrame)
{
	FakeV4l2 fake = mjpegCamera();
	const Jpeg a = makeJpeg(640, 480, TJSAMP_422, 5);
	const Jpeg b = makeJpeg(640, 480, TJSAMP_420, 6);
	for (int i = 0; i < 20; ++i)
		fake.frame(i % 3 == 2 ? std::vector<uint8_t>(a.bytes.begin(), a.bytes.end() - 500)
			   : i % 2    ? a.bytes
				      : b.bytes);
	Opened o = openAndStart(wantFormat(640, 480, 60), options(&fake));
	std::string err;
	err.reserve(256);
	Frame f;
	// Warm-up frame: libjpeg-turbo sizes its internal state on the first decode.
	ASSERT_EQ(o.src->next(100, &f, &err), SourceEvent::kFrame);
	o.src->release(f);
	long frames = 0;
	g_allocs = 0;
	g_mallocs = 0;
	g_counting = true;
	for (int i = 0; i < 19; ++i)
		if (o.src->next(100, &f, &err) == SourceEvent::kFrame) {
			++frames;
			o.src->release(f);
		}
	g_counting = false;
	EXPECT_EQ(frames, 13);
	EXPECT_EQ(g_allocs, 0);
	// libjpeg-turbo's per-image memory pools are its own (malloc and free inside each
	// decode); recorded, not asserted.
	::testing::Test::RecordProperty("libjpeg_mallocs_per_frame", int(g_mallocs / 19));
	std::printf("libjpeg-turbo: %ld mallocs in 19 decodes\n", long(g_mallocs));
}

#endif

} // namespace
} // namespace mocapi
