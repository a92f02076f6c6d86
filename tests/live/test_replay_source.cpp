// The replay camera (live/replay_source.hpp) and the live core's states (live/core.hpp), in
// process: timestamps from the .ts sidecar or the frame rate, a shared start time, looping,
// every buffer held (a timeout, like a camera with none queued), realtime pacing; idle pairs
// are not processed, learning turns into tracking after the asked-for pairs.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include <unistd.h>

#include "app/pipeline.hpp"
#include "hal/clock.hpp"
#include "live/core.hpp"
#include "live/replay_source.hpp"
#include "support/temp_dir.hpp"
#include "tiny_take.hpp"

using namespace mocapi;

namespace {

class ReplayTake : public ::testing::Test {
protected:
	void SetUp() override
	{
		dir_ = mocapi::test::tempPath("replay_source").string();
		test::TinyTakeOptions o;
		o.frames = 5;
		o.timestamps = true;
		test::writeTinyTake(dir_, o);
	}
	void TearDown() override { std::filesystem::remove_all(dir_); }
	std::unique_ptr<fw::ReplayFrameSource> open(bool ts, bool loop, bool realtime,
						    const uint64_t *epoch)
	{
		fw::ReplaySourceOptions o;
		o.file = dir_ + "/left.y4m";
		o.timestamps = ts ? dir_ + "/left.ts" : "";
		o.loop = loop;
		o.realtime = realtime;
		o.epochNs = epoch;
		auto s = std::make_unique<fw::ReplayFrameSource>(o);
		hal::FrameFormat got;
		std::string err;
		EXPECT_TRUE(s->open({}, &got, &err)) << err;
		EXPECT_EQ(got.width, 320);
		EXPECT_EQ(got.format, hal::PixelFormat::kI422);
		EXPECT_TRUE(s->start(&err)) << err;
		return s;
	}
	std::string dir_;
};

class Discard final : public fw::FrameReturn {
public:
	explicit Discard(hal::FrameSource **s) : s_(s) {}
	void giveBack(int view, const hal::Frame &f) override { s_[view]->release(f); }

private:
	hal::FrameSource **s_;
};

} // namespace

TEST_F(ReplayTake, TimestampsFromTheSidecarRelativeToTheSharedEpochAndLooping)
{
	// left.ts: 1000000 + k * 33333 + (k % 3) * 100 (tests/firmware/tiny_take.cpp).
	const uint64_t epoch = 5'000'000'000;
	auto s = open(true, true, false, &epoch);
	std::string err;
	const uint64_t want[5] = {0, 33433, 66866, 99999, 133432};
	for (int pass = 0; pass < 2; ++pass)
		for (int k = 0; k < 5; ++k) {
			hal::Frame f;
			ASSERT_EQ(s->next(0, &f, &err), hal::SourceEvent::kFrame) << err;
			// The second pass continues one frame period (the last spacing) after the
			// first.
			const uint64_t us = want[k] + (pass ? want[4] + 33433 : 0);
			EXPECT_EQ(f.captureNs, epoch + us * 1000)
			    << "pass " << pass << " frame " << k;
			EXPECT_EQ(f.sequence, uint32_t(pass * 5 + k));
			s->release(f);
		}
	EXPECT_EQ(s->stats().frames, 10u);
}

TEST_F(ReplayTake, FrameRateTimesEndAndHeldBuffers)
{
	const uint64_t epoch = 1'000'000'000;
	auto s = open(false, false, false, &epoch);
	std::string err;
	hal::Frame held[fw::ReplayFrameSource::kSlots];
	for (int k = 0; k < 5; ++k) {
		ASSERT_EQ(s->next(0, &held[k], &err), hal::SourceEvent::kFrame) << err;
		EXPECT_EQ(held[k].captureNs, epoch + fw::frameTimeUs(k, 30, 1) * 1000);
		EXPECT_NE(held[k].plane[0], k ? held[k - 1].plane[0] : nullptr)
		    << "a buffer of its own";
	}
	hal::Frame f;
	EXPECT_EQ(s->next(0, &f, &err), hal::SourceEvent::kEnd);
	for (int k = 0; k < 5; ++k)
		s->release(held[k]);

	// Every buffer held by the caller: a timeout until one comes back.
	auto l = open(false, true, false, &epoch);
	for (int k = 0; k < fw::ReplayFrameSource::kSlots; ++k)
		ASSERT_EQ(l->next(0, &held[k], &err), hal::SourceEvent::kFrame) << err;
	EXPECT_EQ(l->next(0, &f, &err), hal::SourceEvent::kTimeout);
	l->release(held[2]);
	ASSERT_EQ(l->next(0, &f, &err), hal::SourceEvent::kFrame);
	EXPECT_EQ(f.slot, held[2].slot);
}

TEST_F(ReplayTake, RealtimeWaitsForEachFramesTime)
{
	// The first frame is due 300 ms from now: time for open() on a loaded machine or under
	// qemu-user (20 ms was not), yet well inside next()'s 1 s timeout below.
	const uint64_t epoch = (hal::monotonicNs() / 1000 + 300'000) * 1000;
	auto s = open(true, false, true, &epoch);
	std::string err;
	hal::Frame f;
	// A 1 ms timeout before the first frame is due: nothing yet.
	EXPECT_EQ(s->next(1, &f, &err), hal::SourceEvent::kTimeout);
	for (int k = 0; k < 5; ++k) {
		ASSERT_EQ(s->next(1000, &f, &err), hal::SourceEvent::kFrame) << err;
		const uint64_t now = hal::monotonicNs();
		EXPECT_GE(now, f.captureNs) << "not before its capture time";
		s->release(f);
	}
}

TEST_F(ReplayTake, CoreStatesIdleLearningTracking)
{
	fw::TakeInputs in;
	in.dir = dir_;
	fw::TakeSession ts;
	std::string err;
	ASSERT_TRUE(fw::openTakeSession(in, nullptr, &ts, &err)) << err;
	// Fresh detectors: the core learns the background itself.
	ASSERT_TRUE(ts.pipeline->init(ts.config, ts.calib, 320, 240, dsp::PixelFormat::kI422, &err))
	    << err;
	const uint64_t epoch = 1'000'000'000;
	std::unique_ptr<fw::ReplayFrameSource> cam[2];
	hal::FrameSource *src[2];
	for (int v = 0; v < 2; ++v) {
		fw::ReplaySourceOptions o;
		o.file = dir_ + (v ? "/right.y4m" : "/left.y4m");
		o.loop = true;
		o.realtime = false;
		o.epochNs = &epoch;
		cam[v] = std::make_unique<fw::ReplayFrameSource>(o);
		hal::FrameFormat got;
		ASSERT_TRUE(cam[v]->open({}, &got, &err) && cam[v]->start(&err)) << err;
		src[v] = cam[v].get();
	}
	Discard ret(src);
	fw::LiveCore core;
	core.init(ts.pipeline.get(), nullptr, &ret, fw::halfFramePeriodNs(30, 1), false);
	auto pairs = [&](int n) {
		for (int i = 0; i < n; ++i)
			for (int v = 0; v < 2; ++v) {
				hal::Frame f;
				ASSERT_EQ(src[v]->next(0, &f, &err), hal::SourceEvent::kFrame)
				    << err;
				ASSERT_TRUE(core.offer(v, f, &err)) << err;
			}
	};
	core.setState(fw::LiveState::kIdle);
	pairs(4);
	EXPECT_EQ(core.total().pairs, 4u);
	EXPECT_EQ(core.total().processed, 0u) << "idle: paired, not processed";
	core.startLearning(3);
	pairs(2);
	EXPECT_EQ(core.state(), fw::LiveState::kLearning);
	EXPECT_FALSE(core.hasBackground());
	pairs(1);
	EXPECT_EQ(core.state(), fw::LiveState::kTracking);
	EXPECT_TRUE(core.hasBackground());
	EXPECT_TRUE(core.takeLearned());
	EXPECT_FALSE(core.takeLearned());
	pairs(5);
	EXPECT_EQ(core.total().processed, 5u);
	EXPECT_EQ(core.total().packets, 5u);
	EXPECT_GT(core.latency().count(), 0u);
	core.flush();
}
