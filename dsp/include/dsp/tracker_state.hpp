#pragma once
// The state the tracker's stages hand each other (tracker.hpp is the interface; callers do not
// use these types). trk::TrackerState (tracker.hpp) holds one of each in the caller's memory
// (no heap); each stage takes the parts it reads as const references and the parts it writes
// as pointers (dsp/src/tracker_*.hpp).
//
// Sizes in bytes (static_assert'ed in tracker.cpp; Tracker's sum is in tracker.hpp):
// ViewBlobs 2 * 6 * (P + 2 * 24 + 2) with P the pointer size (696 on LP64, 648 on 32-bit ARM),
// Predictions 104, BodyModel 8 * (4 kBoneSamplesMax + 12) + 32 + 2 (12 kHomeSamplesMax + 20) =
// 2600, Tracks 6 (sizeof(Track) + sizeof(OneEuro3)) = 720, Observations 3 (kMaxObs sizeof(Obs)
// + kMaxHyps sizeof(Hyp) + 8) = 4116, Assignment 6 sizeof(Cand) + 8 = 152.
#include <cstdint>

#include "dsp/blob.hpp"
#include "dsp/fixed.hpp"
#include "dsp/geometry.hpp"
#include "dsp/one_euro.hpp"
#include "dsp/pose.hpp"

namespace mocapi::dsp {

inline constexpr int kBoneSamplesMax = 64;  // upper bound of TrackerConfig::boneLearnFrames

namespace trk {

// none + stereo pairings + single views + one split of a merged blob per arm
inline constexpr int kMaxObs = 1 + kBlobsPerClass * kBlobsPerClass + 2 * kBlobsPerClass + 2;  // 11
inline constexpr int kMaxHyps = kMaxObs * kMaxObs;                                              // 121

enum ObsKind : uint8_t { kObsNone = 0, kObsStereo = 1, kObsSingle = 2 };

// Which blob a question is about: a view (0 left, 1 right), a colour (MarkerColour) and an
// index among that colour's kept blobs. One type for the three numbers, so the stages have one
// order for them; callers write designated initializers ({.view = v, .colour = c, .index = b}),
// which do not compile with the names out of that order.
struct BlobRef {
	int view = 0;
	int colour = 0;
	int index = 0;
};

// Per-view blob preparation (tracker_views): the blobs of both views with their rays and the
// depth-independent verdicts.
struct ViewBlobs {
	const Blob *blob[2][kNumColours][kBlobsPerClass] = {};  // nullptr: absent
	RayQ ray[2][kNumColours][kBlobsPerClass];               // through the rim centre if usable, else the centroid
	RayQ centroidRay[2][kNumColours][kBlobsPerClass];
	bool useRim[2][kNumColours][kBlobsPerClass] = {};       // the rim is clean enough to locate the ball
	uint8_t shapeBits[2][kNumColours][kBlobsPerClass] = {}; // kBlobElongated, kBlobBorder
};

// Each marker's constant-velocity prediction for this frame (tracker_tracks).
struct Predictions {
	Vec3Mm posMmQ16[kNumMarkers];
	// The prediction's own estimated error, mm q15_16: kPredBaseMm + speed x time since the
	// track's last own depth (what a predicted marker reports as M_err).
	int32_t errMmQ16[kNumMarkers] = {};
	bool has[kNumMarkers] = {};
};

// Median of up to kBoneSamplesMax samples, then tracked slowly: a bone length (mm q15_16) or a
// colour's blob area ratio (q16); valueQ16 is in the samples' unit.
struct SampleStat {
	int32_t samples[kBoneSamplesMax] = {};
	int count = 0;
	bool learned = false;
	int32_t valueQ16 = 0;  // the median once learned, then followed slowly
};

// Where a shoulder sits (the seated actor's torso barely moves): the per-axis median of its
// first confident stereo positions taken with a plausible upper arm, then tracked slowly.
inline constexpr int kHomeSamplesMax = 16;
struct ShoulderHome {
	int32_t samples[3][kHomeSamplesMax] = {};  // x, y, z, mm q15_16
	int count = 0;
	bool learned = false;
	Vec3Mm posMmQ16;
};

// What the tracker learns of the actor and the segmentation (tracker_body).
struct BodyModel {
	ShoulderHome home[2];                  // per arm (left, right)
	SampleStat bones[5];                   // TrackBone order, mm q15_16
	SampleStat areaRatio[kNumColours];     // raw area / (pi r^2) samples, q16
	int32_t areaScaleQ16[kNumColours] = {kOneQ16, kOneQ16, kOneQ16};
	int32_t radiusScaleQ16[kNumColours] = {kOneQ16, kOneQ16, kOneQ16};  // sqrt of the above
	bool areaKnown[kNumColours] = {};      // own or borrowed scale: the tight bounds apply
	int32_t midlineXMmQ16 = 0;
};

struct Track {
	bool alive = false;          // seen within predictUs
	Vec3Mm posMmQ16;              // last measured/single-view position (raw)
	Vec3Mm velMmPerSQ16;          // mm/s q15_16
	uint64_t seenUs = 0;         // time of posMmQ16
	uint64_t anchorUs = 0;       // last stereo or bone-sphere position (ray-only ones drift)
	Vec3Mm anchorMmQ16;           // that position
	bool anchored = false;       // anchorMmQ16 is set (kept after the track is lost)
	bool hasVel = false;
	TrackStatus last = TrackStatus::kMissing;
	bool identityWeak = false;   // named while its twin was lost too, not yet confirmed (tracks)
};

// Per-marker history and output filter (tracker_tracks).
struct Tracks {
	Track track[kNumMarkers];
	OneEuro3 euro[kNumMarkers];
};

// One way of explaining a marker of one colour: a stereo pairing, a single view, or nothing.
struct Obs {
	uint8_t kind = 0;      // kObsNone, kObsStereo, kObsSingle
	uint8_t view = 0;      // single: the view it came from
	int8_t blob[2] = {-1, -1};
	Vec3Mm pMmQ16;          // stereo point
	int32_t gapMmQ16 = 0;
	int32_t reprojPxQ16 = 0;
	int32_t lbQ16 = 0;     // lower bound of its cost (penalty + gap)
	bool partial = false;   // stereo located by rims of partial blobs or by a fragment
	bool fragment = false;  // one view was a fragment (fragmentAlongRay): weak depth
	int8_t splitArm = -1;   // >= 0: one ball of a merged blob, for this arm only (splitMerged)
	uint8_t rimViews = 0;   // stereo: bit v set when view v was located by its rim (or a refit)
	uint8_t fragmentStretch = 0;  // fragment: depths explaining it as well as the chosen one, 2 mm steps
};

// Obs index for the left-arm and right-arm marker of one colour.
struct Hyp {
	uint8_t a = 0, b = 0;
	int32_t lbQ16 = 0;
};

// Every colour's observations (tracker_stereo, tracker_merged) and their pairs sorted by the
// lower bound of their cost (tracker_assign).
struct Observations {
	Obs obs[kNumColours][kMaxObs];
	int numObs[kNumColours] = {};
	Hyp hyps[kNumColours][kMaxHyps];
	int numHyps[kNumColours] = {};
};

// A marker's position under one explanation.
struct Cand {
	Vec3Mm pMmQ16;
	TrackStatus status = TrackStatus::kMissing;
	int32_t reprojPxQ16 = 0;
	bool rayOnly = false;  // single view whose depth leans on the prediction (no sphere, or grazing)
	bool depthPredicted = false;  // no sphere at all: the depth is the prediction's (reported kPredicted)
	bool awayFromAnchor = false;  // no prediction, and not within kAnchorNearMm of the track's last anchor
};

// The jointly cheapest explanation of the six markers (tracker_assign).
struct Assignment {
	Cand best[kNumMarkers];
	uint8_t obs[kNumMarkers] = {};  // index into Observations::obs[colourOf(m)]
};

} // namespace trk

} // namespace mocapi::dsp
