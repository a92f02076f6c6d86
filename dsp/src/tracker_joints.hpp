#pragma once
// Stage 9, joints: per arm the upper joint from shoulder->elbow and the fore joint from
// elbow->hand relative to it (quat.hpp armJoints), each as weak as the weaker of its markers;
// a missing shoulder is stood in for at rest above the elbow (the learned upper bone, else
// 300 mm), a missing hand straight on from the elbow.
// In: the config (rest direction), the body model's bone lengths, the PoseFrame's markers.
// Out: the PoseFrame's joints. Owns nothing.
#include "dsp/tracker.hpp"

namespace mocapi::dsp::trk {

void armJointsFromMarkers(const TrackerConfig &cfg, const BodyModel &body, PoseFrame *out);

} // namespace mocapi::dsp::trk
