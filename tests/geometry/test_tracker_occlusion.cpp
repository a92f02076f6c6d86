// Tracker: a ball partly hidden in one view (located by its rim), single-view recovery,
// prediction then missing, merged blobs. Against the synthetic actor of tracker_sim.hpp.
#include <gtest/gtest.h>

#include "tracker_sim.hpp" // with the tracker, the rig (sim_rig.hpp) and report()

// In the harness's namespace: its names, the rig's (mocapi::test) and dsp:: unqualified.
namespace mocapi::test::tracker_sim {
namespace {

// A ball partly hidden in one view: 40 % of its area left, its centroid off by its radius. The
// Detector fits a circle to every blob's outline (rim.hpp), and the visible arc of a partly
// hidden ball gives its true centre: the pairing is located by that rim (kPartial, reported
// measured and partial), not by the biased centroid. Only a blob without a usable rim (the
// Detector fits none when another component's box overlaps the blob's) falls back to the
// other view alone.
TEST(Tracker, PartlyOccludedViewIsLocatedByItsRim)
{
	for (bool withRim : {true, false}) {
		for (bool cutBox : {true, false}) {
			Harness h(rawConfig());
			h.ren.exact = true;
			Actor actor(51, 0.3, false);
			Pose p = warmUp(h, actor, 60);
			ASSERT_TRUE(h.tr.debug().bonesLearned);
			double worst = 0, worstBiased = 0;
			int judged = 0;
			for (int i = 0; i < 20; ++i) {
				p = actor.at((60 + i) * 0.04);
				dsp::DetectResult l, r;
				h.observe(p, kAll, kAll, &l, &r);
				// The left hand in the left view.
				dsp::ClassBlobs &cls = l.cls[2];
				const int k = blobNear(h.rig.cam[0], cls, p.m[2]);
				ASSERT_GE(k, 0);
				dsp::Blob &b = cls.blob[k];
				const double rpx = std::sqrt(b.area / M_PI);
				b.area = uint32_t(std::lround(b.area * 0.4));
				b.cxQ16 += int32_t(std::lround(rpx * kQ16));
				if (cutBox)
					b.x0 = int16_t(std::lround(b.cxQ16 / kQ16 - 0.9 * rpx));
				if (withRim) {
					// What fitRim gives for the visible arc: the true circle,
					// five octants.
					fw::Pixel c;
					const double X[3] = {p.m[2].x, p.m[2].y, p.m[2].z};
					ASSERT_TRUE(fw::project(h.rig.cam[0].cal, X, &c));
					b.rim.cxQ16 = int32_t(std::lround(c.u * kQ16));
					b.rim.cyQ16 = int32_t(std::lround(c.v * kQ16));
					b.rim.rQ16 = int32_t(
					    std::lround(Renderer::apparentRadius(
							    h.rig.cam[0], p.m[2], kRadius[2]) *
							kQ16));
					b.rim.rmsQ16 = int32_t(0.2 * kQ16);
					b.rim.points = 40;
					b.rim.inliers = 30;
					b.rim.octants = 0x1f;
				}
				if (cls.count == 2 && cls.blob[0].area < cls.blob[1].area)
					std::swap(cls.blob[0], cls.blob[1]);
				// The hand hangs on the elbow: judge only frames whose elbow is
				// itself clean.
				const bool parentClean = cleanIn(h.rig.cam[0], l, p.m[1], 1) &&
							 cleanIn(h.rig.cam[1], r, p.m[1], 1) &&
							 cleanIn(h.rig.cam[1], r, p.m[2], 2);
				// What plain triangulation of the biased centroid would give (the
				// error avoided).
				const int kk = blobNear(h.rig.cam[0], cls, p.m[2]);
				const int kr = blobNear(h.rig.cam[1], r.cls[2], p.m[2]);
				const dsp::TriangulationQ naive = dsp::triangulate(
				    dsp::pixelRay(h.rig.q[0], cls.blob[kk].cxQ16,
						  cls.blob[kk].cyQ16),
				    dsp::pixelRay(h.rig.q[1], r.cls[2].blob[kr].cxQ16,
						  r.cls[2].blob[kr].cyQ16));
				worstBiased =
				    std::max(worstBiased, norm(fromQ(naive.pointMmQ16) - p.m[2]));
				const dsp::PoseFrame f = h.stepDet(l, r);
				EXPECT_TRUE(h.tr.debug().blobBits[0][2][kk] & dsp::kBlobSmall);
				if (withRim) {
					EXPECT_EQ(f.markers[2].status, TrackStatus::kMeasured)
					    << "frame " << i;
					EXPECT_EQ(h.tr.debug().blob[0][2],
						  kk); // the partly hidden view is used
					EXPECT_TRUE(h.tr.debug().partial[2]); // located by its rim
				} else {
					EXPECT_EQ(f.markers[2].status, TrackStatus::kSingleView)
					    << "frame " << i;
					EXPECT_EQ(h.tr.debug().blob[0][2],
						  -1); // the biased view is not used
				}
				if (!parentClean)
					continue;
				++judged;
				const double e = norm(fromQ(f.markers[2].posMmQ16) - p.m[2]);
				worst = std::max(worst, e);
				EXPECT_LT(e, 2.0) << "frame " << i;
			}
			EXPECT_GE(judged, 10);
			mocapi::test::report("[occlusion %s, %s] %d frames judged, worst error "
					     "%.2f mm (naive triangulation of "
					     "the biased centroid: %.2f mm)\n",
					     cutBox ? "area+bbox" : "area only",
					     withRim ? "rim" : "no rim", judged, worst,
					     worstBiased);
		}
	}
}

TEST(Tracker, SingleViewRecoveryAccuracy)
{
	std::vector<double> errs[2]; // elbow, hand
	int skipped = 0;
	int notSingle = 0;
	for (uint32_t seed : {61u, 62u, 63u}) {
		Harness h(rawConfig());
		Actor actor(seed, 0.5, false);
		for (int i = 0; i < 600; ++i) {
			const Pose p = actor.at(i * 0.04);
			// From frame 60 on, every 3rd frame one elbow or hand is missing in one
			// view.
			bool pl[6] = {true, true, true, true, true, true};
			bool pr[6] = {true, true, true, true, true, true};
			const int m = (i / 3) % 2 == 0 ? 1 + (i / 6) % 2 : 4 + (i / 6) % 2;
			const bool hide = i >= 60 && i % 3 == 0;
			if (hide)
				((i / 12) % 2 ? pl : pr)[m] = false;
			dsp::DetectResult dl, dr;
			h.observe(p, pl, pr, &dl, &dr);
			const dsp::PoseFrame f = h.stepDet(dl, dr);
			if (!hide)
				continue;
			// Judge only when the marker is cleanly seen by the other camera and its
			// parent is cleanly seen by both (the synthetic arms occlude each other at
			// times).
			const bool hidL = (i / 12) % 2;
			const int par = m - 1;
			if (!cleanIn(h.rig.cam[hidL ? 1 : 0], hidL ? dr : dl, p.m[m],
				     dsp::colourOf(m)) ||
			    !cleanIn(h.rig.cam[0], dl, p.m[par], par % 3) ||
			    !cleanIn(h.rig.cam[1], dr, p.m[par], par % 3)) {
				++skipped;
				continue;
			}
			if (f.markers[m].status == TrackStatus::kSingleView) {
				errs[dsp::colourOf(m) - 1].push_back(
				    norm(fromQ(f.markers[m].posMmQ16) - p.m[m]));
			} else {
				// Rare: a neighbouring marker located by the rim of a partly hidden
				// blob shifts the joint choice (the marker is then predicted, never
				// wrong).
				++notSingle;
				mocapi::test::report(
				    "[single view] seed %u frame %d marker %d status %d\n", seed, i,
				    m, int(f.markers[m].status));
				EXPECT_NE(f.markers[m].status, TrackStatus::kMissing)
				    << "seed " << seed << " frame " << i;
				if (f.markers[m].status == TrackStatus::kMeasured) {
					EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]),
						  10.0);
				}
			}
		}
	}
	mocapi::test::report("[single view] %d hidden frames skipped (marker or parent not cleanly "
			     "visible), %d not single view\n",
			     skipped, notSingle);
	EXPECT_LE(notSingle, 3); // of ~520 judged
	for (int k = 0; k < 2; ++k) {
		EXPECT_GT(errs[k].size(), 150u);
		mocapi::test::report(
		    "[single view %s] n=%zu mean %.2f mm p50 %.2f p95 %.2f max %.2f\n",
		    k ? "hand" : "elbow", errs[k].size(), Stats::mean(errs[k]),
		    Stats::pct(errs[k], 0.5), Stats::pct(errs[k], 0.95), Stats::pct(errs[k], 1.0));
		EXPECT_LT(Stats::mean(errs[k]), 4.0);
		EXPECT_LT(Stats::pct(errs[k], 0.95), 12.0);
	}
}

TEST(Tracker, PredictedThenMissingAfterTimeout)
{
	Harness h(rawConfig());
	Actor actor(71, 0.5, false);
	warmUp(h, actor, 60);
	bool pres[6] = {true, true, true, true, true, false}; // right hand gone in both views
	int predicted = 0;
	for (int i = 0; i < 10; ++i) {
		const Pose p = actor.at((60 + i) * 0.04);
		const dsp::PoseFrame f = h.step(p, pres, pres);
		const uint64_t since = uint64_t(i + 1) * 40000; // since the last sighting
		if (since <= dsp::kTrackPredictUs) {
			EXPECT_EQ(f.markers[5].status, TrackStatus::kPredicted) << i;
			EXPECT_LT(norm(fromQ(f.markers[5].posMmQ16) - p.m[5]), 60.0) << i;
			++predicted;
		} else {
			EXPECT_EQ(f.markers[5].status, TrackStatus::kMissing) << i;
		}
		EXPECT_EQ(f.joints[3].status,
			  f.markers[5].status); // r_fore follows its weaker marker
		EXPECT_EQ(f.markers[2].status, TrackStatus::kMeasured);
	}
	EXPECT_EQ(predicted, 3); // 40, 80, 120 ms; 160 ms is past the 150 ms default
	// Re-acquired with the right identity.
	const Pose p = actor.at(70 * 0.04);
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.markers[5].status, TrackStatus::kMeasured);
	EXPECT_LT(norm(fromQ(f.markers[5].posMmQ16) - p.m[5]), 3.0);
}

TEST(Tracker, MergedBlobMakesThatViewUnusable)
{
	Harness h(rawConfig());
	h.ren.exact = true;
	Actor actor(81, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	double worst = 0;
	for (int i = 0; i < 20; ++i) {
		p = actor.at((60 + i) * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		// Merge the two elbow blobs of the right view into one.
		dsp::ClassBlobs &cls = r.cls[1];
		ASSERT_EQ(cls.count, 2);
		dsp::Blob a = cls.blob[0], b = cls.blob[1], m;
		m.area = a.area + b.area;
		m.cxQ16 = int32_t((int64_t(a.cxQ16) * a.area + int64_t(b.cxQ16) * b.area) / m.area);
		m.cyQ16 = int32_t((int64_t(a.cyQ16) * a.area + int64_t(b.cyQ16) * b.area) / m.area);
		m.x0 = std::min(a.x0, b.x0);
		m.y0 = std::min(a.y0, b.y0);
		m.x1 = std::max(a.x1, b.x1);
		m.y1 = std::max(a.y1, b.y1);
		cls.blob[0] = m;
		cls.count = 1;
		const dsp::PoseFrame f = h.stepDet(l, r);
		for (int e : {1, 4}) {
			EXPECT_EQ(f.markers[e].status, TrackStatus::kSingleView) << "frame " << i;
			const double err = norm(fromQ(f.markers[e].posMmQ16) - p.m[e]);
			worst = std::max(worst, err);
			EXPECT_LT(err, 10.0) << "frame " << i << " marker "
					     << e; // grazing rays lean on the prediction
			EXPECT_EQ(h.tr.debug().blob[1][e], -1);
		}
		EXPECT_EQ(f.joints[0].status, TrackStatus::kSingleView);
		EXPECT_EQ(f.joints[1].status, TrackStatus::kSingleView);
		EXPECT_TRUE(h.tr.debug().blobBits[1][1][0] &
			    (dsp::kBlobLarge | dsp::kBlobElongated)); // not a disc
		EXPECT_FALSE(h.tr.debug().blobBits[1][1][0] & dsp::kBlobUsed);
	}
	mocapi::test::report("[merged] worst single-view elbow error %.2f mm\n", worst);
}

} // namespace
} // namespace mocapi::test::tracker_sim
