// Counts malloc/calloc/realloc/free/aligned_alloc/posix_memalign/memalign/valloc/
// pvalloc and every operator new/delete form made by the current thread while a
// thread_local flag is on. After a warm-up, 300 frames through Detector::detect, 80
// stereo frames through Pipeline::process (both detections and the tracker), and 300
// pose packets through the wire outputs (encoder, UDP, serial, capture file) and the
// packet.h decoder, and 110 live frame pairs (replay cameras, the capture hand-off, stereo
// pairing, pipeline, packet, outputs with VMC, the BVH store, frames back to their sources)
// must make zero such
// calls. The counter itself is proven by deliberate allocations.
//
// The replacements forward to glibc's __libc_* entry points, so memory from any
// path can be released by any other.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <malloc.h>
#include <new>
#include <random>
#include <vector>

#include <pty.h>

#include "app/pipeline.hpp"
#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "dsp/marker_table.hpp"
#include "hal/clock.hpp"
#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "take/bvh_writer.hpp"
#include "take/convert.hpp"
#include "take/poses_csv.hpp"
#include "support/colour.hpp"
#include "support/temp_dir.hpp"
#include "tiny_take.hpp"
#include "wire/outputs.hpp"

extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void __libc_free(void *);
void *__libc_memalign(size_t, size_t);
void *__libc_valloc(size_t);
void *__libc_pvalloc(size_t);
}

namespace {

// Initial-exec TLS in the executable: reading these never allocates.
thread_local bool tMeasuring = false;
thread_local uint64_t tCalls = 0;

inline void count()
{
	if (tMeasuring)
		tCalls++;
}

void *allocOrThrow(size_t n)
{
	void *p = __libc_malloc(n ? n : 1);
	if (!p)
		throw std::bad_alloc();
	return p;
}

void *alignedOrThrow(size_t n, std::align_val_t a)
{
	void *p = __libc_memalign(static_cast<size_t>(a), n ? n : 1);
	if (!p)
		throw std::bad_alloc();
	return p;
}

} // namespace

extern "C" {
void *malloc(size_t n)
{
	count();
	return __libc_malloc(n);
}
void *calloc(size_t a, size_t b)
{
	count();
	return __libc_calloc(a, b);
}
void *realloc(void *p, size_t n)
{
	count();
	return __libc_realloc(p, n);
}
void free(void *p)
{
	count();
	__libc_free(p);
}
void *aligned_alloc(size_t a, size_t n)
{
	count();
	return __libc_memalign(a, n);
}
int posix_memalign(void **out, size_t a, size_t n)
{
	count();
	if (a < sizeof(void *) || (a & (a - 1)) != 0)
		return EINVAL;
	void *p = __libc_memalign(a, n);
	if (!p)
		return ENOMEM;
	*out = p;
	return 0;
}
void *memalign(size_t a, size_t n)
{
	count();
	return __libc_memalign(a, n);
}
void *valloc(size_t n)
{
	count();
	return __libc_valloc(n);
}
void *pvalloc(size_t n)
{
	count();
	return __libc_pvalloc(n);
}
}

void *operator new(size_t n) { count(); return allocOrThrow(n); }
void *operator new[](size_t n) { count(); return allocOrThrow(n); }
void *operator new(size_t n, const std::nothrow_t &) noexcept { count(); return __libc_malloc(n ? n : 1); }
void *operator new[](size_t n, const std::nothrow_t &) noexcept { count(); return __libc_malloc(n ? n : 1); }
void *operator new(size_t n, std::align_val_t a) { count(); return alignedOrThrow(n, a); }
void *operator new[](size_t n, std::align_val_t a) { count(); return alignedOrThrow(n, a); }
void *operator new(size_t n, std::align_val_t a, const std::nothrow_t &) noexcept
{
	count();
	return __libc_memalign(static_cast<size_t>(a), n ? n : 1);
}
void *operator new[](size_t n, std::align_val_t a, const std::nothrow_t &) noexcept
{
	count();
	return __libc_memalign(static_cast<size_t>(a), n ? n : 1);
}
void operator delete(void *p) noexcept { count(); __libc_free(p); }
void operator delete[](void *p) noexcept { count(); __libc_free(p); }
void operator delete(void *p, size_t) noexcept { count(); __libc_free(p); }
void operator delete[](void *p, size_t) noexcept { count(); __libc_free(p); }
void operator delete(void *p, std::align_val_t) noexcept { count(); __libc_free(p); }
void operator delete[](void *p, std::align_val_t) noexcept { count(); __libc_free(p); }
void operator delete(void *p, size_t, std::align_val_t) noexcept { count(); __libc_free(p); }
void operator delete[](void *p, size_t, std::align_val_t) noexcept { count(); __libc_free(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { count(); __libc_free(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { count(); __libc_free(p); }
void operator delete(void *p, std::align_val_t, const std::nothrow_t &) noexcept { count(); __libc_free(p); }
void operator delete[](void *p, std::align_val_t, const std::nothrow_t &) noexcept { count(); __libc_free(p); }

using namespace mocapi::dsp;

namespace {

// Measured section: calls made by this thread between begin() and end().
void begin()
{
	tCalls = 0;
	tMeasuring = true;
}
uint64_t end()
{
	tMeasuring = false;
	return tCalls;
}

// Opaque sinks so the compiler cannot drop the deliberate allocations.
void *volatile gSink = nullptr;
void *(*volatile gMalloc)(size_t) = malloc;

// BT.601 limited-range YUV of an RGB colour (real-number model, test side).
void yuvOf(double r, double g, double b, uint8_t *y, uint8_t *u, uint8_t *v)
{
	double fy, fu, fv;
	mocapi::test::bt601Yuv(r, g, b, &fy, &fu, &fv);
	*y = uint8_t(std::lround(fy));
	*u = uint8_t(std::lround(fu));
	*v = uint8_t(std::lround(fv));
}

struct I420Frame {
	int32_t w, h;
	std::vector<uint8_t> y, u, v;
	ImageView view() const
	{
		return ImageView::planar(PixelFormat::kI420, y.data(), w, u.data(), (w + 1) / 2, v.data(),
					 (w + 1) / 2, w, h);
	}
};

// Grey wall with noise, plus marker discs at seed-dependent places.
I420Frame makeFrame(int32_t w, int32_t h, uint32_t seed, bool markers)
{
	I420Frame f{w, h, {}, {}, {}};
	const int32_t cw = (w + 1) / 2, ch = (h + 1) / 2;
	f.y.resize(size_t(w) * size_t(h));
	f.u.resize(size_t(cw) * size_t(ch));
	f.v.resize(size_t(cw) * size_t(ch));
	std::mt19937 rng(seed);
	std::uniform_int_distribution<int> n(-3, 3);
	for (auto &p : f.y)
		p = uint8_t(120 + n(rng));
	for (auto &p : f.u)
		p = uint8_t(128 + n(rng) / 2);
	for (auto &p : f.v)
		p = uint8_t(128 + n(rng) / 2);
	if (!markers)
		return f;
	const double rgb[3][3] = {{90, 190, 255}, {255, 90, 190}, {255, 225, 40}};
	std::uniform_int_distribution<int32_t> px(30, w - 30), py(30, h - 30), pr(8, 20);
	for (int k = 0; k < 6; k++) {
		uint8_t my, mu, mv;
		yuvOf(rgb[k % 3][0], rgb[k % 3][1], rgb[k % 3][2], &my, &mu, &mv);
		const int32_t cx = px(rng), cy = py(rng), r = pr(rng);
		for (int32_t yy = cy - r; yy <= cy + r; yy++)
			for (int32_t xx = cx - r; xx <= cx + r; xx++) {
				if ((xx - cx) * (xx - cx) + (yy - cy) * (yy - cy) > r * r)
					continue;
				f.y[size_t(yy) * size_t(w) + size_t(xx)] = my;
				f.u[size_t(yy / 2) * size_t(cw) + size_t(xx / 2)] = mu;
				f.v[size_t(yy / 2) * size_t(cw) + size_t(xx / 2)] = mv;
			}
	}
	return f;
}

} // namespace

TEST(AllocGuard, CounterCountsEveryEntryPoint)
{
	begin();
	gSink = gMalloc(24);
	free(gSink);
	const uint64_t mallocFree = end();
	EXPECT_EQ(mallocFree, 2u);

	begin();
	gSink = calloc(3, 8);
	gSink = realloc(gSink, 64);
	free(gSink);
	void *p = nullptr;
	EXPECT_EQ(posix_memalign(&p, 64, 128), 0);
	free(p);
	gSink = aligned_alloc(64, 128);
	free(gSink);
	EXPECT_EQ(end(), 7u);

	begin();
	gSink = ::operator new(16);
	::operator delete(gSink);
	gSink = ::operator new[](16);
	::operator delete[](gSink);
	gSink = ::operator new(16, std::align_val_t{64});
	::operator delete(gSink, std::align_val_t{64});
	gSink = ::operator new(16, std::nothrow);
	::operator delete(gSink, std::nothrow);
	EXPECT_EQ(end(), 8u);

	// An ordinary container allocation is seen too.
	begin();
	{
		std::vector<int> v(100, 1);
		gSink = v.data();
	}
	EXPECT_GE(end(), 2u);

	// Off means off.
	gSink = gMalloc(8);
	free(gSink);
	begin();
	EXPECT_EQ(end(), 0u);
}

TEST(AllocGuard, DetectMakesNoAllocationOver300Frames)
{
	const int32_t w = 640, h = 480;
	const ClassTableQ table = testframes::markerTable();
	DetectConfig cfg;
	cfg.width = w;
	cfg.height = h;
	cfg.format = PixelFormat::kI420;
	cfg.table = &table;
	cfg.useBackground = true;
	std::vector<uint8_t> mem(detectorBytes(cfg));
	ASSERT_GT(mem.size(), 0u);
	std::vector<I420Frame> empties;
	for (uint32_t k = 0; k < 3; k++)
		empties.push_back(makeFrame(w, h, 1000 + k, false));
	// Start-up (init, learning the background) is allocation-free too.
	Detector det;
	begin();
	const bool initOk = det.init(cfg, mem.data(), mem.size()).ok();
	bool learnOk = true;
	for (const I420Frame &e : empties)
		learnOk = det.background().accumulate(e.view()).ok() && learnOk;
	learnOk = det.background().finish().ok() && learnOk;
	EXPECT_EQ(end(), 0u) << "allocation calls during init and background learning";
	ASSERT_TRUE(initOk);
	ASSERT_TRUE(learnOk);

	std::vector<I420Frame> frames;
	for (uint32_t k = 0; k < 4; k++)
		frames.push_back(makeFrame(w, h, 7 + k, true));
	DetectResult r;
	for (int warm = 0; warm < 5; warm++)
		(void)det.detect(frames[size_t(warm) % frames.size()].view(), &r);

	Status statusOr;
	uint32_t blobs = 0;
	begin();
	for (int i = 0; i < 300; i++) {
		statusOr |= det.detect(frames[size_t(i) % frames.size()].view(), &r);
		for (int c = 0; c < r.numClasses; c++)
			blobs += r.cls[c].count;
	}
	const uint64_t calls = end();
	EXPECT_EQ(calls, 0u) << "allocation calls during 300 detect() frames";
	EXPECT_EQ(statusOr, kStatusOk);
	// The frames really carried markers through the whole chain.
	EXPECT_GE(blobs, 300u * 3u);
}

TEST(AllocGuard, PipelineProcessMakesNoAllocationOver80Frames)
{
	// A tiny take on disk; opening it (config, calibration, background) may allocate.
	const std::string dir = mocapi::test::tempPath("alloc_guard").string();
	mocapi::test::TinyTakeOptions opt;
	opt.width = 320;
	opt.height = 240;
	opt.frames = 12;
	mocapi::test::writeTinyTake(dir, opt);
	mocapi::fw::TakeInputs in;
	in.dir = dir;
	mocapi::fw::TakeSession s;
	std::string err;
	ASSERT_TRUE(mocapi::fw::openTakeSession(in, nullptr, &s, &err)) << err;
	// Every frame pair copied out of the reader first, so the measured loop only processes.
	std::vector<std::vector<uint8_t>> buf[2];
	std::vector<ImageView> views[2];
	for (;;) {
		ImageView v[2];
		uint64_t tUs = 0;
		const auto r = s.reader.next(&v[0], &v[1], &tUs, &err);
		ASSERT_NE(r, mocapi::fw::StereoReader::Result::kError) << err;
		if (r == mocapi::fw::StereoReader::Result::kEnd)
			break;
		for (int i = 0; i < 2; i++) {
			buf[i].emplace_back();
			ImageView dummy;
			mocapi::fw::convertFrame(v[i], s.reader.format(), &buf[i].back(), &dummy);
		}
	}
	ASSERT_EQ(buf[0].size(), size_t(opt.frames));
	for (int i = 0; i < 2; i++)
		for (const auto &b : buf[i])
			views[i].push_back(mocapi::fw::tightView(s.reader.format(), b.data(), opt.width, opt.height));
	mocapi::fw::Pipeline &p = *s.pipeline;
	PoseFrame pose;
	const size_t n = views[0].size();
	// Warm-up: one pass over the take (tracks start, bones are learned).
	uint64_t t = 0;
	for (size_t k = 0; k < n; k++, t += 16667)
		(void)p.process(views[0][k], views[1][k], t, &pose);

	Status statusOr;
	int seen = 0;
	begin();
	for (int i = 0; i < 80; i++, t += 16667) {
		const size_t k = size_t(i) % n;
		statusOr |= p.process(views[0][k], views[1][k], t, &pose);
		for (const MarkerEstimate &m : pose.markers)
			seen += seenThisFrame(m) ? 1 : 0;
	}
	const uint64_t calls = end();
	EXPECT_EQ(calls, 0u) << "allocation calls during 80 Pipeline::process frames";
	EXPECT_TRUE(statusOr.ok());
	// The frames really went through detection and tracking to markers.
	EXPECT_GE(seen, 80 * 3);

	// Both detections on the pipeline's pair of worker threads: the same poses, byte for
	// byte, and still no allocation per frame (the hand-off is two atomics).
	auto posesCsv = [&] {
		std::string csv;
		p.resetTracking();
		uint64_t tt = 0;
		for (int i = 0; i < 40; i++, tt += 16667) {
			(void)p.process(views[0][size_t(i) % n], views[1][size_t(i) % n], tt, &pose);
			mocapi::fw::appendPosesCsvRow(&csv, pose);
		}
		return csv;
	};
	const std::string single = posesCsv();
	ASSERT_TRUE(p.useTwoThreads(true, &err)) << err;
	ASSERT_TRUE(p.twoThreads());
	EXPECT_EQ(posesCsv(), single) << "two detection threads changed the output";
	begin();
	for (int i = 0; i < 80; i++, t += 16667) {
		const size_t k = size_t(i) % n;
		statusOr |= p.process(views[0][k], views[1][k], t, &pose);
	}
	EXPECT_EQ(end(), 0u) << "allocation calls during 80 two-thread Pipeline::process frames";
	ASSERT_TRUE(p.useTwoThreads(false, &err));
	EXPECT_EQ(posesCsv(), single);
	std::filesystem::remove_all(dir);
}

TEST(AllocGuard, WireOutputsMakeNoAllocationPerPacket)
{
	// A pseudo-terminal nobody reads (the line fills: EAGAIN, superseded packets), a
	// loopback UDP receiver, a capture file, a VMC receiver (its bundles counted).
	int master = -1, slave = -1;
	char name[128] = {};
	ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
	mocapi::hal::UdpReceiver rx;
	std::string err;
	ASSERT_TRUE(rx.open("127.0.0.1:0", &err)) << err;
	mocapi::hal::UdpReceiver vmcRx;
	ASSERT_TRUE(vmcRx.open("127.0.0.1:0", &err)) << err;
	const std::string capture = mocapi::test::tempPath("alloc").string() + ".bin";
	mocapi::wire::OutputOptions opt;
	opt.serial = std::string(name) + "@921600";
	opt.udp = "127.0.0.1:" + std::to_string(rx.port());
	opt.capturePath = capture;
	opt.vmc = "127.0.0.1:" + std::to_string(vmcRx.port());
	mocapi::wire::PoseOutputs out;
	ASSERT_TRUE(out.open(opt, &err)) << err;

	PoseFrame pose;
	for (int m = 0; m < kNumMarkers; ++m) {
		pose.markers[m].posMmQ16 = {m * 6553600, -m * 65536, 131072000};
		pose.markers[m].status = TrackStatus::kMeasured;
	}
	mc_pose got;
	uint8_t buf[256];
	uint8_t vmcBuf[mocapi::wire::kVmcBundleMax];
	uint32_t decoded = 0;
	for (int warm = 0; warm < 3; ++warm) {
		ASSERT_TRUE(out.sendPose(pose, MC_FLAG_TRACKING, mocapi::hal::monotonicNs()));
		const long n = rx.receive(buf, sizeof(buf), 1000);
		ASSERT_GT(n, 0);
		ASSERT_GT(vmcRx.receive(vmcBuf, sizeof(vmcBuf), 1000), 0);
	}
	begin();
	bool ok = true;
	uint32_t bundles = 0;
	for (int i = 0; i < 300; ++i) {
		pose.tUs = uint64_t(i) * 16667u;
		ok = out.sendPose(pose, MC_FLAG_TRACKING, mocapi::hal::monotonicNs()) && ok;
		const long n = rx.receive(buf, sizeof(buf), 1000);
		if (n > 0 && mc_parse(buf, size_t(n), &got) == MC_OK && got.t_us == pose.tUs)
			++decoded;
		if (vmcRx.receive(vmcBuf, sizeof(vmcBuf), 1000) > 0 && std::memcmp(vmcBuf, "#bundle", 8) == 0)
			++bundles;
	}
	const uint64_t calls = end();
	EXPECT_EQ(calls, 0u) << "allocation calls during 300 packets";
	EXPECT_TRUE(ok);
	EXPECT_EQ(decoded, 300u);
	EXPECT_EQ(bundles, 300u);
	EXPECT_EQ(out.packets(), 303u);
	EXPECT_TRUE(out.finish(0, &err)) << err;
	std::filesystem::remove(capture);
	::close(master);
	::close(slave);
}

// The live per-frame path: replay cameras' frames through the capture hand-off, stereo
// pairing, the pipeline, the packet encoder and the outputs (UDP, a serial pty, a capture
// file), and back to their sources: no allocation per frame.
#include "live/core.hpp"
#include "live/handoff.hpp"
#include "live/replay_source.hpp"

namespace {

class ToSources final : public mocapi::fw::FrameReturn {
public:
	explicit ToSources(mocapi::hal::FrameSource **src) : src_(src) {}
	void giveBack(int view, const mocapi::hal::Frame &f) override { src_[view]->release(f); }

private:
	mocapi::hal::FrameSource **src_;
};

// The daemon's BVH recording: each tracked pose into a store reserved beforehand.
class PosesToBvh final : public mocapi::fw::PairObserver {
public:
	mocapi::fw::BvhWriter bvh;
	bool onPair(const mocapi::hal::Frame &, const mocapi::hal::Frame &, bool,
		    std::string *) override
	{
		return true;
	}
	void onPose(const PoseFrame &pose) override
	{
		if (bvh.frames() < bvh.capacity())
			bvh.add(pose);
	}
};

} // namespace

TEST(AllocGuard, LivePathMakesNoAllocationPerFramePair)
{
	const std::string dir = mocapi::test::tempPath("alloc_live").string();
	mocapi::test::TinyTakeOptions opt;
	opt.frames = 140;
	opt.timestamps = true;
	mocapi::test::writeTinyTake(dir, opt);
	mocapi::fw::TakeInputs in;
	in.dir = dir;
	mocapi::fw::TakeSession s; // the pipeline with its background learned
	std::string err;
	ASSERT_TRUE(mocapi::fw::openTakeSession(in, nullptr, &s, &err)) << err;

	const uint64_t epoch = 1'000'000'000;
	std::unique_ptr<mocapi::fw::ReplayFrameSource> cam[2];
	mocapi::hal::FrameSource *src[2];
	for (int v = 0; v < 2; ++v) {
		mocapi::fw::ReplaySourceOptions ro;
		ro.file = dir + (v ? "/right.y4m" : "/left.y4m");
		ro.timestamps = dir + (v ? "/right.ts" : "/left.ts");
		ro.realtime = false;
		ro.epochNs = &epoch;
		cam[v] = std::make_unique<mocapi::fw::ReplayFrameSource>(ro);
		mocapi::hal::FrameFormat got;
		ASSERT_TRUE(cam[v]->open({}, &got, &err)) << err;
		ASSERT_TRUE(cam[v]->start(&err)) << err;
		src[v] = cam[v].get();
	}
	int master = -1, slave = -1;
	char name[128] = {};
	ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
	mocapi::hal::UdpReceiver rx;
	ASSERT_TRUE(rx.open("127.0.0.1:0", &err)) << err;
	mocapi::wire::OutputOptions wo;
	wo.serial = std::string(name) + "@921600";
	wo.udp = "127.0.0.1:" + std::to_string(rx.port());
	wo.capturePath = dir + "/live.bin";
	mocapi::hal::UdpReceiver vmcRx;
	ASSERT_TRUE(vmcRx.open("127.0.0.1:0", &err)) << err;
	wo.vmc = "127.0.0.1:" + std::to_string(vmcRx.port());
	mocapi::wire::PoseOutputs out;
	ASSERT_TRUE(out.open(wo, &err)) << err;
	ToSources ret(src);
	auto core = std::make_unique<mocapi::fw::LiveCore>();
	core->init(s.pipeline.get(), &out, &ret, mocapi::fw::halfFramePeriodNs(30, 1), true);
	PosesToBvh rec;
	rec.bvh.reserve(130);
	core->setObserver(&rec);
	core->setState(mocapi::fw::LiveState::kTracking);
	mocapi::fw::FrameHandoff<mocapi::hal::Frame> handoff[2];

	// One frame pair: source -> hand-off -> core (pairing, pipeline, packet) -> back.
	bool ok = true;
	int vmcBundles = 0;
	auto step = [&] {
		for (int v = 0; v < 2; ++v) {
			mocapi::hal::Frame f, d;
			while (handoff[v].takeReturned(&d))
				src[v]->release(d);
			if (src[v]->next(0, &f, &err) != mocapi::hal::SourceEvent::kFrame) {
				ok = false;
				return;
			}
			if (handoff[v].publish(f, &d))
				src[v]->release(d);
			mocapi::hal::Frame t;
			if (!handoff[v].take(&t) || !core->offer(v, t, &err))
				ok = false;
		}
		out.service(mocapi::hal::monotonicNs());
		uint8_t b[mocapi::wire::kVmcBundleMax];
		while (vmcRx.receive(b, sizeof(b), 0) > 0)
			++vmcBundles;
	};
	for (int warm = 0; warm < 20; ++warm)
		step();
	ASSERT_TRUE(ok) << err;
	uint8_t buf[256];
	while (rx.receive(buf, sizeof(buf), 0) > 0) {
	}
	int seen = 0;
	begin();
	for (int i = 0; i < 110; ++i) {
		step();
		for (const MarkerEstimate &m : core->lastPose().markers)
			seen += seenThisFrame(m) ? 1 : 0;
	}
	const uint64_t calls = end();
	EXPECT_EQ(calls, 0u) << "allocation calls during 110 live frame pairs";
	EXPECT_TRUE(ok) << err;
	// Every pair went all the way: pipeline, packets, markers seen.
	EXPECT_EQ(core->total().pairs, 130u);
	EXPECT_EQ(core->total().packets, 130u);
	EXPECT_EQ(out.packets(), 130u);
	EXPECT_EQ(rec.bvh.frames(), 130u);
	EXPECT_GT(vmcBundles, 100) << "VMC bundles sent and received";
	EXPECT_GE(seen, 110 * 3);
	EXPECT_TRUE(out.finish(0, &err)) << err;
	core.reset();
	::close(master);
	::close(slave);
	std::filesystem::remove_all(dir);
}
