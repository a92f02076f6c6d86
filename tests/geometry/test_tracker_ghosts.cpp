// Tracker: pairings that are not a marker (a ghost far from a lost shoulder, outside the
// working volume) and identities resting on nothing firm (a fast hand's prediction, hands
// taken up while both were lost). Against the synthetic actor of tracker_sim.hpp.
#include <gtest/gtest.h>

#include "tracker_sim.hpp" // with the tracker, the rig (sim_rig.hpp) and report()

// In the harness's namespace: its names, the rig's (mocapi::test) and dsp:: unqualified.
namespace mocapi::test::tracker_sim {
namespace {

TEST(Tracker, LostShoulderIgnoresAGhostFarFromItsLastPosition)
{
	// Both shoulders hidden longer than the prediction lasts (the tracks are lost), then a
	// shoulder-coloured ball appears on the left shoulder's left-view ray, ~1 m farther away:
	// both views agree on it (zero ray gap, the right size at its depth, in the volume, on the
	// left side of the midline), so only the shoulder's last firm position can reject it.
	// (The failure mode of take "dance" frame 180: a partly hidden shoulder's blob paired into
	// a far ghost and reported as measured 1062 mm off.)
	Harness h(rawConfig());
	Actor actor(141, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	ASSERT_EQ(h.step(p).markers[0].status, TrackStatus::kMeasured);
	const V3 S = p.m[0];
	const V3 ghost = S + 0.55 * (S - h.rig.cam[0].C);
	bool hide[6] = {false, true, true, false, true, true};
	for (int i = 0; i < 10; ++i) // 400 ms > predictUs
		EXPECT_NE(h.step(p, hide, hide).markers[0].status, TrackStatus::kMeasured) << i;
	Pose g = p;
	g.m[0] = ghost;
	bool onlyGhost[6] = {true, false, false, false, true, true}; // no left arm chain to help
	int ghostPairs = 0;
	for (int i = 0; i < 5; ++i) {
		const dsp::PoseFrame f = h.step(g, onlyGhost, onlyGhost);
		ghostPairs += h.tr.debug().pair[0][0][0] == dsp::PairVerdict::kOk;
		if (f.markers[0].status != TrackStatus::kMissing &&
		    f.markers[0].status != TrackStatus::kPredicted) {
			EXPECT_LT(norm(fromQ(f.markers[0].posMmQ16) - S), 100.0) << i;
		}
	}
	EXPECT_EQ(ghostPairs, 5); // the ghost really passes every pairing gate
	// The real shoulder comes back where it was: re-acquired at once.
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.markers[0].status, TrackStatus::kMeasured);
	EXPECT_LT(norm(fromQ(f.markers[0].posMmQ16) - S), 3.0);
	// Without the re-acquisition gate and the reach around the shoulder homes the ghost is
	// taken (the test really tests the gates).
	dsp::TrackerConfig open = rawConfig();
	open.reacqMmPerS[0] = 0;
	open.shoulderRoamMmQ16 = 0;
	Harness h2(open);
	p = warmUp(h2, actor, 60);
	(void)h2.step(p);
	for (int i = 0; i < 10; ++i)
		(void)h2.step(p, hide, hide);
	const dsp::PoseFrame f2 = h2.step(g, onlyGhost, onlyGhost);
	EXPECT_EQ(f2.markers[0].status, TrackStatus::kMeasured);
	EXPECT_GT(norm(fromQ(f2.markers[0].posMmQ16) - S), 500.0);
	// Even then it is not reported ok: the ghost is beyond the reach of the right arm's
	// elbow and hand (shoulder width plus the bones on the way), and takes the miss in M_err.
	const double reachMiss = norm(ghost - p.m[4]) - (360 + actor.upper[1]) * 1.25 - 10;
	ASSERT_GT(reachMiss, 100.0);
	EXPECT_GT(f2.markers[0].errMmQ16 / kQ16, reachMiss);
	EXPECT_FALSE(dsp::seenThisFrame(f2.markers[0]));
	EXPECT_TRUE(dsp::seenThisFrame(f2.markers[5]));
}

TEST(Tracker, PairingsOutsideTheWorkingVolumeAreRejected)
{
	dsp::TrackerConfig cfg = rawConfig();
	cfg.volumeMaxMmQ16.y = 400 << 16; // cuts off the shoulders (y ~ 450)
	Harness h(cfg);
	Actor actor(131, 0.3, false);
	const Pose p = actor.at(0);
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.markers[0].status, TrackStatus::kMissing);
	EXPECT_EQ(f.markers[3].status, TrackStatus::kMissing);
	int volume = 0;
	for (int i = 0; i < 2; ++i)
		for (int j = 0; j < 2; ++j)
			volume += h.tr.debug().pair[0][i][j] == dsp::PairVerdict::kVolume;
	EXPECT_GE(volume, 2); // at least the two true shoulder pairings
	int kept = 0;
	for (int m : {1, 2, 4, 5}) { // the rest is still found, on the right arm
		if (p.m[m].y > 380)
			continue; // (also outside, or too close to the cut)
		++kept;
		ASSERT_NE(f.markers[m].status, TrackStatus::kMissing) << m;
		EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 3.0) << m;
	}
	EXPECT_GE(kept, 2);
}

// A fast hand that goes out of sight: its prediction names it only while its uncertainty
// (20 mm + speed x time since its last own depth, the M_err of a predicted marker) stays
// within the 200 mm prediction gate; beyond, the track is lost (missing, not predicted), so
// a drifted prediction cannot hold it off a ball while its twin takes the wrong one.
TEST(Tracker, FastHandPredictionIsDroppedOnceAsUncertainAsItsGate)
{
	Harness h(rawConfig());
	Actor actor(151, 0.3, false);
	Pose p = warmUp(h, actor, 40);
	const double omega =
	    12.0; // rad/s: the right forearm turns about the vertical through its elbow
	const V3 el = p.m[4];
	const V3 fore = p.m[5] - el;
	auto sweep = [&](int i) {
		Pose q = p;
		const double a = omega * 0.04 * (i + 1);
		q.m[5] = el + V3{fore.x * std::cos(a) + fore.z * std::sin(a), fore.y,
				 -fore.x * std::sin(a) + fore.z * std::cos(a)};
		return q;
	};
	const double hSpeed = omega * std::hypot(fore.x, fore.z); // mm/s of the true hand
	std::printf("[fast hand] true speed %.0f mm/s\n", hSpeed);
	V3 last, prev;
	for (int i = 0; i < 6; ++i) {
		const dsp::PoseFrame f = h.step(sweep(i));
		ASSERT_EQ(f.markers[5].status, TrackStatus::kMeasured) << i;
		prev = last;
		last = fromQ(f.markers[5].posMmQ16);
	}
	const double speed = norm(last - prev) / 0.04; // mm/s, the track's last velocity sample
	EXPECT_GT(speed, 0.8 * hSpeed); // the chord of the arc, a little shorter than the arc
	EXPECT_LT(speed, 1.05 * hSpeed);
	bool pres[6] = {true, true, true, true, true, false};
	const dsp::PoseFrame f1 = h.step(sweep(6), pres, pres); // 40 ms unseen
	EXPECT_EQ(f1.markers[5].status, TrackStatus::kPredicted);
	// Its M_err is 20 mm + the track's speed (a running mean of the chords) x 40 ms.
	const double err1 = f1.markers[5].errMmQ16 / kQ16;
	EXPECT_GT(err1, 20 + 0.7 * speed * 0.04);
	EXPECT_LT(err1, 20 + 1.05 * speed * 0.04);
	ASSERT_LT(err1, 200.0);
	ASSERT_GT(20 + 2 * (err1 - 20), 220.0); // at 80 ms the same speed reaches past the gate
	const dsp::PoseFrame f2 = h.step(sweep(7), pres, pres); // 80 ms unseen
	EXPECT_EQ(f2.markers[5].status, TrackStatus::kMissing);
	EXPECT_EQ(f2.markers[2].status, TrackStatus::kMeasured);
	// A slow hand keeps its prediction the whole predictUs (PredictedThenMissingAfterTimeout).
}

// Both hands out of sight with their elbows until their tracks are lost, then the hands come
// back alone: each is named by its last firm position only, which after a fast crossing is
// as likely the twin's ball. Such a hand is reported with its twin's distance in M_err (not
// ok) until its chain confirms it: its elbow measured and the learned forearm in tolerance;
// its twin, measured elsewhere and confirmed, confirms it in turn.
TEST(Tracker, HandsTakenUpWhileBothWereLostAreNotTrustedUntilTheirChainConfirms)
{
	Harness h(rawConfig());
	Actor actor(161, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneLFore));
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneRFore));
	bool hidden[6] = {true, false, false, true, false, false};
	for (int i = 0; i < 6; ++i) // 240 ms > predictUs
		(void)h.step(p, hidden, hidden);
	bool handsOnly[6] = {true, false, true, true, false, true};
	for (int i = 0; i < 3; ++i) {
		const dsp::PoseFrame f = h.step(p, handsOnly, handsOnly);
		for (int m : {2, 5}) {
			ASSERT_EQ(f.markers[m].status, TrackStatus::kMeasured) << i << " " << m;
			EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 5.0)
			    << i << " " << m;
			const double twinDist = norm(p.m[m] - p.m[(m + 3) % 6]);
			EXPECT_GT(f.markers[m].errMmQ16 / kQ16, twinDist) << i << " " << m;
			EXPECT_FALSE(dsp::seenThisFrame(f.markers[m])) << i << " " << m;
		}
	}
	// The left elbow comes back: its hand is confirmed by the forearm, the right hand by its
	// confirmed twin.
	bool leftElbow[6] = {true, true, true, true, false, true};
	const dsp::PoseFrame f = h.step(p, leftElbow, leftElbow);
	for (int m : {1, 2, 5}) {
		EXPECT_TRUE(dsp::seenThisFrame(f.markers[m])) << m;
		EXPECT_LT(f.markers[m].errMmQ16 / kQ16, 40.0) << m;
	}
	// Without the elbows and without a lost twin (only one hand lost) a hand is trusted at
	// once.
	Harness h2(rawConfig());
	p = warmUp(h2, actor, 60);
	bool rightHandHidden[6] = {true, true, true, true, true, false};
	for (int i = 0; i < 6; ++i)
		(void)h2.step(p, rightHandHidden, rightHandHidden);
	const dsp::PoseFrame g = h2.step(p);
	EXPECT_EQ(g.markers[5].status, TrackStatus::kMeasured);
	EXPECT_TRUE(dsp::seenThisFrame(g.markers[5]));
}

// A hand whose weak identity is not yet confirmed keeps the doubt through a frame in which it
// is only predicted; a hand taken up while its twin holds its own ball weakly is weak too (the
// twin's prediction cannot vouch for it). Single views cannot confirm a hand by its chain:
// a single view sits on its elbow's forearm sphere whichever ball it holds.
TEST(Tracker, WeakHandIdentitySurvivesAPredictedFrameAndSpreadsToATwinTakenUpAfter)
{
	Harness h(rawConfig());
	Actor actor(161, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	bool hidden[6] = {true, false, false, true, false, false};
	for (int i = 0; i < 6; ++i) // 240 ms > predictUs: both arms' limb tracks are lost
		(void)h.step(p, hidden, hidden);
	bool handsOnly[6] = {true, false, true, true, false, true};
	(void)h.step(p, handsOnly, handsOnly); // both hands taken up weak
	bool leftHandOnly[6] = {true, false, true, true, false, false};
	const dsp::PoseFrame f1 = h.step(p, leftHandOnly, leftHandOnly); // the right hand predicted
	EXPECT_EQ(f1.markers[5].status, TrackStatus::kPredicted);
	EXPECT_FALSE(dsp::seenThisFrame(f1.markers[2]));
	const dsp::PoseFrame f2 = h.step(p, handsOnly, handsOnly);
	for (int m : {2, 5}) {
		ASSERT_EQ(f2.markers[m].status, TrackStatus::kMeasured) << m;
		EXPECT_GT(f2.markers[m].errMmQ16 / kQ16, norm(p.m[m] - p.m[(m + 3) % 6])) << m;
		EXPECT_FALSE(dsp::seenThisFrame(f2.markers[m])) << m;
	}
	// The right hand out of sight until its track is lost, then back: its twin, predicted
	// all along but weak, does not vouch for it.
	for (int i = 0; i < 6; ++i)
		(void)h.step(p, leftHandOnly, leftHandOnly);
	const dsp::PoseFrame f3 = h.step(p, handsOnly, handsOnly);
	ASSERT_EQ(f3.markers[5].status, TrackStatus::kMeasured);
	EXPECT_FALSE(dsp::seenThisFrame(f3.markers[5]));
}

// A measurement farther from its marker's fresh prediction than both error bounds allow is
// not trusted in that frame: the track was firm, so the measurement is the doubtful one (the
// twin's glove, a sliver of the backdrop, a wrong depth). M_err adds the excess.
TEST(Tracker, MeasurementFarFromAFirmPredictionIsNotTrusted)
{
	Harness h(rawConfig());
	Actor actor(171, 0.05, false); // nearly still: the prediction's own error stays near 20 mm
	Pose p = warmUp(h, actor, 40);
	const dsp::PoseFrame f0 = h.step(p);
	ASSERT_TRUE(dsp::seenThisFrame(f0.markers[5]));
	// The right forearm turned by 0.6 rad about the vertical through the elbow within one
	// frame: the bone keeps its length, the hand jumps by about 0.6 x 262 mm.
	Pose q = p;
	const V3 el = p.m[4];
	const V3 fore = p.m[5] - el;
	const double a = 0.6;
	q.m[5] = el + V3{fore.x * std::cos(a) + fore.z * std::sin(a), fore.y,
			 -fore.x * std::sin(a) + fore.z * std::cos(a)};
	const double jump = norm(q.m[5] - p.m[5]);
	ASSERT_GT(jump, 120.0);
	const dsp::PoseFrame f1 = h.step(q);
	ASSERT_EQ(f1.markers[5].status, TrackStatus::kMeasured);
	EXPECT_FALSE(dsp::seenThisFrame(f1.markers[5]));
	EXPECT_GT(f1.markers[5].errMmQ16 / kQ16, jump / 2 - 20);
	EXPECT_TRUE(
	    dsp::seenThisFrame(f1.markers[2])); // the other hand, where its track expects it
}

// Hands crossing: a ball that lies within the twin's prediction error of the twin's
// prediction is explained by either track, so the hand that takes it is weak even though it
// had a prediction of its own. Both hands close in at 1.5 m/s with the elbows out of sight
// (no chain to confirm either), then both are hidden for a frame (each prediction's error
// 20 mm + 1.5 m/s x 80 ms = 140 mm) and one glove shows between the two predictions: the
// hand that takes it is not reported ok = 1.
TEST(Tracker, HandTakingABallInsideItsTwinsPredictionIsWeak)
{
	Harness h(rawConfig());
	Actor actor(181, 0.05, false);
	Pose p = warmUp(h, actor, 60);
	const double y = (p.m[2].y + p.m[5].y) / 2, z = (p.m[2].z + p.m[5].z) / 2;
	const auto at = [&](double xl, double xr) {
		Pose q = p;
		q.m[2] = V3{xl, y, z};
		q.m[5] = V3{xr, y, z};
		return q;
	};
	const bool noElbows[6] = {true, false, true, true, false, true};
	for (int i = 0; i < 8; ++i) // hands held apart until their tracks are still
		(void)h.step(at(400, -400), noElbows, noElbows);
	const double step = 1500.0 * 0.04; // mm per 40 ms frame
	double xl = 400, xr = -400;
	for (int i = 0; i < 5; ++i) {
		xl -= step;
		xr += step;
		const dsp::PoseFrame f = h.step(at(xl, xr), noElbows, noElbows);
		ASSERT_TRUE(dsp::seenThisFrame(f.markers[2])) << i;
		ASSERT_TRUE(dsp::seenThisFrame(f.markers[5])) << i;
	}
	const bool shouldersOnly[6] = {true, false, false, true, false, false};
	(void)h.step(at(xl - step, xr + step), shouldersOnly, shouldersOnly);
	// Both predictions near the middle, each with an error over 100 mm; one glove at -20 mm.
	const double x = -20;
	const bool rightHandOnly[6] = {true, false, false, true, false, true};
	const dsp::PoseFrame f = h.step(at(xl, x), rightHandOnly, rightHandOnly);
	// Whichever hand takes the glove, nothing tells it from its twin: not ok = 1.
	int taken = 0;
	for (int m : {2, 5}) {
		if (f.markers[m].status != TrackStatus::kMeasured)
			continue;
		++taken;
		EXPECT_NEAR(fromQ(f.markers[m].posMmQ16).x, x, 15.0) << m;
		EXPECT_FALSE(dsp::seenThisFrame(f.markers[m])) << m;
	}
	EXPECT_EQ(taken, 1);
}

} // namespace
} // namespace mocapi::test::tracker_sim
