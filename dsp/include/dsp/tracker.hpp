#pragma once
// From per-camera blobs to six identified 3D markers and four joint rotations.
//
// One Tracker per stereo pair, a façade over ten stages (dsp/src/tracker_*.hpp, each stating
// its inputs and outputs; the state they hand each other is in tracker_state.hpp). Per frame:
//  8 tracks: predict every tracked marker (constant velocity, damped beyond dampUs; dropped
//    after predictUs unseen);
//  1 views: back-project every blob through its rim centre (rim.hpp) when the rim is clean,
//    else its centroid; note the depth-independent shape verdicts (elongated, clipped);
//  2 ball model: how a ball at a depth would look (area and box against pi r^2 times the
//    learned segmentation scale, rim radius, outline agreement) - used by the stages below;
//  3 stereo: form every pairing of same-colour blobs (gated by ray gap, reprojection error,
//    working volume and the blobs' shape at the triangulated depth; a rim whose radius fits
//    the depth vouches for a partly hidden or clipped blob, a bitten rim is refitted at the
//    depth's radius), plus every usable blob as a single-view observation;
//  4 fragment: place a ball hidden down to a sliver in one view (or whose rim disagrees with
//    the other view's on the ball's size) on the other view's rim ray, where its expected
//    circle runs along the sliver's outline;
//  5 merged: split a blob holding two tracked same-colour balls by their predicted circles;
//  6 assignment: pick the jointly cheapest explanation of the six markers (both arms, all three
//    colours at once, branch and bound). The cost mixes distance to the prediction, bone-length
//    consistency, the ray gap and status penalties; a single view is placed on the bone-length
//    sphere around its parent marker (measured when the other view's sliver agrees); identity
//    rules (shoulders by side of the body midline, elbow/hand by kinematic chain, re-acquisition
//    within reach of the last firm position) apply when a marker has no prediction;
//  7 body model: learn bone lengths, the body midline and each colour's segmentation scale;
//  8 tracks: update positions and velocities, One Euro filter measured and single-view
//    positions; unseen markers are reported predicted for a short time, then missing;
//  9 joints: four joint rotations from the filtered markers.
// 10 confidence: each marker's estimated 3D error (ray geometry, ray gap, rim fit and its
//    agreement with the centroid, blob size against the depth, fragment stretch, split,
//    bone-sphere incidence, prediction age, bone consistency); seen markers above
//    kTrustedErrMmQ16 (pose.hpp) are not reported ok = 1.
//
// Memory: the caller owns it. trackerBytes(config) gives the size; init() carves the state
// (fixed arrays, no heap) from it once and update() allocates nothing. In bytes on LP64
// targets (x86-64, aarch64) and, where it differs, on 32-bit ARM (armhf):
//   trackerBytes = 8                                          alignment slack
//                + sizeof(TrackerConfig)  with the two cameras  408 (2 sizeof(CameraQ) = 240)
//                + sizeof(TrackerDebug)                       160
//                + sizeof(trk::Tracks)  6 (64 + 56)           720
//                + sizeof(trk::BodyModel)                    2600
//                + sizeof(trk::ViewBlobs)                     696 (648: 4-byte blob pointers)
//                + sizeof(trk::Predictions)                   104
//                + sizeof(trk::Observations)                 4116
//                + sizeof(trk::Assignment)                    152
//                + frame number and time                       12
//                = 8976 (armhf 8928), no padding between the parts
// (the parts' formulas: tracker_state.hpp; kMaxObs = 11 observations and kMaxHyps = 121
// pairs of them per colour), static_assert'ed in tracker.cpp. The Tracker object itself holds
// a pointer into that memory. The per-frame stack use is under 1 KiB (the fragment search
// keeps 151 scores).
//
// Scaling and overflow: positions are mm q15_16 (+-32768 mm); differences and squared
// distances are taken in int64 with each component clamped to +-2^30 (16384 mm), so
// squared norms stay below 2^62. Costs are mm q15_16 summed in int64.
#include <cstddef>
#include <cstdint>

#include "dsp/blob.hpp"
#include "dsp/fixed.hpp"
#include "dsp/geometry.hpp"
#include "dsp/one_euro.hpp"
#include "dsp/pose.hpp"
#include "dsp/tracker_state.hpp"

namespace mocapi::dsp {

// ---- Documented defaults (all lengths mm, q15_16 unless named otherwise) ----
inline constexpr int32_t kTrackShoulderRadiusMmQ16 = 20 << 16;   // 40 mm ball
inline constexpr int32_t kTrackElbowRadiusMmQ16 = 20 << 16;      // 40 mm ball
inline constexpr int32_t kTrackHandRadiusMmQ16 = 35 << 16;       // glove, seen as a ~70 mm blob
inline constexpr int32_t kTrackMaxRayGapMmQ16 = 15 << 16;        // two rays of one marker pass within this
inline constexpr int32_t kTrackMaxReprojPxQ16 = 3 << 16;         // mean reprojection error gate, px
inline constexpr int32_t kTrackOcclusionRatioQ16 = 49152;        // round(0.75 * 2^16): area/expected below -> occluded (*)
inline constexpr int32_t kTrackMergedRatioQ16 = 111411;          // round(1.7 * 2^16): area/expected above -> merged (*)
// (*) expected = pi r^2 times the colour's learned segmentation scale (median area ratio of
//     measured markers whose round blobs agree in both views); until the colour's scale is
//     known (learned, or borrowed from a learned colour) the occlusion bound is halved and the
//     merged bound is 1.5 times as high. A blob whose rim (rim.hpp) is clean and fits the depth is
//     located by the rim's centre whatever its area: a partly hidden or clipped ball then still
//     pairs, as kPartial at a cost.
inline constexpr int32_t kTrackMaxElongationQ16 = 98304;         // round(1.5 * 2^16): bbox long/short side
inline constexpr uint32_t kTrackPredictUs = 150000;              // predicted this long after the last sighting
inline constexpr uint32_t kTrackDampUs = 100000;                 // prediction damping time constant
inline constexpr int32_t kTrackPredGateMmQ16 = 200 << 16;        // farther from the prediction -> not this marker
// A lost marker (no prediction) may come back only within predGate + speed * (time since its
// last firm position): a seated actor's shoulders barely move, limbs faster.
inline constexpr int32_t kTrackReacqShoulderMmPerS = 500;
inline constexpr int32_t kTrackReacqLimbMmPerS = 3000;
// The seated actor's reach: once a shoulder's home (its median confident position) is learned,
// the shoulder stays within this of it and its elbow and hand within the arm's bone lengths
// plus this; without a home of its own, within the widest shoulder width of the other's home
// (plus the bones). A stereo pairing outside is a ghost (two unrelated blobs), not a marker.
inline constexpr int32_t kTrackShoulderRoamMmQ16 = 200 << 16;
// A stereo pairing located by both centroids whose blobs are both larger than this times a
// ball at its depth (over the colour's segmentation scale, at most 1) is a ghost: a ball
// cannot show more than its silhouette, and a merge or blur rarely enlarges both views alike.
inline constexpr int32_t kTrackGhostAreaRatioQ16 = 88474;        // round(1.35 * 2^16)
inline constexpr int kTrackBoneLearnFrames = 10;                 // confidently measured samples per bone (<= kBoneSamplesMax)
inline constexpr int32_t kTrackBoneTolRatioQ16 = 9830;           // round(0.15 * 2^16) of the learned length
inline constexpr int32_t kTrackBoneTolMinMmQ16 = 25 << 16;       // but never tighter than this
inline constexpr int32_t kTrackMinBoneMmQ16 = 100 << 16;         // plausible bones before learning
inline constexpr int32_t kTrackMaxBoneMmQ16 = 500 << 16;
inline constexpr int32_t kTrackNominalBoneMmQ16 = 280 << 16;    // typical adult bone (identity before learning)
inline constexpr int32_t kTrackMinWidthMmQ16 = 150 << 16;        // plausible shoulder width before learning
inline constexpr int32_t kTrackMaxWidthMmQ16 = 700 << 16;
inline constexpr int32_t kTrackSinglePenaltyMmQ16 = 60 << 16;    // cost of a single-view explanation (x2 ray-only)
inline constexpr int32_t kTrackMissPenaltyMmQ16 = 150 << 16;     // cost of leaving a marker unexplained
inline constexpr int32_t kTrackSphereSlackMmQ16 = 30 << 16;      // ray may miss the bone sphere by this much
inline constexpr int32_t kTrackPartialPenaltyMmQ16 = 20 << 16;   // cost of a pairing located by rims of partial blobs
inline constexpr int32_t kTrackRimMaxRmsPxQ16 = 49152;            // round(0.75 * 2^16): rim fit residual, px
inline constexpr int kTrackRimMinOctants = 3;                    // of 8 around the centre: >= ~100 deg of rim
inline constexpr int32_t kTrackRimRadiusTolQ16 = 16384;           // round(0.25 * 2^16) of the expected radius

struct TrackerConfig {
	int8_t leftSign = 1;                         // +1: the actor's left arm is on the +x side
	Vec3Dir restQ30 = {0, -kOneQ30, 0};            // rest direction of every bone, unit q1_30
	int32_t midlineXMmQ16 = 0;                   // body midline x until both shoulders are seen
	int32_t markerRadiusMmQ16[kNumColours] = {kTrackShoulderRadiusMmQ16, kTrackElbowRadiusMmQ16,
						  kTrackHandRadiusMmQ16};
	Vec3Mm volumeMinMmQ16 = {-1500 << 16, -1000 << 16, -1500 << 16};  // working volume (set from the rig)
	Vec3Mm volumeMaxMmQ16 = {1500 << 16, 2000 << 16, 1500 << 16};
	int32_t maxRayGapMmQ16 = kTrackMaxRayGapMmQ16;
	int32_t maxReprojPxQ16 = kTrackMaxReprojPxQ16;
	int32_t occlusionRatioQ16 = kTrackOcclusionRatioQ16;
	int32_t mergedRatioQ16 = kTrackMergedRatioQ16;
	int32_t maxElongationQ16 = kTrackMaxElongationQ16;
	uint32_t predictUs = kTrackPredictUs;
	uint32_t dampUs = kTrackDampUs;
	int32_t predGateMmQ16 = kTrackPredGateMmQ16;
	int32_t reacqMmPerS[kNumColours] = {kTrackReacqShoulderMmPerS, kTrackReacqLimbMmPerS,
					    kTrackReacqLimbMmPerS};  // <= 0: no re-acquisition gate
	int boneLearnFrames = kTrackBoneLearnFrames;  // clamped to 1..kBoneSamplesMax
	int32_t boneTolRatioQ16 = kTrackBoneTolRatioQ16;
	int32_t boneTolMinMmQ16 = kTrackBoneTolMinMmQ16;
	int32_t singlePenaltyMmQ16 = kTrackSinglePenaltyMmQ16;
	int32_t missPenaltyMmQ16 = kTrackMissPenaltyMmQ16;
	int32_t sphereSlackMmQ16 = kTrackSphereSlackMmQ16;
	// Rims (rim.hpp): colours (bit c) whose blobs are located by their fitted rim when it is
	// clean (rms, inliers, octants covered) and its radius fits the depth within the tolerance.
	uint8_t rimColourMask = 0x7;
	int32_t rimMaxRmsPxQ16 = kTrackRimMaxRmsPxQ16;
	int rimMinOctants = kTrackRimMinOctants;
	int32_t rimRadiusTolQ16 = kTrackRimRadiusTolQ16;
	int32_t partialPenaltyMmQ16 = kTrackPartialPenaltyMmQ16;
	int32_t shoulderRoamMmQ16 = kTrackShoulderRoamMmQ16;  // the actor's reach around the shoulder homes; <= 0: no gate
	int32_t ghostAreaRatioQ16 = kTrackGhostAreaRatioQ16;  // both views' blobs this much too large for the depth: a ghost
	OneEuroParamsQ oneEuro = {};  // one_euro.hpp's gentle defaults (1.5 Hz, 0.1 Hz per mm/s, 3 Hz), on
	CameraQ cameras[2] = {};      // left, right: the calibrated pair (geometry.hpp), image size >= 1 x 1
};

// Per-blob verdicts (bit flags), judged at the depth of the candidate that used the blob.
enum TrackBlobBits : uint8_t {
	kBlobOk = 0,
	kBlobSmall = 1u << 0,      // area well below pi r^2: partly occluded, centroid biased
	kBlobLarge = 1u << 1,      // area or bbox well above: two markers merged (or a ghost depth)
	kBlobElongated = 1u << 2,  // bbox aspect too far from a disc
	kBlobBorder = 1u << 3,     // touches the image border: clipped
	kBlobUsed = 1u << 7,       // used by the chosen assignment
};

// Why a stereo pairing (left blob i, right blob j) of one colour was not a candidate.
enum class PairVerdict : uint8_t {
	kAbsent = 0,   // one of the blobs does not exist
	kOk,           // a candidate
	kPartial,      // a candidate located by the rim of a partly hidden or clipped blob, or by a fragment
	kNoPoint,      // rays (near) parallel or meeting behind a camera
	kGap,          // ray gap above the gate
	kVolume,       // outside the working volume
	kBlobShape,    // a blob is occluded/merged/elongated/clipped at this depth
	kReproj,       // reprojection error above the gate (or not projectable)
};

struct TrackerDebug {
	int8_t blob[2][kNumMarkers];                         // [view][marker] blob index used, -1 none
	uint8_t blobBits[2][kNumColours][kBlobsPerClass];    // TrackBlobBits per view/colour/blob
	int32_t areaRatioQ16[2][kNumColours][kBlobsPerClass];// raw area / (pi r^2) at the last judged depth
	PairVerdict pair[kNumColours][kBlobsPerClass][kBlobsPerClass];  // [colour][left i][right j]
	int32_t pairGapMmQ16[kNumColours][kBlobsPerClass][kBlobsPerClass];
	int64_t bestCostQ16;                                 // cost of the chosen assignment, mm q16
	uint32_t evaluated;                                  // full assignments evaluated this frame
	bool bonesLearned;                                   // all five lengths learned
	bool partial[kNumMarkers];                           // measured by rims of partial blobs, a fragment or a split
};

// Bones (learned lengths): per arm upper (shoulder-elbow) and fore (elbow-hand), plus width.
enum TrackBone : uint8_t { kBoneLUpper, kBoneLFore, kBoneRUpper, kBoneRFore, kBoneWidth };
inline constexpr int kNumBones = 5;

namespace trk {
// Everything a Tracker keeps, carved from the caller's memory by init() (the sum above).
struct TrackerState {
	TrackerConfig cfg;
	TrackerDebug debug;
	Tracks tracks;
	BodyModel body;
	// Per-frame scratch, handed from stage to stage.
	ViewBlobs views;
	Predictions pred;
	Observations obs;
	Assignment best;
	uint32_t frame;  // frames since reset
	uint64_t nowUs;  // this frame's time
};
} // namespace trk

// Bytes init() needs for this config: 8 + sizeof(trk::TrackerState), the same for every
// valid config; 0 for an invalid one (a camera's image size below 1 x 1).
[[nodiscard]] constexpr size_t trackerBytes(const TrackerConfig &config)
{
	for (const CameraQ &c : config.cameras)
		if (c.width < 1 || c.height < 1)
			return 0;
	return 8 + sizeof(trk::TrackerState);
}

// Usage:
//   TrackerConfig cfg;  cfg.cameras[0] = left;  cfg.cameras[1] = right;
//   static uint8_t mem[...];  // >= trackerBytes(cfg)
//   Tracker t;
//   if (!t.init(cfg, mem, sizeof mem).ok()) ...;
class Tracker {
public:
	// Takes the config (boneLearnFrames clamped to 1..kBoneSamplesMax) with its two cameras,
	// carves the state from mem (any alignment; it must outlive the tracker's use) and
	// resets. Errors (status.hpp): kErrConfig when a camera's image size is below 1 x 1,
	// kErrMemory when mem is null or bytes < trackerBytes(config); the tracker then stays
	// unusable. May be called again to reconfigure.
	[[nodiscard]] Status init(const TrackerConfig &config, uint8_t *mem, size_t bytes);
	// Forget tracks, filters and learned bones (configuration and cameras stay).
	void reset();
	// One stereo frame; *out is always filled. A view whose DetectResult status has an error
	// is ignored (no blobs; warning kWarnViewIgnored); a view with warnings only (a partial
	// class, no background drop) is used as it is. Error kErrInput when init() did not
	// succeed (*out: every marker missing).
	[[nodiscard]] Status update(const DetectResult &left, const DetectResult &right, uint64_t tUs, PoseFrame *out);

	// What the last frame decided (all clear before init() succeeds).
	[[nodiscard]] const TrackerDebug &debug() const;
	[[nodiscard]] bool boneLearned(int bone) const;
	[[nodiscard]] int32_t boneLengthMmQ16(int bone) const;
	// Blob area / (pi r^2) of a colour, q16: learned, else the mean of the learned colours, else 1.0.
	[[nodiscard]] bool areaScaleLearned(int colour) const;
	[[nodiscard]] int32_t areaScaleQ16(int colour) const;

	// none + stereo pairings + single views + one split of a merged blob per arm
	static constexpr int kMaxObs = trk::kMaxObs;    // 11
	static constexpr int kMaxHyps = trk::kMaxHyps;  // 121

private:
	trk::TrackerState *state_ = nullptr;  // in the caller's memory; null until init() succeeds
};

} // namespace mocapi::dsp
