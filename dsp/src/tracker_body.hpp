#pragma once
// Stage 7, body model learning: the five bone lengths (median of the first boneLearnFrames
// confident samples, then tracked slowly, outliers ignored), the body midline, and each
// colour's segmentation scale (median blob area / (pi r^2) of measured round blobs whose two
// views agree; a colour not learned yet borrows the mean of the learned ones).
// In: the config, this frame's observations and assignment (stage 6), the ball model for the
// area ratios. Out: the BodyModel, which the façade owns and keeps across frames, and
// TrackerDebug::bonesLearned.
#include <cstdint>

#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

void resetBody(const TrackerConfig &cfg, BodyModel *body);
// Tolerance of a learned bone's length: boneTolRatio of it, at least boneTolMin (mm q15_16).
[[nodiscard]] int32_t boneTol(const BodyModel &body, const TrackerConfig &cfg, int bone);
void learnArea(const BallModel &ball, const Observations &obs, const Assignment &asg, BodyModel *body);
void learnBones(const TrackerConfig &cfg, const Observations &obs, const Assignment &asg, BodyModel *body,
		TrackerDebug *debug);

} // namespace mocapi::dsp::trk
