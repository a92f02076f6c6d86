#pragma once
// Stage 3, stereo pairing: every pairing of one colour's blobs across the views, located by
// rim centres where the rims fit the triangulated depth (a bitten rim refitted at the depth's
// radius; a sliver or a disagreeing rim tried as a fragment, stage 4), gated by ray gap,
// working volume, blob shape at the depth and reprojection error; then every blob usable on
// its own as a single-view observation.
// In: the ball model (stage 2), the predictions (for the fragment search), the colour.
// Out: obs[0..n) (n returned; obs[0] explains nothing, at the miss penalty) and the colour's
// pair verdicts, ray gaps, blob bits and area ratios in TrackerDebug. Owns nothing.
#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

// obs holds kMaxObs; at most 1 + kBlobsPerClass^2 + 2 kBlobsPerClass are written here.
[[nodiscard]] int pairColour(const BallModel &ball, const Predictions &pred, int colour, Obs *obs,
			     TrackerDebug *debug);

} // namespace mocapi::dsp::trk
