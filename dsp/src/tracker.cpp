#include "dsp/tracker.hpp"

#include "dsp/quat.hpp"
#include "dsp/vec.hpp"
#include "tracker_assign.hpp"
#include "tracker_ball.hpp"
#include "tracker_body.hpp"
#include "tracker_merged.hpp"
#include "tracker_stereo.hpp"
#include "tracker_views.hpp"

// Scaling and overflow (whole file): positions mm q15_16 in int32; every difference is
// taken in int64 and clamped to +-2^30 before squaring, so a squared 3D norm is below
// 3 * 2^60 < 2^62. Velocities are mm/s q15_16 (|v| < 32768 mm/s); v * dt with dt below
// 2^32 us fits int64. Costs are mm q15_16 summed in int64 (a few thousand mm at most).

namespace mocapi::dsp {

using namespace trk;

namespace {

constexpr int64_t kUsPerS = 1000000;
constexpr int32_t kTrackSlowMmPerSQ16 = 150 << 16;  // mm/s: a track this slow predicts its depth well

TrackStatus weaker(TrackStatus a, TrackStatus b) { return a < b ? a : b; }

} // namespace

void Tracker::init(const CameraQ &left, const CameraQ &right, const TrackerConfig &config)
{
	cam_[0] = left;
	cam_[1] = right;
	cfg_ = config;
	if (cfg_.boneLearnFrames < 1)
		cfg_.boneLearnFrames = 1;
	if (cfg_.boneLearnFrames > kBoneSamplesMax)
		cfg_.boneLearnFrames = kBoneSamplesMax;
	cfg_.leftSign = cfg_.leftSign < 0 ? int8_t{-1} : int8_t{1};
	reset();
}

void Tracker::reset()
{
	for (int m = 0; m < kNumMarkers; ++m) {
		tracks_.track[m] = trk::Track{};
		tracks_.euro[m].configure(cfg_.oneEuro);
		tracks_.euro[m].reset();
	}
	trk::resetBody(cfg_, &body_);
	frame_ = 0;
	debug_ = TrackerDebug{};
}

void Tracker::commit(uint64_t tUs, PoseFrame *out)
{
	const trk::BallModel ball(cam_, cfg_, views_, body_);
	trk::reportAssignment(ball, obs_, best_, &debug_);
	trk::learnArea(ball, obs_, best_, &body_);
	trk::learnBones(cfg_, obs_, best_, &body_, &debug_);

	for (int m = 0; m < kNumMarkers; ++m) {
		const Cand &cd = best_.best[m];
		Track &tr = tracks_.track[m];
		MarkerEstimate &me = out->markers[m];
		if (cd.status != TrackStatus::kMissing) {
			if (cd.rayOnly) {
				// Keep the velocity: a ray-only point has no depth information of its own.
			} else if (tr.alive && tUs > tr.seenUs) {
				const int64_t dt = static_cast<int64_t>(tUs - tr.seenUs);
				const Vec3i vn = {
					sat32(clampDiff(int64_t{cd.pMmQ16.x} - tr.posMmQ16.x) * kUsPerS / dt),
					sat32(clampDiff(int64_t{cd.pMmQ16.y} - tr.posMmQ16.y) * kUsPerS / dt),
					sat32(clampDiff(int64_t{cd.pMmQ16.z} - tr.posMmQ16.z) * kUsPerS / dt)};
				if (tr.hasVel) {
					tr.velMmPerSQ16 = {sat32((int64_t{tr.velMmPerSQ16.x} + vn.x) / 2),
							   sat32((int64_t{tr.velMmPerSQ16.y} + vn.y) / 2),
							   sat32((int64_t{tr.velMmPerSQ16.z} + vn.z) / 2)};
				} else {
					tr.velMmPerSQ16 = vn;
				}
				tr.hasVel = true;
			} else if (!tr.alive) {
				tr.hasVel = false;
				tr.velMmPerSQ16 = {};
				tracks_.euro[m].reset();  // re-acquired after missing
			}
			tr.alive = true;
			tr.posMmQ16 = cd.pMmQ16;
			tr.seenUs = tUs;
			if (!cd.rayOnly) {
				tr.anchorUs = tUs;
				tr.anchorMmQ16 = cd.pMmQ16;
				tr.anchored = true;
			}
			me.posMmQ16 = tracks_.euro[m].filter(cd.pMmQ16, tUs);
			// A point whose depth is the prediction's alone (no bone sphere) is predicted.
			me.status = cd.depthPredicted ? TrackStatus::kPredicted : cd.status;
			// A single view at grazing incidence on its bone sphere takes its depth partly from
			// the prediction: trusted as seen only while the track moves slowly (a seated
			// actor's shoulders), where the predicted depth cannot have drifted. A fragment's
			// depth is its outline's: it stays measured.
			const bool slow = tr.hasVel && dist3(tr.velMmPerSQ16, Vec3i{}) <= kTrackSlowMmPerSQ16;
			me.depthFromTrack = me.status != TrackStatus::kMeasured && cd.rayOnly && !slow;
			me.reprojErrPxQ16 = cd.reprojPxQ16;
		} else if (pred_.has[m]) {
			me.posMmQ16 = pred_.posMmQ16[m];
			me.status = TrackStatus::kPredicted;
			me.depthFromTrack = true;
			me.reprojErrPxQ16 = 0;
		} else {
			tr.alive = false;
			me.posMmQ16 = {};
			me.status = TrackStatus::kMissing;
			me.depthFromTrack = false;
			me.reprojErrPxQ16 = 0;
		}
		tr.last = me.status;
	}

	// Joints: upper from shoulder->elbow, fore from elbow->hand relative to upper.
	for (int arm = 0; arm < 2; ++arm) {
		const MarkerEstimate &s = out->markers[arm * 3];
		const MarkerEstimate &e = out->markers[arm * 3 + 1];
		const MarkerEstimate &h = out->markers[arm * 3 + 2];
		JointEstimate &up = out->joints[arm * 2];
		JointEstimate &fo = out->joints[arm * 2 + 1];
		up = JointEstimate{};
		fo = JointEstimate{};
		if (e.status == TrackStatus::kMissing)
			continue;
		up.status = weaker(s.status, e.status);
		fo.status = weaker(e.status, h.status);
		Vec3i sp = s.posMmQ16;
		Vec3i hp = h.posMmQ16;
		if (s.status == TrackStatus::kMissing) {
			// Stand-in shoulder at rest above the elbow, so fore is the world forearm rotation.
			const trk::SampleStat &b = body_.bones[arm * 2];
			const int64_t len = b.learned ? b.lengthMmQ16 : int64_t{300} << kQ16;
			sp = {sat32(e.posMmQ16.x - roundShift(len * cfg_.restQ30.x, kQ30)),
			      sat32(e.posMmQ16.y - roundShift(len * cfg_.restQ30.y, kQ30)),
			      sat32(e.posMmQ16.z - roundShift(len * cfg_.restQ30.z, kQ30))};
		}
		if (h.status == TrackStatus::kMissing)
			hp = {sat32(2 * int64_t{e.posMmQ16.x} - sp.x), sat32(2 * int64_t{e.posMmQ16.y} - sp.y),
			      sat32(2 * int64_t{e.posMmQ16.z} - sp.z)};
		QuatQ30 qu, qf;
		armJoints(cfg_.restQ30, sp, e.posMmQ16, hp, &qu, &qf);
		if (up.status != TrackStatus::kMissing)
			up.q = qu;
		if (fo.status != TrackStatus::kMissing)
			fo.q = qf;
	}
}

void Tracker::update(const DetectResult &left, const DetectResult &right, uint64_t tUs, PoseFrame *out)
{
	nowUs_ = tUs;
	// Predictions: constant velocity, damped beyond dampUs since the last sighting.
	for (int m = 0; m < kNumMarkers; ++m) {
		Track &tr = tracks_.track[m];
		pred_.has[m] = false;
		if (!tr.alive || tUs < tr.seenUs || tUs - tr.seenUs > cfg_.predictUs) {
			tr.alive = false;
			continue;
		}
		int64_t dt = static_cast<int64_t>(tUs - tr.seenUs);
		const int64_t tau = cfg_.dampUs > 0 ? cfg_.dampUs : 1;
		if (dt > tau)
			dt = tau + (dt - tau) * tau / dt;  // tends to 2 tau: the marker slows to a stop
		pred_.posMmQ16[m] = tr.posMmQ16;
		if (tr.hasVel) {
			pred_.posMmQ16[m] = {sat32(tr.posMmQ16.x + int64_t{tr.velMmPerSQ16.x} * dt / kUsPerS),
				    sat32(tr.posMmQ16.y + int64_t{tr.velMmPerSQ16.y} * dt / kUsPerS),
				    sat32(tr.posMmQ16.z + int64_t{tr.velMmPerSQ16.z} * dt / kUsPerS)};
		}
		pred_.has[m] = true;
	}
	trk::prepareView(cam_[0], cfg_, 0, left, &views_, &debug_);
	trk::prepareView(cam_[1], cfg_, 1, right, &views_, &debug_);
	const trk::BallModel ball(cam_, cfg_, views_, body_);
	for (int c = 0; c < kNumColours; ++c) {
		int n = trk::pairColour(ball, pred_, c, obs_.obs[c], &debug_);
		trk::splitMerged(ball, pred_, c, obs_.obs[c], &n);
		obs_.numObs[c] = n;
		trk::buildHyps(c, debug_, &obs_);
	}
	trk::assign(ball, pred_, obs_, body_, tracks_, nowUs_, &best_, &debug_);
	out->frame = frame_++;
	out->tUs = tUs;
	commit(tUs, out);
}

static_assert(sizeof(Tracker) <= kTrackerMaxBytes, "Tracker grew beyond its documented size");
// The state grouped for the stages kept the layout: 8384 bytes on LP64 targets.
static_assert(sizeof(void *) != 8 || sizeof(Tracker) == 8384, "Tracker changed size");

} // namespace mocapi::dsp
