#pragma once
// Stage 6, the assignment: the jointly cheapest explanation of the six markers by one frame's
// observations (both arms, all three colours at once, branch and bound over each colour's
// pairs of observations sorted by their cost's lower bound). A marker's cost mixes the
// distance to its prediction, bone-length consistency (the learned bone, else the other arm's
// at twice the tolerance, else plausible bounds), the ray gap and status penalties; a single
// view is placed on the bone-length sphere around its parent (or, for a shoulder, around the
// other shoulder) and counts as measured where the other view's sliver agrees. Identity rules
// where a marker has no prediction: shoulders by the side of the body midline, elbow and hand
// by the kinematic chain, a lost marker only within reach of its last firm position, and no
// marker taking a point on its twin's prediction.
// In: the ball model (stage 2), the predictions, the observations (stages 3 and 5), the body
// model (stage 7), the tracks' anchors (stage 8), the frame time.
// Out: the Assignment (best candidates and their observation indices) and the search's cost
// and evaluation count in TrackerDebug; reportAssignment adds the used blobs' verdicts.
// Owns nothing.
#include <cstdint>

#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

// The colour's pairs of observations (left arm, right arm) that may stand together, sorted by
// the lower bound of their cost; reads the colour's pair verdicts (stage 3).
void buildHyps(int colour, const TrackerDebug &debug, Observations *obs);

void assign(const BallModel &ball, const Predictions &pred, const Observations &obs, const BodyModel &body,
	    const Tracks &tracks, uint64_t nowUs, Assignment *out, TrackerDebug *debug);

void reportAssignment(const BallModel &ball, const Observations &obs, const Assignment &asg, TrackerDebug *debug);

} // namespace mocapi::dsp::trk
