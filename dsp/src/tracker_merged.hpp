#pragma once
// Stage 5, the merged-blob split: two same-colour balls touching in a view make one blob; each
// tracked ball's centre is fitted to its own arc of the blob's outline at the radius its
// predicted depth gives, per view, and triangulated.
// In: the ball model (stage 2), the predictions, the colour, the observations so far.
// Out: up to one more stereo observation per arm appended to obs (partial, splitArm set: it
// may explain only that arm's marker, and teaches no bone). Owns nothing.
#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

void splitMerged(const BallModel &ball, const Predictions &pred, int colour, Obs *obs, int *numObs);

} // namespace mocapi::dsp::trk
