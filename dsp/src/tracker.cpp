// The tracker façade (tracker.hpp): carves the state from the caller's memory and runs the
// stages in order (dsp/src/tracker_*.hpp; the README lists them).
#include "dsp/tracker.hpp"

#include <cstring>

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

Status Tracker::init(const TrackerConfig &config, uint8_t *mem, size_t bytes)
{
	state_ = nullptr;
	const size_t need = trackerBytes(config);
	if (need == 0)
		return Status::error(kErrConfig);
	if (mem == nullptr || bytes < need)
		return Status::error(kErrMemory);
	// Addresses as integers, so the cast below is to aligned memory; cleared first, so the
	// padding inside the parts is deterministic.
	const uintptr_t p = (reinterpret_cast<uintptr_t>(mem) + 7u) & ~uintptr_t{7};
	std::memset(reinterpret_cast<void *>(p), 0, sizeof(trk::TrackerState));
	trk::TrackerState &s = *reinterpret_cast<trk::TrackerState *>(p);
	s.cfg = config;
	if (s.cfg.boneLearnFrames < 1)
		s.cfg.boneLearnFrames = 1;
	if (s.cfg.boneLearnFrames > kBoneSamplesMax)
		s.cfg.boneLearnFrames = kBoneSamplesMax;
	s.cfg.leftSign = s.cfg.leftSign < 0 ? int8_t{-1} : int8_t{1};
	s.views = trk::ViewBlobs{};
	s.pred = trk::Predictions{};
	s.obs = trk::Observations{};
	s.best = trk::Assignment{};
	s.nowUs = 0;
	state_ = &s;
	reset();
	return kStatusOk;
}

void Tracker::reset()
{
	if (state_ == nullptr)
		return;
	trk::TrackerState &s = *state_;
	trk::resetTracks(s.cfg.oneEuro, &s.tracks);
	trk::resetBody(s.cfg, &s.body);
	s.frame = 0;
	s.debug = TrackerDebug{};
}

Status Tracker::update(const DetectResult &left, const DetectResult &right, uint64_t tUs,
		       PoseFrame *out)
{
	if (state_ == nullptr) {
		*out = PoseFrame{};
		out->tUs = tUs;
		return Status::error(kErrInput);
	}
	trk::TrackerState &s = *state_;
	s.nowUs = tUs;
	trk::predict(s.cfg, tUs, &s.tracks, &s.pred);
	trk::prepareView(s.cfg.cameras[0], s.cfg, 0, left, &s.views, &s.debug);
	trk::prepareView(s.cfg.cameras[1], s.cfg, 1, right, &s.views, &s.debug);
	const trk::BallModel ball(s.cfg.cameras, s.cfg, s.views, s.body);
	for (int c = 0; c < kNumColours; ++c) {
		int n = trk::pairColour(ball, s.pred, c, s.obs.obs[c], &s.debug);
		trk::splitMerged(ball, s.pred, c, s.obs.obs[c], &n);
		s.obs.numObs[c] = n;
		trk::buildHyps(c, s.debug, &s.obs);
	}
	trk::assign(ball, s.pred, s.obs, s.body, s.tracks, s.nowUs, &s.best, &s.debug);
	out->frame = s.frame++;
	out->tUs = tUs;
	trk::reportAssignment(ball, s.obs, s.best, &s.debug);
	trk::learnArea(ball, s.obs, s.best, &s.body);
	trk::learnBones(s.cfg, s.obs, s.best, &s.body, &s.debug);
	trk::updateIdentity(s.cfg, s.body, s.obs, s.best, s.pred, &s.tracks);
	trk::updateTracks(s.best, s.pred, tUs, &s.tracks, out);
	trk::estimateErrors(ball, s.obs, s.best, s.pred, s.tracks, tUs, out);
	trk::armJointsFromMarkers(s.cfg, s.body, out);
	return left.status.ok() && right.status.ok() ? kStatusOk
						     : Status::warning(kWarnViewIgnored);
}

namespace {
const TrackerDebug kNoDebug = {};
} // namespace

// Before init() succeeds: nothing decided, nothing learned, the scales at 1.0.
const TrackerDebug &Tracker::debug() const
{
	return state_ != nullptr ? state_->debug : kNoDebug;
}

bool Tracker::boneLearned(int bone) const
{
	return state_ != nullptr && state_->body.bones[bone].learned;
}

int32_t Tracker::boneLengthMmQ16(int bone) const
{
	return state_ != nullptr ? state_->body.bones[bone].valueQ16 : 0;
}

bool Tracker::areaScaleLearned(int colour) const
{
	return state_ != nullptr && state_->body.areaRatio[colour].learned;
}

int32_t Tracker::areaScaleQ16(int colour) const
{
	return state_ != nullptr ? state_->body.areaScaleQ16[colour] : kOneQ16;
}

// The sizes tracker.hpp and tracker_state.hpp state.
namespace {
constexpr TrackerConfig kSmallestValid = [] {
	TrackerConfig c;
	for (CameraQ &cam : c.cameras)
		cam.width = cam.height = 1;
	return c;
}();
} // namespace
static_assert(sizeof(void *) != 8 || trackerBytes(kSmallestValid) == 8976,
	      "the Tracker's memory changed size (tracker.hpp)");
#if defined(__arm__)
static_assert(sizeof(trk::TrackerState) == 8920,
	      "the Tracker's memory changed size on 32-bit ARM (tracker.hpp)");
#endif
static_assert(sizeof(CameraQ) == 120 && sizeof(TrackerConfig) == 408 &&
		  sizeof(TrackerDebug) == 160 && sizeof(trk::Tracks) == 720 &&
		  sizeof(trk::BodyModel) == 2600 && sizeof(trk::Predictions) == 104 &&
		  sizeof(trk::Observations) == 4116 && sizeof(trk::Assignment) == 152,
	      "a part of the Tracker changed size (tracker.hpp)");
static_assert(sizeof(trk::ViewBlobs) == 600 + 12 * sizeof(void *),
	      "ViewBlobs changed size (tracker_state.hpp)");
static_assert(sizeof(trk::TrackerState) ==
		  sizeof(TrackerConfig) + sizeof(TrackerDebug) + sizeof(trk::Tracks) +
		      sizeof(trk::BodyModel) + sizeof(trk::ViewBlobs) + sizeof(trk::Predictions) +
		      sizeof(trk::Observations) + sizeof(trk::Assignment) + 12,
	      "padding between the Tracker's parts (tracker.hpp)");

} // namespace mocapi::dsp
