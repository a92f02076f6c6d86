#pragma once
// Stage 1, per-view blob preparation.
// In: one view's DetectResult, its camera, the config (rim gates, elongation bound).
// Out: that view's part of ViewBlobs (blob pointers into the DetectResult, the ray through the
// rim centre where the rim is usable else through the centroid, the centroid ray, rim
// usability, depth-independent shape bits) and the view's TrackerDebug blob verdicts reset to
// those shape bits. Owns nothing: ViewBlobs is the façade's scratch.
#include "dsp/tracker.hpp"

namespace mocapi::dsp::trk {

void prepareView(const CameraQ &cam, const TrackerConfig &cfg, int view, const DetectResult &det, ViewBlobs *out,
		 TrackerDebug *debug);

} // namespace mocapi::dsp::trk
