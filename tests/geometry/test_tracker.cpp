// Tracker: stereo pairing and left/right identity over long random sequences, filtering,
// identity at start and across the midline, ambiguous epipolar pairs; reset and the memory
// contract. Against the synthetic actor of tracker_sim.hpp.
#include <gtest/gtest.h>

#include <cstring>

#include "tracker_sim.hpp" // with the tracker, the rig (sim_rig.hpp) and report()

// In the harness's namespace: its names, the rig's (mocapi::test) and dsp:: unqualified.
namespace mocapi::test::tracker_sim {
namespace {

TEST(Tracker, LongRandomSequenceKeepsPairingAndIdentity)
{
	Stats all;
	for (uint32_t seed : {11u, 12u, 13u}) {
		Harness h(rawConfig());
		Actor actor(seed);
		Stats st;
		for (int i = 0; i < 1500; ++i) {
			const Pose p = actor.at(i * 0.04);
			const dsp::PoseFrame f = h.step(p);
			if (i >= 5) {
				st.add(f, p);
				all.add(f, p);
			}
		}
		st.print(("seed " + std::to_string(seed)).c_str());
		EXPECT_EQ(st.swaps, 0) << "seed " << seed;
		EXPECT_TRUE(h.tr.debug().bonesLearned);
	}
	all.print("all seeds");
	EXPECT_EQ(all.swaps, 0);
	const int total = all.frames * 6;
	EXPECT_GT(all.counts[3], total * 85 / 100); // measured in most frames (occlusions happen)
	EXPECT_LT(all.counts[0] + all.counts[1], total * 3 / 100); // rarely unexplained
	EXPECT_LT(Stats::mean(all.err[3]), 2.0);
	EXPECT_LT(Stats::pct(all.err[3], 0.99), 8.0);
	EXPECT_LT(Stats::pct(all.err[2], 0.5), 10.0);
	EXPECT_LT(Stats::pct(all.err[2], 0.95), 25.0);
	// Plausible pose (every marker measured or single-view within 20 mm); the paper: 75 %.
	EXPECT_GT(all.plausible, all.frames * 98 / 100);
}

TEST(Tracker, FilteredSequenceStaysCloseAndSmooth)
{
	Harness h(dsp::TrackerConfig{});
	Actor actor(21, 0.5);
	Stats st;
	for (int i = 0; i < 750; ++i) {
		const Pose p = actor.at(i * 0.04);
		const dsp::PoseFrame f = h.step(p);
		if (i >= 10)
			st.add(f, p);
	}
	st.print("one euro on");
	EXPECT_EQ(st.swaps, 0);
	EXPECT_LT(Stats::mean(st.err[3]), 6.0); // includes filter lag
}

TEST(Tracker, InitialIdentityFollowsLeftSign)
{
	for (int sign : {1, -1}) {
		dsp::TrackerConfig cfg = rawConfig();
		cfg.leftSign = int8_t(sign);
		Harness h(cfg);
		Actor actor(31);
		actor.side = sign;
		const Pose p = actor.at(0);
		const dsp::PoseFrame f = h.step(p);
		int measured = 0;
		for (int m = 0; m < 6; ++m) {
			// A marker occluded at the very first frame may stay missing (nothing to
			// recover it from yet); every estimate given must be the right marker.
			if (f.markers[m].status == TrackStatus::kMissing)
				continue;
			measured += f.markers[m].status == TrackStatus::kMeasured;
			// A partly hidden ball located by its rim (or as a fragment) is good to a
			// few mm, not a pixel.
			const double tol = h.tr.debug().partial[m] ? 8.0 : 3.0;
			EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), tol)
			    << "sign " << sign << " marker " << m;
		}
		EXPECT_GE(measured, 5);
		// The actor's left shoulder is on the configured side.
		EXPECT_GT(sign * f.markers[0].posMmQ16.x, 0);
	}
}

TEST(Tracker, AmbiguousEpipolarPairsResolvedByPrediction)
{
	// Parallel cameras at the hands' height: both hands on the same image row in both views,
	// so both pairings have a ~zero ray gap and plausible depths. The elbows are hidden
	// after the warm-up, so no kinematic chain helps: only the prediction can decide.
	// The ghost pairings sit at depths 15-25 % off, so the blob-size check would already
	// reject many of them; loosen it so that every pairing passes every gate.
	dsp::TrackerConfig cfg = rawConfig();
	cfg.occlusionRatioQ16 = 32768; // 0.5
	cfg.mergedRatioQ16 = 131072;   // 2.0
	cfg.ghostAreaRatioQ16 = 4 << 16;
	Harness h(cfg, true);
	Pose p;
	p.m[0] = {180, 450, 0};
	p.m[3] = {-180, 450, 0};
	p.m[1] = {260, 200, 150};
	p.m[4] = {-260, 200, 150};
	auto hands = [&](double t) {
		// Hands 100 mm apart in x at y = 300 (the cameras' height), moving together.
		const double cx = 60 * std::sin(t * 1.3), z = 250 + 80 * std::sin(t * 0.9);
		p.m[2] = {cx + 50, 300, z};
		p.m[5] = {cx - 50, 300, z + 20 * std::sin(t * 2.1)};
	};
	for (int i = 0; i < 40; ++i) { // warm-up: everything visible
		hands(i * 0.04);
		(void)h.step(p);
	}
	bool pres[6] = {true, false, true, true, false, true};
	int ambiguousFrames = 0;
	Stats st;
	for (int i = 40; i < 400; ++i) {
		hands(i * 0.04);
		const dsp::PoseFrame f = h.step(p, pres, pres);
		const auto &dbg = h.tr.debug();
		int ok = 0;
		for (int a = 0; a < 2; ++a)
			for (int b = 0; b < 2; ++b)
				ok += dbg.pair[2][a][b] == dsp::PairVerdict::kOk;
		ambiguousFrames += ok == 4;
		for (int m : {2, 5}) {
			ASSERT_EQ(f.markers[m].status, TrackStatus::kMeasured) << "frame " << i;
			const double e = norm(fromQ(f.markers[m].posMmQ16) - p.m[m]);
			EXPECT_LT(e, 3.0) << "frame " << i << " marker " << m;
		}
		st.add(f, p);
	}
	mocapi::test::report(
	    "[epipolar] frames with all four hand pairings passing every gate: %d / 360\n",
	    ambiguousFrames);
	EXPECT_GT(ambiguousFrames, 300); // the case really is ambiguous
	EXPECT_EQ(st.swaps, 0);
}

TEST(Tracker, HandsCrossingTheMidlineKeepIdentity)
{
	Harness h(rawConfig());
	Actor actor(41);
	const double d = M_PI / 180;
	auto pose = [&](double t) {
		// Elbows forward and a little inward; the forearms sweep across each other, the
		// left one higher and the right one lower so the hands pass above/below each other.
		Pose p;
		const double th = 55 * d * std::sin(t * 1.5) - 15 * d; // inward when negative
		for (int a = 0; a < 2; ++a) {
			const double s = a == 0 ? 1.0 : -1.0;
			p.m[dsp::markerOf(a, 0)] = {s * 180, 450, 0};
			p.m[dsp::markerOf(a, 1)] =
			    p.m[dsp::markerOf(a, 0)] +
			    actor.upper[a] * Actor::dirOf((a == 0 ? 75 : 55) * d, -10 * d, s);
			const double sweep =
			    th; // mirrored: both inward at once, so the hands pass each other
			p.m[dsp::markerOf(a, 2)] =
			    p.m[dsp::markerOf(a, 1)] +
			    actor.fore[a] * Actor::dirOf((a == 0 ? 100 : 85) * d, sweep, s);
		}
		return p;
	};
	Stats st;
	int crossedLeft = 0;
	for (int i = 0; i < 500; ++i) {
		const Pose p = pose(i * 0.04);
		const dsp::PoseFrame f = h.step(p);
		st.add(f, p);
		if (f.markers[2].status >= TrackStatus::kSingleView &&
		    f.markers[2].posMmQ16.x < -(100 << 16))
			++crossedLeft;
	}
	st.print("crossing");
	EXPECT_EQ(st.swaps, 0);
	EXPECT_GT(crossedLeft, 50); // the left hand really was tracked on the right side
	EXPECT_LT(Stats::mean(st.err[3]), 2.0);
}

TEST(Tracker, ResetForgetsEverything)
{
	Harness h(rawConfig());
	Actor actor(111);
	warmUp(h, actor, 60);
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneLFore));
	h.tr.reset();
	EXPECT_FALSE(h.tr.boneLearned(dsp::kBoneLFore));
	const Pose p = actor.at(100 * 0.04);
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.frame, 0u);
	for (int m = 0; m < 6; ++m)
		EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 3.0) << m;
}

TEST(Tracker, MemoryIsAsDocumented)
{
	const Rig rig = makeRig(false);
	dsp::TrackerConfig cfg;
	cfg.cameras[0] = rig.q[0];
	cfg.cameras[1] = rig.q[1];
	const size_t bytes = dsp::trackerBytes(cfg);
	mocapi::test::report("[size] trackerBytes = %zu, sizeof(Tracker) = %zu\n", bytes,
			     sizeof(dsp::Tracker));
	if (sizeof(void *) == 8) {
		EXPECT_EQ(bytes, 8976u); // tracker.hpp's sum on LP64
	}
	std::vector<uint8_t> mem(bytes + 1);
	dsp::Tracker tr;
	EXPECT_EQ(tr.init(cfg, mem.data(), bytes - 1).errors, dsp::kErrMemory);
	EXPECT_EQ(tr.init(cfg, nullptr, bytes).errors, dsp::kErrMemory);
	dsp::TrackerConfig noCamera = cfg;
	noCamera.cameras[1].width = 0;
	EXPECT_EQ(dsp::trackerBytes(noCamera), 0u);
	EXPECT_EQ(tr.init(noCamera, mem.data(), mem.size()).errors, dsp::kErrConfig);
	dsp::PoseFrame f;
	EXPECT_EQ(tr.update({}, {}, 0, &f).errors, dsp::kErrInput); // no successful init
	// Any alignment of the caller's memory, and the same result wherever it sits.
	Harness aligned(dsp::TrackerConfig{});
	ASSERT_TRUE(tr.init(cfg, mem.data() + 1, bytes).ok());
	const Actor actor(5);
	for (int k = 0; k < 20; ++k) {
		dsp::DetectResult l, r;
		aligned.observe(actor.at(k * 0.04), kAll, kAll, &l, &r);
		const dsp::PoseFrame a = aligned.stepDet(l, r);
		dsp::PoseFrame b;
		ASSERT_TRUE(tr.update(l, r, a.tUs, &b).clean());
		EXPECT_EQ(std::memcmp(&a.markers, &b.markers, sizeof a.markers), 0) << k;
	}
}

} // namespace
} // namespace mocapi::test::tracker_sim
