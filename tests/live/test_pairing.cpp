// Stereo pairing (live/pairing.hpp) and the frame hand-off (live/handoff.hpp) as pure logic:
// the skew bound, cameras drifting apart, one camera stalling, sequence gaps, timestamps going
// backwards once or for good (a clock reset); every frame offered comes back exactly once
// (paired or dropped).
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "live/handoff.hpp"
#include "live/pairing.hpp"

using namespace mocapi::fw;

namespace {

constexpr uint64_t kMs = 1'000'000;
constexpr uint64_t kPeriod = 33'333'333; // 30 fps

// Offers frames in the order given and checks the accounting: every offered token comes back
// once, as half of a pair or as a drop, or is still waiting at the end.
struct Harness {
	StereoPairer p{halfFramePeriodNs(30, 1)};
	std::vector<int> back; // times each token came back
	std::vector<std::pair<uint64_t, uint64_t>> pairs;
	int next = 0;
	PairResult offer(int view, uint64_t t, uint32_t seq, uint64_t arrivalNs = 0)
	{
		back.push_back(0);
		const PairResult r = p.offer(view, {t, seq, next++, arrivalNs});
		for (int i = 0; i < r.dropped; ++i)
			++back[size_t(r.drop[i].token)];
		if (r.paired) {
			++back[size_t(r.left.token)];
			++back[size_t(r.right.token)];
			pairs.push_back({r.left.tNs, r.right.tNs});
		}
		return r;
	}
	void checkEachOnce()
	{
		PairFrame f;
		int v = 0;
		while (p.takeWaiting(&f, &v))
			++back[size_t(f.token)];
		for (size_t i = 0; i < back.size(); ++i)
			EXPECT_EQ(back[i], 1) << "token " << i;
	}
};

} // namespace

TEST(Pairing, DefaultBoundIsHalfAFramePeriod)
{
	EXPECT_EQ(halfFramePeriodNs(30, 1), 16'666'666u);
	EXPECT_EQ(halfFramePeriodNs(60, 1), 8'333'333u);
	EXPECT_EQ(halfFramePeriodNs(30000, 1001), 16'683'333u);
	EXPECT_EQ(halfFramePeriodNs(0, 1), 0u);
}

TEST(Pairing, SynchronousCamerasPairEveryFrame)
{
	Harness h;
	for (uint32_t k = 0; k < 100; ++k) {
		// Alternating arrival order and a few ms of skew either way.
		const uint64_t t = 1000 * kMs + k * kPeriod;
		const uint64_t skew = (k % 7) * kMs;
		if (k % 2) {
			EXPECT_FALSE(h.offer(0, t, k).paired);
			EXPECT_TRUE(h.offer(1, t + skew, k).paired);
		} else {
			EXPECT_FALSE(h.offer(1, t - skew, k).paired);
			EXPECT_TRUE(h.offer(0, t, k).paired);
		}
	}
	EXPECT_EQ(h.p.stats().pairs, 100u);
	EXPECT_EQ(h.p.stats().skewMaxNs, 6 * kMs);
	for (int v = 0; v < 2; ++v)
		for (int c = 0; c < kPairDropCauses; ++c)
			EXPECT_EQ(h.p.stats().dropped[v][c], 0u);
	h.checkEachOnce();
}

TEST(Pairing, SkewBoundIsInclusiveAndOneNanosecondMoreIsNoPair)
{
	Harness h;
	const uint64_t bound = h.p.maxSkewNs();
	EXPECT_FALSE(h.offer(0, 100 * kMs, 0).paired);
	EXPECT_TRUE(h.offer(1, 100 * kMs + bound, 0).paired);
	EXPECT_FALSE(h.offer(0, 200 * kMs, 1).paired);
	const PairResult r = h.offer(1, 200 * kMs + bound + 1, 1);
	EXPECT_FALSE(r.paired);
	// The left frame is too old for this right frame and anything after it: dropped; the
	// right one waits.
	ASSERT_EQ(r.dropped, 1);
	EXPECT_EQ(r.dropView[0], 0);
	EXPECT_EQ(r.dropCause[0], PairDrop::kNoPartner);
	EXPECT_TRUE(h.p.waiting(1));
	// A right frame far ahead of the waiting left one replaces it; a left frame arriving
	// later but still much older than that right frame is dropped itself.
	(void)h.offer(0, 400 * kMs, 2);
	(void)h.offer(1, 600 * kMs, 2);
	const PairResult old = h.offer(0, 500 * kMs, 3);
	ASSERT_EQ(old.dropped, 1);
	EXPECT_EQ(old.dropView[0], 0);
	EXPECT_EQ(old.drop[0].tNs, 500 * kMs);
	EXPECT_TRUE(h.p.waiting(1));
	EXPECT_EQ(h.p.stats().dropped[0][int(PairDrop::kNoPartner)], 3u);
	h.checkEachOnce();
}

TEST(Pairing, DriftingCamerasPairWhileWithinTheBoundThenSlipByOneFrame)
{
	// The right camera runs 0.5 % slow: its offset grows by ~0.17 ms a frame; after ~100
	// frames it passes the half-period bound and the pairs re-form one frame later.
	Harness h;
	const uint64_t rightPeriod = kPeriod + kPeriod / 200;
	// Both streams merged in capture-time order, as the main loop receives them.
	uint32_t k[2] = {0, 0};
	while (k[0] < 400 || k[1] < 400) {
		const uint64_t tl = 1000 * kMs + k[0] * kPeriod,
			       tr = 1000 * kMs + k[1] * rightPeriod;
		const int v = k[1] >= 400 || (k[0] < 400 && tl <= tr) ? 0 : 1;
		(void)h.offer(v, v ? tr : tl, k[v]);
		++k[v];
	}
	const PairStats &s = h.p.stats();
	for (const auto &pr : h.pairs) {
		const uint64_t d =
		    pr.first > pr.second ? pr.first - pr.second : pr.second - pr.first;
		EXPECT_LE(d, h.p.maxSkewNs());
	}
	EXPECT_LE(s.skewMaxNs, h.p.maxSkewNs());
	// 400 left and 400 right frames; the right camera delivered 2 frames fewer in time
	// terms, so nearly all pair and a few drop (each slip costs one frame of one camera).
	EXPECT_GE(s.pairs, 395u);
	const uint64_t drops =
	    s.dropped[0][0] + s.dropped[1][0] + s.dropped[0][1] + s.dropped[1][1];
	EXPECT_EQ(s.pairs * 2 + drops + (h.p.waiting(0) || h.p.waiting(1) ? 1 : 0), 800u);
	EXPECT_GE(drops, 1u);
	h.checkEachOnce();
}

TEST(Pairing, OneCameraStallsThenRecovers)
{
	Harness h;
	uint32_t seq = 0;
	for (uint32_t k = 0; k < 10; ++k, ++seq) {
		(void)h.offer(0, 1000 * kMs + k * kPeriod, seq);
		EXPECT_TRUE(h.offer(1, 1000 * kMs + k * kPeriod + kMs, seq).paired);
	}
	// Right stalls for 30 frames: each left frame replaces the waiting one; only one waits.
	for (uint32_t k = 10; k < 40; ++k) {
		const PairResult r = h.offer(0, 1000 * kMs + k * kPeriod, k);
		EXPECT_FALSE(r.paired);
		EXPECT_EQ(r.dropped, k == 10 ? 0 : 1);
		EXPECT_TRUE(h.p.waiting(0));
		EXPECT_FALSE(h.p.waiting(1));
	}
	EXPECT_EQ(h.p.stats().dropped[0][int(PairDrop::kSuperseded)], 29u);
	// Right resumes (its sequence jumped by 30: frames the camera lost).
	for (uint32_t k = 40; k < 50; ++k) {
		(void)h.offer(0, 1000 * kMs + k * kPeriod, k);
		EXPECT_TRUE(h.offer(1, 1000 * kMs + k * kPeriod + 2 * kMs, k).paired) << k;
	}
	EXPECT_EQ(h.p.stats().pairs, 20u);
	EXPECT_EQ(h.p.stats().lost[1], 30u);
	EXPECT_EQ(h.p.stats().lost[0], 0u);
	h.checkEachOnce();
}

TEST(Pairing, SequenceGapsAreCountedPerCameraAndWrapIsNoGap)
{
	Harness h;
	const uint32_t seqs[] = {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u, 5u, 6u, 100u};
	uint64_t t = 1000 * kMs;
	for (uint32_t s : seqs) {
		(void)h.offer(0, t, s);
		(void)h.offer(1, t, 7);
		t += kPeriod;
	}
	EXPECT_EQ(h.p.stats().lost[0], 3u + 93u);
	// The right camera's counter stood still: no loss, and the frames still paired.
	EXPECT_EQ(h.p.stats().lost[1], 0u);
	EXPECT_EQ(h.p.stats().pairs, 7u);
	h.checkEachOnce();
}

TEST(Pairing, TimeGoingBackwardsIsDropped)
{
	Harness h;
	(void)h.offer(0, 100 * kMs, 0);
	EXPECT_TRUE(h.offer(1, 100 * kMs, 0).paired);
	const PairResult r = h.offer(0, 100 * kMs, 1);
	ASSERT_EQ(r.dropped, 1);
	EXPECT_EQ(r.dropCause[0], PairDrop::kBackwards);
	EXPECT_EQ(h.p.stats().dropped[0][int(PairDrop::kBackwards)], 1u);
	(void)h.offer(0, 133 * kMs, 2);
	EXPECT_TRUE(h.offer(1, 134 * kMs, 1).paired);
	h.checkEachOnce();
}

TEST(Pairing, AClockResetCostsTwoFramesThenTheCameraCountsFromItsNewTimes)
{
	// Both at 30 fps in step; from frame 5 on the left camera's clock is 200 ms back and stays
	// there; from frame 12 on it is right again.
	Harness h;
	uint32_t seq = 0;
	auto both = [&](int k, int64_t leftShiftMs) {
		(void)h.offer(0, uint64_t(int64_t(1000 * kMs + k * kPeriod) + leftShiftMs * int64_t(kMs)),
			      seq);
		(void)h.offer(1, 1000 * kMs + k * kPeriod, seq);
		++seq;
	};
	for (int k = 0; k < 5; ++k)
		both(k, 0);
	EXPECT_EQ(h.pairs.size(), 5u);
	for (int k = 5; k < 12; ++k)
		both(k, -200);
	// Frames 5 and 6 not after frame 4: dropped; frame 7 restarts the left history; from then
	// on the left frames are taken, but 200 ms before the waiting right frame: no partner.
	EXPECT_EQ(h.p.stats().dropped[0][int(PairDrop::kBackwards)], 2u);
	EXPECT_EQ(h.p.stats().clockResets[0], 1u);
	EXPECT_EQ(h.p.stats().clockResets[1], 0u);
	EXPECT_EQ(h.p.stats().dropped[0][int(PairDrop::kNoPartner)], 5u);
	EXPECT_EQ(h.pairs.size(), 5u);
	// The clock right again (a jump forward): the next frames pair, nothing dropped as time
	// backwards.
	for (int k = 12; k < 16; ++k)
		both(k, 0);
	EXPECT_EQ(h.pairs.size(), 9u);
	EXPECT_EQ(h.p.stats().dropped[0][int(PairDrop::kBackwards)], 2u);
	h.checkEachOnce();
}

TEST(Pairing, AClockResetThatStaysBackPairsAgainByArrival)
{
	// Both at 30 fps, arriving 3..9 ms after capture (scheduling delay); the right camera's
	// clock is 1.2 s back from frame 5 on for good. Without resyncByArrival no pair forms;
	// after it, every frame pairs, with the offset on the right camera.
	Harness h;
	uint32_t seq = 0;
	uint64_t jitter = 7;
	auto both = [&](int k, int64_t rightShiftMs) {
		const uint64_t t = 1000 * kMs + uint64_t(k) * kPeriod;
		jitter = (jitter * 5 + 3) % 7;
		(void)h.offer(0, t, seq, t + (3 + jitter) * kMs);
		(void)h.offer(1, uint64_t(int64_t(t) + rightShiftMs * int64_t(kMs)), seq,
			      t + (3 + (jitter + 3) % 7) * kMs);
		++seq;
	};
	for (int k = 0; k < 5; ++k)
		both(k, 0);
	EXPECT_EQ(h.pairs.size(), 5u);
	for (int k = 5; k < 20; ++k)
		both(k, -1200);
	EXPECT_EQ(h.p.stats().clockResets[1], 1u);
	EXPECT_EQ(h.pairs.size(), 5u);
	EXPECT_EQ(h.p.offsetNs(0), 0);
	EXPECT_EQ(h.p.offsetNs(1), 0) << "nothing changes by itself";
	int view = -1;
	int64_t off = 0;
	ASSERT_TRUE(h.p.resyncByArrival(&view, &off));
	EXPECT_EQ(view, 1);
	// 1.2 s, less the difference of the two cameras' least delays (within 6 ms).
	EXPECT_NEAR(double(off), 1200.0 * double(kMs), 6.0 * double(kMs));
	EXPECT_EQ(h.p.offsetNs(1), off);
	EXPECT_EQ(h.p.stats().resyncs[1], 1u);
	const size_t before = h.pairs.size();
	for (int k = 20; k < 30; ++k)
		both(k, -1200);
	EXPECT_EQ(h.pairs.size(), before + 10u) << "every frame pairs again";
	for (size_t i = before; i < h.pairs.size(); ++i) {
		const uint64_t a = h.pairs[i].first, b = h.pairs[i].second;
		EXPECT_LE(a > b ? a - b : b - a, h.p.maxSkewNs());
	}
	EXPECT_LE(h.p.lastTimeNs(0) > h.p.lastTimeNs(1) ? h.p.lastTimeNs(0) - h.p.lastTimeNs(1)
							: h.p.lastTimeNs(1) - h.p.lastTimeNs(0),
		  h.p.maxSkewNs());
	// A second resync with the clocks in step changes (almost) nothing.
	ASSERT_TRUE(h.p.resyncByArrival(&view, &off));
	EXPECT_NEAR(double(h.p.offsetNs(0) + h.p.offsetNs(1)), 1200.0 * double(kMs),
		    6.0 * double(kMs));
	h.checkEachOnce();
}

TEST(Pairing, NoResyncWithoutArrivalTimes)
{
	Harness h;
	(void)h.offer(0, 1000 * kMs, 0);
	(void)h.offer(1, 500 * kMs, 0);
	int view = -1;
	int64_t off = 0;
	EXPECT_FALSE(h.p.resyncByArrival(&view, &off));
	EXPECT_EQ(h.p.offsetNs(0), 0);
	EXPECT_EQ(h.p.offsetNs(1), 0);
	h.checkEachOnce();
}

TEST(Pairing, AtMostOneFrameEverWaits)
{
	// Random arrival of two cameras at unrelated rates: the invariant holds throughout.
	Harness h;
	uint64_t seed = 12345;
	uint64_t t[2] = {1000 * kMs, 1000 * kMs};
	for (uint32_t k = 0; k < 2000; ++k) {
		seed = seed * 6364136223846793005ull + 1442695040888963407ull;
		const int v = int((seed >> 33) & 1);
		t[v] += 5 * kMs + (seed >> 40) % (40 * kMs);
		(void)h.offer(v, t[v], k);
		EXPECT_FALSE(h.p.waiting(0) && h.p.waiting(1));
	}
	h.checkEachOnce();
}

TEST(Handoff, NewestWinsAndTheDisplacedFrameComesBack)
{
	FrameHandoff<int> h;
	int out = 0, d = 0;
	EXPECT_FALSE(h.take(&out));
	EXPECT_FALSE(h.publish(1, &d));
	EXPECT_TRUE(h.publish(2, &d));
	EXPECT_EQ(d, 1);
	EXPECT_TRUE(h.publish(3, &d));
	EXPECT_EQ(d, 2);
	EXPECT_TRUE(h.take(&out));
	EXPECT_EQ(out, 3);
	EXPECT_FALSE(h.take(&out));
	EXPECT_FALSE(h.publish(4, &d));
	EXPECT_TRUE(h.take(&out));
	EXPECT_EQ(out, 4);
	// The return ring: in order, bounded.
	for (int i = 0; i < 16; ++i)
		EXPECT_TRUE(h.giveBack(100 + i));
	EXPECT_FALSE(h.giveBack(999));
	for (int i = 0; i < 16; ++i) {
		ASSERT_TRUE(h.takeReturned(&out));
		EXPECT_EQ(out, 100 + i);
	}
	EXPECT_FALSE(h.takeReturned(&out));
}

TEST(Handoff, TwoThreadsLoseNothingInLosslessModeAndEveryFrameComesBackOnce)
{
	FrameHandoff<int> h;
	constexpr int kFrames = 5000;
	std::vector<int> seen;
	seen.reserve(kFrames);
	std::vector<int> returned(kFrames, 0);
	std::thread producer([&] {
		int d = 0, r = 0;
		for (int i = 0; i < kFrames; ++i) {
			while (h.takeReturned(&r))
				++returned[size_t(r)];
			ASSERT_TRUE(h.waitTaken());
			ASSERT_FALSE(h.publish(i, &d)) << "lossless: nothing displaced";
		}
	});
	int f = 0;
	while (seen.size() < size_t(kFrames)) {
		if (h.take(&f)) {
			seen.push_back(f);
			while (!h.giveBack(f))
				std::this_thread::yield();
		}
	}
	producer.join();
	int r = 0;
	while (h.takeReturned(&r))
		++returned[size_t(r)];
	for (int i = 0; i < kFrames; ++i) {
		ASSERT_EQ(seen[size_t(i)], i);
		EXPECT_EQ(returned[size_t(i)], 1) << i;
	}
}
