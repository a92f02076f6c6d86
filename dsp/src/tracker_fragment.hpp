#pragma once
// Stage 4, the fragment search: a ball hidden down to a sliver in view f, placed on view g's
// ray through a fitting rim at the depth where the circle the ball would make in view f runs
// along the sliver's outline.
// In: the ball model (stage 2) for cameras, blobs and outline scores; this frame's predictions
// (to choose among equally good depths); the good blob (g, bg), the fragment (f, bf), the
// colour, a start point on the ray and optionally a point to keep (both rims' triangulation).
// Out: true, the ball's centre and the stretch of depths (2 mm steps) that explain the
// fragment within one outline point of the best, or false (no depth explains the fragment, the stretch of
// good depths is too long to trust, or the kept point explains it nearly as well).
// Owns nothing; its stack holds 151 scores.
#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

[[nodiscard]] bool fragmentAlongRay(const BallModel &ball, const Predictions &pred, int goodView, int goodBlob,
				    int fragView, int fragBlob, int colour, const Vec3i &start, const Vec3i *keep,
				    Vec3i *out, int *stretchSteps);

} // namespace mocapi::dsp::trk
