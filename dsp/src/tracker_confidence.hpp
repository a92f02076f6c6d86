#pragma once
// Stage 10, confidence: each reported marker's estimated 3D error (MarkerEstimate::errMmQ16),
// from what the stages knew when they located it.
// In: the ball model (stage 2: cameras, blobs, rims, verdicts at a depth), the Observations
// and the Assignment (stages 3-6), this frame's Predictions (stage "tracks: predict"), the Tracks after their update (stage 8) and the frame time.
// Out: errMmQ16 of every marker of the PoseFrame (the poses CSV's M_err; seenThisFrame in
// pose.hpp withholds ok = 1 beyond kTrustedErrMmQ16). Owns nothing.
//
// The model, per marker (lengths mm, pixel errors px):
//  - each view v that located the marker contributes a pixel uncertainty u_v:
//      kBasePx (segmentation edge noise, blur, compression)
//    + the rim rms when the rim located it (the fit's own scatter, doubled for a rim with
//      fewer than six of eight octants covered),
//    + the distance between the blob's rim centre and its centroid, in full where the blob
//      looks like a whole ball at the chosen depth (area and box as expected, not clipped:
//      there both locators should agree and one of them is wrong), an eighth where it looks
//      partial (the centroid is expected to move),
//    + half the apparent radius for a partial blob located by its centroid (its centroid's bias),
//    + the pairing's mean reprojection error;
//    times mm per px at the marker (marker radius / apparent radius, geometry.hpp);
//  - stereo: ray gap + (l_0 + l_1) / 2 * (1 + 1 / sin theta), theta the angle between the two
//    views' lines of sight to the point (a shallow angle stretches every lateral error along
//    the depth); a fragment adds half its stretch of equally good depths and a quarter of
//    the ball's radius (its depth rests on one view's outline); one ball of a split merged
//    blob adds a quarter of the ball's radius too (each view's centre rests on the arc of its
//    own rim, fitted at the radius its depth gives); a view whose blob is larger than a ball at the point would
//    show (by more than 15 %) adds half the depth difference its size implies (a ghost
//    pairing of two unrelated blobs, a backdrop patch, a merge);
//  - single view on a bone sphere: the lateral error plus (kBoneSigmaMm + the parent's error)
//    / cos of the incidence on the sphere (grazing incidence stretches the sphere's radial
//    uncertainty along the ray, cos clamped at 1/4); the depth leaning on the prediction adds
//    kRayOnlyMm, a blob too large for the depth the same size term as for stereo;
//  - predicted: kPredBaseMm + speed * time since the last position with its own depth;
//  - then, once bone lengths are learned, a seen marker that misses the learned length (beyond
//    the bone tolerance) to every seen neighbour (both ends of its bones, the other shoulder
//    for a shoulder) adds the least of those misses: a ghost pairing or a wrong depth breaks
//    the skeleton, and the marker agreeing with no neighbour is the likelier culprit;
//  - a seen shoulder farther from any other marker placed this frame (seen or predicted) than
//    the actor's reach (the bones on the way, learned length plus tolerance or the plausible
//    maximum, plus the shoulder width to the other arm, plus that marker's own estimate) adds
//    the largest such miss: a ghost pairing of the two shoulders' rays crossing about 1 m
//    behind the actor breaks every reach at once, and the shoulder is the weaker located;
//  - a limb marker whose identity is weak (Track::identityWeak: taken up while its twin was
//    lost too, not yet confirmed by its chain or its twin; tracker_tracks.hpp) adds its
//    distance to the twin (seen this frame, else the twin's last firm position): the error
//    it has if it holds the twin's ball.
//  - a seen marker that had a prediction this frame and lies farther from it than the
//    prediction's own error (kPredBaseMm + speed x time since its last own depth) plus the
//    marker's estimate adds the excess: the measurement and the track disagree beyond both
//    bounds, and the measurement is the one that may hold another ball (the twin's glove, a
//    sliver of the backdrop patch) or a wrong depth, where the track's position was firm;
//  - a partial stereo point (rims of partial blobs, a fragment) taken up without a prediction,
//    farther than 50 mm from its track's last anchor (Cand::awayFromAnchor) and holding no
//    learned bone to a seen neighbour within tolerance, adds the ball's diameter: nothing
//    checks its depth (a rim on the wrong arc, a sliver paired with the wrong blob before
//    anything is learned).
// Constants were set on rendered takes (hostile and clean; dsp/README.md states how often the
// estimate covers the true error of markers reported ok = 1).
//
// Scaling and overflow: pixel uncertainties px q15_16 below 2^24 (clamped), mm per px q15_16
// below 2^24, their product in int64 shifted back to mm q15_16; the sine from integer mm
// vectors (|a x b| < 2^46 before the root); sums saturate to int32 (sat32).
#include <cstdint>

#include "dsp/tracker.hpp"
#include "tracker_ball.hpp"

namespace mocapi::dsp::trk {

void estimateErrors(const BallModel &ball, const Observations &obs, const Assignment &asg, const Predictions &pred,
		    const Tracks &tracks, uint64_t tUs, PoseFrame *out);

} // namespace mocapi::dsp::trk
