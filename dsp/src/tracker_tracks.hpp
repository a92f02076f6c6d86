#pragma once
// Stage 8, tracks and filtering: each marker's constant-velocity prediction (damped beyond
// dampUs, dropped after predictUs unseen), and after the assignment its updated position,
// velocity and anchor (the last position with a depth of its own), One Euro filtered into the
// pose frame; an unexplained marker is reported predicted while its prediction lasts, then
// missing.
// In: the config, the frame time; after the assignment, the Observations and the Assignment
// (stages 3-6).
// Out: Predictions for this frame's stages; the PoseFrame's markers. Owns the Tracks (kept
// across frames by the façade): history and output filters.
#include <cstdint>

#include "dsp/tracker.hpp"

namespace mocapi::dsp::trk {

void resetTracks(const OneEuroParamsQ &params, Tracks *tracks);
void predict(const TrackerConfig &cfg, uint64_t tUs, Tracks *tracks, Predictions *pred);
// Whose ball a limb marker holds (Track::identityWeak), judged before updateTracks: a limb
// marker taken up without a prediction while its twin (same colour, other arm) has been seen
// before and has no prediction either, or holds its own identity weakly, was named by the anchor, midline or chain rules alone,
// and after a fast crossing those pick the twin's ball as readily as its own; it stays weak
// until the chain confirms it (a stereo point of its own, its parent measured and not weak, the
// learned bone between them within tolerance: a single view sits on its parent's bone sphere
// and would confirm any ball) or its twin is measured, not weak, elsewhere this frame. A hand
// that takes a ball lying within its twin's prediction error of the twin's prediction is weak
// too (hands crossing: either track explains that ball). The confidence
// (stage 10) counts a weak marker's error as if it held its twin's ball.
void updateIdentity(const TrackerConfig &cfg, const BodyModel &body, const Observations &obs, const Assignment &asg,
		    const Predictions &pred, Tracks *tracks);
void updateTracks(const Assignment &asg, const Predictions &pred, uint64_t tUs, Tracks *tracks, PoseFrame *out);

} // namespace mocapi::dsp::trk
