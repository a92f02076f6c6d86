// The tracker façade (tracker.hpp): owns the state and runs the stages in order
// (dsp/src/tracker_*.hpp; the README lists them).
#include "dsp/tracker.hpp"

#include "tracker_assign.hpp"
#include "tracker_ball.hpp"
#include "tracker_body.hpp"
#include "tracker_confidence.hpp"
#include "tracker_joints.hpp"
#include "tracker_merged.hpp"
#include "tracker_stereo.hpp"
#include "tracker_tracks.hpp"
#include "tracker_views.hpp"

namespace mocapi::dsp {

Status Tracker::init(const TrackerConfig &config, const CameraQ &left, const CameraQ &right)
{
	ready_ = false;
	if (left.width < 1 || left.height < 1 || right.width < 1 || right.height < 1)
		return Status::error(kErrConfig);
	cam_[0] = left;
	cam_[1] = right;
	cfg_ = config;
	if (cfg_.boneLearnFrames < 1)
		cfg_.boneLearnFrames = 1;
	if (cfg_.boneLearnFrames > kBoneSamplesMax)
		cfg_.boneLearnFrames = kBoneSamplesMax;
	cfg_.leftSign = cfg_.leftSign < 0 ? int8_t{-1} : int8_t{1};
	reset();
	ready_ = true;
	return kStatusOk;
}

void Tracker::reset()
{
	trk::resetTracks(cfg_.oneEuro, &tracks_);
	trk::resetBody(cfg_, &body_);
	frame_ = 0;
	debug_ = TrackerDebug{};
}

Status Tracker::update(const DetectResult &left, const DetectResult &right, uint64_t tUs, PoseFrame *out)
{
	if (!ready_) {
		*out = PoseFrame{};
		out->tUs = tUs;
		return Status::error(kErrInput);
	}
	nowUs_ = tUs;
	trk::predict(cfg_, tUs, &tracks_, &pred_);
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
	trk::reportAssignment(ball, obs_, best_, &debug_);
	trk::learnArea(ball, obs_, best_, &body_);
	trk::learnBones(cfg_, obs_, best_, &body_, &debug_);
	trk::updateIdentity(cfg_, body_, obs_, best_, pred_, &tracks_);
	trk::updateTracks(best_, pred_, tUs, &tracks_, out);
	trk::estimateErrors(ball, obs_, best_, pred_, tracks_, tUs, out);
	trk::armJointsFromMarkers(cfg_, body_, out);
	return left.status.ok() && right.status.ok() ? kStatusOk : Status::warning(kWarnViewIgnored);
}

// The sizes tracker.hpp and tracker_state.hpp state.
static_assert(sizeof(Tracker) <= kTrackerMaxBytes, "Tracker grew beyond its documented size");
static_assert(sizeof(void *) != 8 || sizeof(Tracker) == 8976, "Tracker changed size (tracker.hpp)");
#if defined(__arm__)
static_assert(sizeof(Tracker) == 8928, "Tracker changed size on 32-bit ARM (tracker.hpp)");
#endif
static_assert(sizeof(CameraQ) == 120 && sizeof(TrackerConfig) == 168 && sizeof(TrackerDebug) == 160 &&
		      sizeof(trk::Tracks) == 720 && sizeof(trk::BodyModel) == 2600 && sizeof(trk::Predictions) == 104 &&
		      sizeof(trk::Observations) == 4116 && sizeof(trk::Assignment) == 152,
	      "a part of the Tracker changed size (tracker.hpp)");
static_assert(sizeof(trk::ViewBlobs) == 600 + 12 * sizeof(void *), "ViewBlobs changed size (tracker_state.hpp)");

} // namespace mocapi::dsp
