// Fault runs of the live path: what mocapi does when its cameras or outputs misbehave,
// specified and checked here (README of firmware/src/live, "Faults"):
//   - a camera unplugged mid-stream and back: its capture reports a fault naming the camera
//     (the daemon's fault state), no pair forms and no packet goes out while it is gone, every
//     frame of the other camera is given back (nothing queues), and pairs and packets resume
//     with the first frame after it is back, the packet sequence continuing without a gap;
//   - both cameras stalling: no pair and no packet, at most one frame waiting, and pairing
//     resumes at once when frames flow again (no frame dropped as late or as time backwards);
//   - one camera at half rate: a pair for every frame of the slower camera, the faster
//     camera's other frames dropped as superseded (counted), a packet per pair;
//   - a timestamp jumping back (one frame stamped a second early): that frame alone is dropped
//     as "time backwards" (counted), its partner finds no partner (dropped, counted), the next
//     frames pair;
//   - timestamps jumping back and staying back (a clock reset, 100 ms): two frames dropped as
//     time backwards, the third restarts the camera's history, no pair forms while the two
//     clocks disagree by more than the pairing bound, and the daemon's supervisor is in the
//     fault state 2 s later naming the 100 ms; at that turn the pairer re-pairs the camera by
//     the frames' arrival times, every frame pairs from then on, and the fault ends a second
//     later (tracking again within 3 s and 3 frames of the reset, packets without a gap);
//   - an unreachable UDP destination (no listener; an address without a route): sending never
//     blocks and never fails the run, what could not be sent is counted, and packets arrive
//     once a receiver listens, the sequence continuing;
//   - a full disk while recording (RLIMIT_FSIZE with SIGXFSZ ignored: writes fail as on a
//     full disk): `mocapi record` stops with exit 1 and a message naming the file and the
//     reason, and leaves no take, no partial file and no temporary behind.
// The serial line's EAGAIN (a slow receiver) and vanishing device (EIO, then reopened by its
// path) are tests/wire/test_hal_serial.cpp; a V4L2 device unplugged and reopened with back-off
// is tests/hal/test_v4l2_source.cpp.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "app/pipeline.hpp"
#include "hal/clock.hpp"
#include "hal/udp.hpp"
#include "live/capture.hpp"
#include "live/core.hpp"
#include "live/pairing.hpp"
#include "live/replay_source.hpp"
#include "live/supervisor.hpp"
#include "mocapi/packet.h"
#include "support/mocapi_command.hpp"
#include "support/temp_dir.hpp"
#include "tiny_take.hpp"
#include "wire/outputs.hpp"

extern char **environ;

using namespace mocapi;

namespace {

namespace fs = std::filesystem;

// A camera that misbehaves on cue: a replay camera underneath (real frames, the take's
// times), and per call of next() what happens to the frame it would give: passed, lost to a
// stall (a timeout), lost to an unplug (disconnected), or passed with its time shifted.
class FaultyCamera final : public hal::FrameSource {
public:
	// kEarly: this frame alone stamped earlyNs early; kReset: this frame and every later one
	// (the camera's clock reset by earlyNs and staying there) until kRestore.
	enum class Act { kPass, kStall, kGone, kEarly, kReset, kRestore };
	FaultyCamera(std::unique_ptr<hal::FrameSource> inner, std::string name)
	    : inner_(std::move(inner)), name_(std::move(name))
	{
	}
	std::vector<Act> script; // per next() call; past its end: kPass
	uint64_t earlyNs = 1'000'000'000;
	uint64_t trueNs = 0; // the last frame's capture time before any shift

	bool open(const hal::FrameFormat &want, hal::FrameFormat *got, std::string *err) override
	{
		return inner_->open(want, got, err);
	}
	bool start(std::string *err) override { return inner_->start(err); }
	hal::SourceEvent next(int timeoutMs, hal::Frame *frame, std::string *err) override
	{
		const Act a = call_ < script.size() ? script[call_] : Act::kPass;
		++call_;
		const hal::SourceEvent ev = inner_->next(timeoutMs, frame, err);
		if (ev != hal::SourceEvent::kFrame)
			return ev;
		trueNs = frame->captureNs;
		if (a == Act::kReset || a == Act::kRestore)
			reset_ = a == Act::kReset;
		if (reset_)
			frame->captureNs -= earlyNs;
		switch (a) {
		case Act::kPass:
		case Act::kReset:
		case Act::kRestore:
			return ev;
		case Act::kEarly:
			frame->captureNs -= earlyNs;
			return ev;
		case Act::kStall:
			inner_->release(*frame);
			++stats_.timeouts;
			return hal::SourceEvent::kTimeout;
		case Act::kGone:
			inner_->release(*frame);
			if (!gone_)
				++stats_.disconnects;
			gone_ = true;
			*err = name_ + ": disconnected (ENODEV)";
			return hal::SourceEvent::kDisconnected;
		}
		return ev;
	}
	void release(const hal::Frame &f) override { inner_->release(f); }
	void stop() override { inner_->stop(); }
	const hal::SourceStats &stats() const override { return stats_; }
	const std::string &name() const override { return name_; }

private:
	std::unique_ptr<hal::FrameSource> inner_;
	std::string name_;
	size_t call_ = 0;
	bool gone_ = false;
	bool reset_ = false;
	hal::SourceStats stats_;
};

class ToSources final : public fw::FrameReturn {
public:
	explicit ToSources(hal::FrameSource **s) : s_(s) {}
	void giveBack(int view, const hal::Frame &f) override
	{
		s_[view]->release(f);
		++returned[view];
	}
	uint64_t returned[2] = {0, 0};

private:
	hal::FrameSource **s_;
};

// A tiny take's two cameras behind FaultyCamera, a core tracking (its background learned
// from the first pairs), pose packets to a loopback UDP receiver.
class LiveFaults : public ::testing::Test {
protected:
	void SetUp() override
	{
		dir_ = mocapi::test::tempPath("live_faults").string();
		test::TinyTakeOptions o;
		o.frames = 12;
		test::writeTinyTake(dir_, o);
		fw::TakeInputs in;
		in.dir = dir_;
		std::string err;
		ASSERT_TRUE(fw::openTakeSession(in, nullptr, &ts_, &err)) << err;
		ASSERT_TRUE(ts_.pipeline->init(ts_.config, ts_.calib, o.width, o.height,
					       dsp::PixelFormat::kI422, &err))
		    << err;
		for (int v = 0; v < 2; ++v) {
			fw::ReplaySourceOptions ro;
			ro.file = dir_ + (v ? "/right.y4m" : "/left.y4m");
			ro.loop = true;
			ro.realtime = false;
			ro.epochNs = &epoch_;
			cam_[v] = new FaultyCamera(std::make_unique<fw::ReplayFrameSource>(ro),
						   v ? "right camera" : "left camera");
			owned_[v].reset(cam_[v]);
			src_[v] = cam_[v];
			ASSERT_TRUE(cam_[v]->open({}, &fmt_, &err) && cam_[v]->start(&err)) << err;
		}
		periodNs_ = uint64_t(fmt_.fpsDen) * 1'000'000'000u / uint64_t(fmt_.fpsNum);
		ASSERT_TRUE(rx_.open("127.0.0.1:0", &err)) << err;
		wire::OutputOptions wo;
		wo.udp = "127.0.0.1:" + std::to_string(rx_.port());
		ASSERT_TRUE(outputs_.open(wo, &err)) << err;
		ret_ = std::make_unique<ToSources>(src_);
		core_.init(ts_.pipeline.get(), &outputs_, ret_.get(),
			   fw::halfFramePeriodNs(fmt_.fpsNum, fmt_.fpsDen), false);
		core_.startLearning(2);
	}
	void TearDown() override
	{
		core_.flush();
		fs::remove_all(dir_);
	}

	// One period of both cameras: each camera's next() once, frames offered in time order
	// (as the daemon's main loop does). Returns what the cameras said.
	struct Tick {
		hal::SourceEvent ev[2];
	};
	Tick tick()
	{
		Tick t{};
		hal::Frame f[2];
		std::string err;
		for (int v = 0; v < 2; ++v) {
			t.ev[v] = src_[v]->next(0, &f[v], &err);
			// Arrival on the host: 4 ms (left) and 5 ms (right) after the true capture.
			f[v].arrivalNs = cam_[v]->trueNs + (4u + uint64_t(v)) * 1'000'000u;
			if (t.ev[v] != hal::SourceEvent::kFrame &&
			    t.ev[v] != hal::SourceEvent::kTimeout)
				lastError_ = err;
		}
		int order[2] = {0, 1};
		if (t.ev[0] == hal::SourceEvent::kFrame && t.ev[1] == hal::SourceEvent::kFrame &&
		    f[1].captureNs < f[0].captureNs)
			std::swap(order[0], order[1]);
		for (int v : order) {
			if (t.ev[v] == hal::SourceEvent::kFrame) {
				EXPECT_TRUE(core_.offer(v, f[v], &err)) << err;
			}
		}
		return t;
	}
	void ticks(int n)
	{
		for (int i = 0; i < n; ++i)
			(void)tick();
	}
	// Packets received so far (their sequence numbers).
	std::vector<uint32_t> received()
	{
		uint8_t buf[2048];
		long n;
		while ((n = rx_.receive(buf, sizeof(buf), 20)) > 0) {
			mc_pose p;
			if (mc_parse(buf, size_t(n), &p) == MC_OK)
				seqs_.push_back(p.seq);
		}
		return seqs_;
	}
	// Learned, tracking, a few packets out.
	void warmUp()
	{
		ticks(2);
		ASSERT_EQ(core_.state(), fw::LiveState::kTracking);
		ticks(4);
		ASSERT_EQ(core_.total().processed, 4u);
	}
	static void expectNoGap(const std::vector<uint32_t> &s)
	{
		for (size_t k = 0; k < s.size(); ++k)
			ASSERT_EQ(s[k], uint32_t(k)) << "packet " << k;
	}
	const fw::PairStats &pairs() const { return core_.pairer().stats(); }

	std::string dir_;
	fw::TakeSession ts_;
	uint64_t epoch_ = 5'000'000'000;
	FaultyCamera *cam_[2] = {nullptr, nullptr};
	std::unique_ptr<hal::FrameSource> owned_[2];
	hal::FrameSource *src_[2] = {nullptr, nullptr};
	hal::FrameFormat fmt_;
	uint64_t periodNs_ = 0;
	hal::UdpReceiver rx_;
	wire::PoseOutputs outputs_;
	std::unique_ptr<ToSources> ret_;
	fw::LiveCore core_;
	std::vector<uint32_t> seqs_;
	std::string lastError_;
};

using Act = FaultyCamera::Act;

} // namespace

TEST_F(LiveFaults, CameraUnpluggedMidStreamAndBack)
{
	// Calls 0-5 pass (learning, then tracking), 6-15 the right camera is gone, then back.
	cam_[1]->script.assign(6, Act::kPass);
	cam_[1]->script.resize(16, Act::kGone);
	ASSERT_NO_FATAL_FAILURE(warmUp());
	int disconnected = 0;
	for (int i = 0; i < 10; ++i)
		disconnected += tick().ev[1] == hal::SourceEvent::kDisconnected ? 1 : 0;
	EXPECT_EQ(disconnected, 10);
	EXPECT_EQ(lastError_, "right camera: disconnected (ENODEV)");
	EXPECT_EQ(core_.total().processed, 4u) << "no pair while a camera is gone";
	EXPECT_EQ(core_.total().framesIn[0], 16u);
	// The left camera's frames were given back as they found no partner (one may wait).
	EXPECT_GE(ret_->returned[0], 15u);
	EXPECT_EQ(pairs().dropped[0][int(fw::PairDrop::kSuperseded)], 9u);
	// Back: the first tick pairs again.
	(void)tick();
	EXPECT_EQ(core_.total().processed, 5u);
	ticks(5);
	EXPECT_EQ(core_.total().processed, 10u);
	EXPECT_EQ(pairs().dropped[1][int(fw::PairDrop::kBackwards)], 0u);
	const std::vector<uint32_t> got = received();
	EXPECT_EQ(got.size(), 10u);
	expectNoGap(got);
}

TEST_F(LiveFaults, BothCamerasStallThenResume)
{
	for (FaultyCamera *c : cam_) {
		c->script.assign(6, Act::kPass);
		c->script.resize(36, Act::kStall); // a second at 30 fps
	}
	ASSERT_NO_FATAL_FAILURE(warmUp());
	for (int i = 0; i < 30; ++i) {
		const Tick t = tick();
		EXPECT_EQ(t.ev[0], hal::SourceEvent::kTimeout);
		EXPECT_EQ(t.ev[1], hal::SourceEvent::kTimeout);
		EXPECT_FALSE(core_.pairer().waiting(0) && core_.pairer().waiting(1));
	}
	EXPECT_EQ(core_.total().processed, 4u);
	ticks(6);
	EXPECT_EQ(core_.total().processed, 10u) << "every pair after the stall";
	for (int v = 0; v < 2; ++v)
		for (int c = 0; c < fw::kPairDropCauses; ++c)
			EXPECT_EQ(pairs().dropped[v][c], 0u) << "view " << v << " cause " << c;
	const std::vector<uint32_t> got = received();
	EXPECT_EQ(got.size(), 10u);
	expectNoGap(got);
}

TEST_F(LiveFaults, OneCameraAtHalfRate)
{
	// The right camera delivers every other frame after the warm-up.
	cam_[1]->script.assign(6, Act::kPass);
	for (int i = 0; i < 40; ++i)
		cam_[1]->script.push_back(i % 2 ? Act::kStall : Act::kPass);
	ASSERT_NO_FATAL_FAILURE(warmUp());
	ticks(40);
	EXPECT_EQ(core_.total().processed, 4u + 20u) << "a pair per frame of the slower camera";
	EXPECT_EQ(core_.total().framesIn[0], 46u);
	EXPECT_EQ(core_.total().framesIn[1], 26u);
	// Each unmatched left frame waits until the next left frame supersedes it (the last
	// one still waits).
	EXPECT_EQ(pairs().dropped[0][int(fw::PairDrop::kSuperseded)], 19u);
	EXPECT_EQ(pairs().dropped[1][int(fw::PairDrop::kNoPartner)] +
		      pairs().dropped[1][int(fw::PairDrop::kSuperseded)],
		  0u);
	const std::vector<uint32_t> got = received();
	EXPECT_EQ(got.size(), 24u);
	expectNoGap(got);
}

TEST_F(LiveFaults, TimestampJumpsBackOnce)
{
	cam_[0]->script.assign(6, Act::kPass);
	cam_[0]->script.push_back(Act::kEarly); // call 6: stamped a second early
	ASSERT_NO_FATAL_FAILURE(warmUp());
	(void)tick();
	EXPECT_EQ(pairs().dropped[0][int(fw::PairDrop::kBackwards)], 1u);
	EXPECT_EQ(core_.total().processed, 4u);
	ticks(5);
	// The right frame of the bad tick waited alone; the next left frame is a period later,
	// beyond the bound: it had no partner.
	EXPECT_EQ(pairs().dropped[1][int(fw::PairDrop::kNoPartner)], 1u);
	EXPECT_EQ(core_.total().processed, 9u) << "pairs again from the next frame";
	const std::vector<uint32_t> got = received();
	EXPECT_EQ(got.size(), 9u);
	expectNoGap(got);
}

TEST_F(LiveFaults, TimestampsJumpBackAndStayBackAreAFaultThenPairAgainByArrival)
{
	// The left clock 100 ms back and staying there for good: two frames are dropped as time
	// backwards, the third restarts the left history, and no pair forms (100 ms is beyond the
	// pairing bound). The daemon's supervisor, fed as the main loop feeds it, is in the fault
	// state 2 s later, naming the difference; at that turn the pairer re-pairs by arrival
	// (the frames arrive 4-5 ms after their true capture time), pairs form from the next
	// frame, and the fault ends a second later: tracking again within 3 s and a few frames of
	// the reset, the packets' sequence without a gap.
	cam_[0]->earlyNs = 100'000'000;
	cam_[0]->script.assign(6, Act::kPass);
	cam_[0]->script.push_back(Act::kReset);
	ASSERT_NO_FATAL_FAILURE(warmUp());
	struct Sink final : fw::SupervisorSink {
		std::vector<std::string> log, notes;
		void logLine(const std::string &l) override { log.push_back(l); }
		void notify(const std::string &m) override { notes.push_back(m); }
	} sink;
	fw::LiveSupervisor sup;
	sup.start("left camera", "right camera", cam_[0]->trueNs, &sink);
	fw::LiveState state = sup.update(fw::LiveState::kTracking, cam_[0]->trueNs);
	uint64_t resetAt = 0, faultAt = 0, resyncAt = 0, backAt = 0;
	uint64_t processedAtResync = 0;
	int resyncs = 0;
	for (int i = 0; i < 150 && backAt == 0; ++i) {
		(void)tick();
		const uint64_t now = cam_[0]->trueNs + 4'000'000;
		if (resetAt == 0)
			resetAt = now;
		sup.cameraFrame(0, now);
		sup.cameraFrame(1, now);
		const uint64_t t0 = core_.pairer().lastTimeNs(0), t1 = core_.pairer().lastTimeNs(1);
		sup.pairs(pairs().pairs, t0 > t1 ? t0 - t1 : t1 - t0, core_.pairer().maxSkewNs(),
			  now);
		state = sup.update(state, now);
		if (state == fw::LiveState::kFault && faultAt == 0)
			faultAt = now;
		if (sup.takeResync(now)) {
			int view = -1;
			int64_t off = 0;
			ASSERT_TRUE(core_.resyncByArrival(&view, &off));
			EXPECT_EQ(view, 0);
			// 100 ms, less the 1 ms by which the right frames arrive later.
			EXPECT_NEAR(double(off), 100e6, 1.5e6);
			++resyncs;
			resyncAt = now;
			processedAtResync = core_.total().processed;
		}
		if (faultAt != 0 && state == fw::LiveState::kTracking)
			backAt = now;
	}
	EXPECT_EQ(pairs().dropped[0][int(fw::PairDrop::kBackwards)], 2u);
	EXPECT_EQ(pairs().clockResets[0], 1u);
	EXPECT_EQ(pairs().resyncs[0], 1u);
	EXPECT_EQ(pairs().resyncs[1], 0u);
	EXPECT_EQ(resyncs, 1);
	EXPECT_EQ(processedAtResync, 4u) << "no pair between the reset and the resync";
	ASSERT_NE(faultAt, 0u);
	EXPECT_EQ(resyncAt, faultAt) << "re-paired at the turn the fault is raised";
	ASSERT_GE(sink.log.size(), 2u);
	EXPECT_EQ(sink.log[0].rfind("fault: no pair for 2.", 0), 0u) << sink.log[0];
	EXPECT_NE(sink.log[0].find("left camera and right camera capture times 100.00 ms apart, "
				   "more than the pairing bound 16.66 ms"),
		  std::string::npos)
	    << sink.log[0];
	EXPECT_EQ(sink.log.back(), "cameras back: tracking");
	ASSERT_NE(backAt, 0u) << "tracking again";
	EXPECT_EQ(state, fw::LiveState::kTracking);
	EXPECT_LE(backAt - resetAt,
		  fw::LiveSupervisor::kNoPairNs + fw::LiveSupervisor::kRecoverNs + 3 * periodNs_);
	// Every frame after the resync paired: one packet per tick, in sequence.
	const uint64_t ticksAfter = (backAt - resyncAt + periodNs_ / 2) / periodNs_;
	EXPECT_EQ(core_.total().processed, 4u + ticksAfter);
	ticks(5);
	EXPECT_EQ(core_.total().processed, 4u + ticksAfter + 5u);
	const std::vector<uint32_t> got = received();
	EXPECT_EQ(got.size(), core_.total().processed);
	expectNoGap(got);
}

TEST_F(LiveFaults, CaptureThreadReportsTheUnplugAndFramesFlowAgain)
{
	// The daemon's view of an unplug: CameraCapture (the capture thread) flags a fault with
	// the source's message, counts it, and hands over frames again once the camera is back.
	fw::ReplaySourceOptions ro;
	ro.file = dir_ + "/right.y4m";
	ro.loop = true;
	ro.realtime = false;
	auto cam = std::make_unique<FaultyCamera>(std::make_unique<fw::ReplayFrameSource>(ro),
						  "right camera");
	cam->script.assign(3, Act::kPass);
	cam->script.resize(6, Act::kGone);
	fw::CameraCapture cap;
	hal::Waker waker;
	std::string err;
	ASSERT_TRUE(waker.open(&err)) << err;
	hal::FrameFormat got;
	ASSERT_TRUE(cap.open(std::move(cam), {}, &got, &err)) << err;
	ASSERT_TRUE(cap.start(&waker, true, &err)) << err;
	int frames = 0;
	bool faulted = false;
	std::string fault;
	const uint64_t t0 = hal::monotonicNs();
	while (hal::monotonicNs() - t0 < 10'000'000'000ull && (frames < 6 || !faulted)) {
		hal::Frame f;
		if (cap.take(&f)) {
			++frames;
			cap.giveBack(f);
		}
		if (cap.faulted()) {
			faulted = true;
			fault = cap.takeError();
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(1));
	}
	cap.stop();
	EXPECT_TRUE(faulted);
	EXPECT_EQ(fault, "right camera: disconnected (ENODEV)");
	EXPECT_GE(frames, 6) << "frames before and after the unplug";
	EXPECT_EQ(cap.counters().errors, 3u);
	EXPECT_EQ(cap.counters().disconnects, 1u);
}

TEST(LiveFaultsUdp, UnreachableDestinationNeverBlocksAndRecovers)
{
	// A port nobody listens on: bind one, note it, close it.
	int probe = ::socket(AF_INET, SOCK_DGRAM, 0);
	ASSERT_GE(probe, 0);
	sockaddr_in a{};
	a.sin_family = AF_INET;
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	socklen_t len = sizeof(a);
	ASSERT_EQ(::bind(probe, reinterpret_cast<sockaddr *>(&a), sizeof(a)), 0);
	ASSERT_EQ(::getsockname(probe, reinterpret_cast<sockaddr *>(&a), &len), 0);
	const int port = ntohs(a.sin_port);
	::close(probe);

	std::string err;
	wire::PoseOutputs out;
	wire::OutputOptions wo;
	wo.udp = "127.0.0.1:" + std::to_string(port);
	ASSERT_TRUE(out.open(wo, &err)) << err;
	dsp::PoseFrame pose{};
	const uint64_t t0 = hal::monotonicNs();
	for (int i = 0; i < 200; ++i) {
		ASSERT_TRUE(out.sendPose(pose, MC_FLAG_TRACKING, hal::monotonicNs()))
		    << "an unreachable peer never fails the run";
		std::this_thread::sleep_for(std::chrono::microseconds(200));
	}
	EXPECT_LT(hal::monotonicNs() - t0, 2'000'000'000ull) << "never blocks";
	// Nobody listens: the datagrams leave (the kernel discards them) and are counted as sent.
	EXPECT_NE(out.summary().find("200 packets sent"), std::string::npos) << out.summary();

	// A receiver appears on that port: packets arrive.
	hal::UdpReceiver rx;
	ASSERT_TRUE(rx.open("127.0.0.1:" + std::to_string(port), &err)) << err;
	int arrived = 0;
	for (int i = 0; i < 50; ++i) {
		ASSERT_TRUE(out.sendPose(pose, MC_FLAG_TRACKING, hal::monotonicNs()));
		uint8_t buf[2048];
		const long n = rx.receive(buf, sizeof(buf), 20);
		mc_pose p;
		if (n > 0 && mc_parse(buf, size_t(n), &p) == MC_OK) {
			++arrived;
			EXPECT_GE(p.seq, 200u);
		}
	}
	EXPECT_GE(arrived, 45);

	// An address without a route (TEST-NET-1 where there is no default route, else it just
	// leaves): never blocks, never fails.
	hal::UdpSender far;
	ASSERT_TRUE(far.open("192.0.2.1:9", {}, &err)) << err;
	const uint64_t t1 = hal::monotonicNs();
	const uint8_t b[16] = {};
	for (int i = 0; i < 100; ++i)
		(void)far.send(b, sizeof(b));
	EXPECT_LT(hal::monotonicNs() - t1, 1'000'000'000ull);
	const hal::UdpStats &fs_ = far.stats();
	EXPECT_EQ(fs_.sent + fs_.dropBusy + fs_.dropRefused + fs_.dropError, 100u);
}

#ifdef MOCAPI_BIN
namespace {

int shell(const std::string &cmd)
{
	const char *argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
	pid_t pid = -1;
	if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char **>(argv), environ) != 0)
		return -1;
	int st = 0;
	if (waitpid(pid, &st, 0) != pid)
		return -1;
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

} // namespace

TEST(LiveFaultsDisk, FullDiskWhileRecordingLeavesNoTakeAndSaysWhy)
{
	// Cross builds: the ARM mocapi runs through the same emulator as this test (qemu-user);
	// the file-size limit then holds for the emulator's writes on mocapi's behalf.
	const std::string mocapi = mocapi::test::mocapiCommand();
	const std::string dir = mocapi::test::tempPath("live_full").string();
	test::TinyTakeOptions o;
	o.frames = 12;
	test::writeTinyTake(dir + "/take", o);
	std::ofstream(dir + "/rec.conf")
	    << "[run]\nbackground = bg\n[replay]\ntake = take\npace = max\n[output]\nudp = off\n"
	       "serial = off\n";
	ASSERT_EQ(shell(mocapi + " background --config '" + dir + "/rec.conf' >'" + dir +
			"/bg.out' 2>&1"),
		  0)
	    << test::readFile(dir + "/bg.out");
	// One frame of 320x240 4:2:2 is 153600 bytes: a 200 KiB file limit fails the second.
	const int rc =
	    shell("trap '' XFSZ; ulimit -f 200; exec " + mocapi + " record '" + dir +
		  "/rec' --config '" + dir + "/rec.conf' --frames 10 >'" + dir + "/rec.out' 2>&1");
	const std::string log = test::readFile(dir + "/rec.out");
	EXPECT_EQ(rc, 1) << log;
	EXPECT_NE(log.find("rec/left.y4m"), std::string::npos) << "names the file: " << log;
	EXPECT_NE(log.find("File too large"), std::string::npos) << "says why: " << log;
	// Nothing of the take is left: no directory, or an empty one; no temporary anywhere.
	std::error_code ec;
	EXPECT_TRUE(!fs::exists(dir + "/rec") || fs::is_empty(dir + "/rec", ec)) << log;
	for (const fs::directory_entry &e : fs::recursive_directory_iterator(dir))
		EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
	fs::remove_all(dir);
}
#endif
