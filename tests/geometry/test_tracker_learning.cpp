// Tracker: what it learns of the actor and the segmentation (bone lengths, the area scale
// per colour, the shoulder width) and the joints it reports. Against the synthetic actor of
// tracker_sim.hpp.
#include <gtest/gtest.h>

#include "tracker_sim.hpp" // with the tracker, the rig (sim_rig.hpp) and report()

// In the harness's namespace: its names, the rig's (mocapi::test) and dsp:: unqualified.
namespace mocapi::test::tracker_sim {
namespace {

TEST(Tracker, BoneLengthsLearnedRobustly)
{
	dsp::TrackerConfig cfg = rawConfig();
	Harness h(cfg);
	Actor actor(91, 0.7);
	std::mt19937 rng(5);
	std::normal_distribution<double> noise(0, 0.15);
	for (int i = 0; i < 200; ++i) {
		if (i == 0) {
			EXPECT_FALSE(h.tr.boneLearned(dsp::kBoneLUpper));
		}
		const Pose p = actor.at(i * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		for (auto *d : {&l, &r})
			for (int c = 0; c < 3; ++c)
				for (int k = 0; k < d->cls[c].count; ++k) {
					d->cls[c].blob[k].cxQ16 +=
					    int32_t(std::lround(noise(rng) * kQ16));
					d->cls[c].blob[k].cyQ16 +=
					    int32_t(std::lround(noise(rng) * kQ16));
				}
		// Every 7th frame during learning, the left elbow is off by 2 px in the left view
		// (a wrong but gated-in measurement): the median must shrug it off.
		if (i % 7 == 3 && i < 60) {
			const int k = blobNear(h.rig.cam[0], l.cls[1], p.m[1]);
			l.cls[1].blob[k].cyQ16 += 2 << 16;
		}
		(void)h.stepDet(l, r);
	}
	const double truth[5] = {actor.upper[0], actor.fore[0], actor.upper[1], actor.fore[1], 360};
	for (int b = 0; b < dsp::kNumBones; ++b) {
		ASSERT_TRUE(h.tr.boneLearned(b));
		const double len = h.tr.boneLengthMmQ16(b) / kQ16;
		mocapi::test::report("[bones] bone %d learned %.2f mm truth %.2f mm\n", b, len,
				     truth[b]);
		if (b == dsp::kBoneWidth)
			continue; // the shoulder width sways with the torso only through rounding
		EXPECT_NEAR(len, truth[b], 1.5) << b;
	}
	EXPECT_NEAR(h.tr.boneLengthMmQ16(dsp::kBoneWidth) / kQ16, 360, 1.5);
}

TEST(Tracker, JointStatusAndRotationFollowMarkers)
{
	Harness h(rawConfig());
	Actor actor(101, 0.5, false);
	Pose p = warmUp(h, actor, 60);
	// A frame with every marker measured: rotations match the real-number directions.
	dsp::PoseFrame f;
	int i0 = 60;
	for (;; ++i0) {
		ASSERT_LT(i0, 200);
		p = actor.at(i0 * 0.04);
		f = h.step(p);
		bool all = true;
		for (int m = 0; m < 6; ++m) // cleanly: no marker from a partial blob either
			all &= f.markers[m].status == TrackStatus::kMeasured &&
			       !h.tr.debug().partial[m];
		if (all)
			break;
	}
	auto rotRest = [](const dsp::QuatQ30 &q) {
		const dsp::Vec3Dir v = dsp::quatRotate(q, dsp::Vec3Dir{0, -dsp::kOneQ30, 0});
		return unit(V3{v.x / kQ30, v.y / kQ30, v.z / kQ30});
	};
	for (int arm = 0; arm < 2; ++arm) {
		const V3 up = unit(p.m[dsp::markerOf(arm, 1)] - p.m[dsp::markerOf(arm, 0)]);
		const V3 fo = unit(p.m[dsp::markerOf(arm, 2)] - p.m[dsp::markerOf(arm, 1)]);
		const dsp::QuatQ30 qu = f.joints[arm * 2].q;
		const dsp::QuatQ30 qw = dsp::quatMul(qu, f.joints[arm * 2 + 1].q);
		const double au = std::acos(std::min(1.0, dot(rotRest(qu), up))) * 180 / M_PI;
		const double af = std::acos(std::min(1.0, dot(rotRest(qw), fo))) * 180 / M_PI;
		mocapi::test::report("[joints] arm %d upper %.3f deg fore %.3f deg\n", arm, au, af);
		EXPECT_LT(au, 1.0);
		EXPECT_LT(af, 1.0);
		EXPECT_EQ(f.joints[arm * 2].status, TrackStatus::kMeasured);
		EXPECT_EQ(f.joints[arm * 2 + 1].status, TrackStatus::kMeasured);
	}
	// Left elbow seen by one camera only: both left joints single-view, right measured.
	bool pl[6] = {true, false, true, true, true, true};
	f = h.step(actor.at((i0 + 1) * 0.04), pl, kAll);
	EXPECT_EQ(f.markers[1].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[0].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[1].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[2].status, TrackStatus::kMeasured);
	// Left elbow gone from both views for long: both left joints missing; left hand stays.
	for (int i = 0; i < 6; ++i)
		f = h.step(actor.at((i0 + 2 + i) * 0.04), pl, pl);
	EXPECT_EQ(f.markers[1].status, TrackStatus::kMissing);
	EXPECT_EQ(f.joints[0].status, TrackStatus::kMissing);
	EXPECT_EQ(f.joints[1].status, TrackStatus::kMissing);
	EXPECT_GE(f.markers[2].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[3].status, TrackStatus::kMeasured);
}

TEST(Tracker, SegmentationAreaScaleIsLearned)
{
	Harness h(rawConfig());
	Actor actor(141, 0.5, false);
	Stats st;
	for (int i = 0; i < 300; ++i) {
		const Pose p = actor.at(i * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		shrinkAreas(&l, 0.7);
		shrinkAreas(&r, 0.7);
		const dsp::PoseFrame f = h.stepDet(l, r);
		if (i >= 5)
			st.add(f, p);
	}
	st.print("area scale 0.7");
	for (int c = 0; c < 3; ++c) {
		ASSERT_TRUE(h.tr.areaScaleLearned(c));
		mocapi::test::report(
		    "[area scale] colour %d learned %.3f (truth ~0.70 times pixelisation)\n", c,
		    h.tr.areaScaleQ16(c) / kQ16);
		EXPECT_NEAR(h.tr.areaScaleQ16(c) / kQ16, 0.7, 0.06);
	}
	EXPECT_EQ(st.swaps, 0);
	EXPECT_GT(st.counts[3], st.frames * 6 * 85 / 100);
	EXPECT_LT(Stats::mean(st.err[3]), 2.0);
	// Occlusion is still caught relative to the learned scale.
	h.ren.exact = true;
	int single = 0;
	for (int i = 300; i < 310; ++i) {
		const Pose p = actor.at(i * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		shrinkAreas(&l, 0.7);
		shrinkAreas(&r, 0.7);
		const int k = blobNear(h.rig.cam[0], l.cls[2], p.m[2]);
		ASSERT_GE(k, 0);
		dsp::Blob &b = l.cls[2].blob[k];
		b.area = uint32_t(std::lround(b.area * 0.4));
		b.cxQ16 += int32_t(std::lround(std::sqrt(b.area / 0.4 / 0.7 / M_PI) * kQ16));
		const dsp::PoseFrame f = h.stepDet(l, r);
		single += f.markers[2].status == TrackStatus::kSingleView;
		EXPECT_LT(norm(fromQ(f.markers[2].posMmQ16) - p.m[2]), 4.0);
	}
	EXPECT_GE(single, 9);
}

TEST(Tracker, ShoulderSeenOnceUsesTheShoulderWidth)
{
	Harness h(rawConfig());
	h.ren.exact = true;
	Actor actor(121, 0.3, false);
	warmUp(h, actor, 60);
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneWidth));
	double worst = 0;
	int judged = 0;
	for (int i = 0; i < 20; ++i) {
		const Pose p = actor.at((60 + i) * 0.04);
		bool pl[6] = {true,	  true, true,
			      i % 2 == 0, true, true}; // right shoulder: one view only
		bool pr[6] = {true, true, true, i % 2 == 1, true, true};
		dsp::DetectResult l, r;
		h.observe(p, pl, pr, &l, &r);
		const dsp::PoseFrame f = h.stepDet(l, r);
		if (!cleanIn(h.rig.cam[i % 2 ? 1 : 0], i % 2 ? r : l, p.m[3], 0))
			continue;
		++judged;
		EXPECT_EQ(f.markers[3].status, TrackStatus::kSingleView) << i;
		const double e = norm(fromQ(f.markers[3].posMmQ16) - p.m[3]);
		worst = std::max(worst, e);
		EXPECT_LT(e, 3.0) << i;
	}
	EXPECT_GE(judged, 15);
	mocapi::test::report("[shoulder single view] %d frames, worst %.2f mm\n", judged, worst);
}

} // namespace
} // namespace mocapi::test::tracker_sim
