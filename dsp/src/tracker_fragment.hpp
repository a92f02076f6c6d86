#pragma once
// Stage 4, the fragment search: a ball hidden down to a sliver in one view, placed on the other
// view's ray through a fitting rim at the depth where the circle the ball would make in the
// sliver's view runs along the sliver's outline.
// In: the ball model (stage 2) for cameras, blobs and outline scores; this frame's predictions
// (to choose among equally good depths); the good blob and the fragment (BlobRefs of one
// colour in the two views), a start point on the ray and optionally a point to keep (both
// rims' triangulation).
// Out: true, the ball's centre and the stretch of depths (2 mm steps) that explain the
// fragment within one outline point of the best, or false (no depth explains the fragment,
// the stretch of good depths is too long to trust, or the kept point explains it nearly as
// well).
// Owns nothing; its stack holds 151 scores.
#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

// good and frag name one colour's blobs in the two views.
[[nodiscard]] bool fragmentAlongRay(const BallModel &ball, const Predictions &pred, BlobRef good, BlobRef frag,
				    const Vec3Mm &start, const Vec3Mm *keep, Vec3Mm *out, int *stretchSteps);

} // namespace mocapi::dsp::trk
