// The fragment search (tracker_fragment.hpp).
#include "tracker_fragment.hpp"

#include "dsp/rim.hpp"
#include "dsp/vec.hpp"
#include "tracker_common.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int kFragmentSteps = 75;                  // +-150 mm along the ray in 2 mm steps
constexpr int64_t kFragmentStepMmQ16 = 2 << 16;
constexpr int64_t kFragmentOutTolQ16 = 81920;       // round(1.25 * 2^16) px: outline this far outside the circle (pixel edges, ray error)
constexpr int kFragmentMinPoints = 20;              // outline points (a fragment of about 5 x 5 px)
constexpr int kFragmentMaxStretchPred = 15;         // steps (30 mm) with a prediction to choose by
constexpr int kFragmentKeepBand = 12;               // score (three outline points) a kept point may trail the best
constexpr int kFragmentMaxStretch = 10;             // steps (20 mm) of equally good depths trusted without a prediction

} // namespace

// A fragment: a ball so hidden that its blob's rim no longer shows the ball's size (a forearm
// pointing at the camera leaves a sliver of the elbow ball). The other view's ray through a
// fitting rim holds the ball's centre; slide along it and keep the depth at which the circle
// the ball would make in the fragment's view runs along most of the fragment's outline with none of the
// outline outside it (occluder edges lie inside: they cost nothing). With keep (a point both
// views' rims gave) that explains the fragment nearly as well as the best depth, false: the
// caller keeps its point.
// Scaling: pixel positions q15_16 (< 2^27), squared differences < 2^55; t in mm q15_16.
bool fragmentAlongRay(const BallModel &ball, const Predictions &pred, BlobRef good, BlobRef frag, const Vec3Mm &start,
		      const Vec3Mm *keep, Vec3Mm *out, int *stretchSteps)
{
	const TrackerConfig &cfg = ball.cfg();
	const ViewBlobs &vb = ball.views();
	const int c = good.colour;
	const RayQ &ray = vb.ray[good.view][c][good.index];
	const int32_t goodRimQ16 = ball.blob(good).rim.rQ16;
	const Blob &bl = ball.blob(frag);
	const RimOutlineKept &ol = bl.outline;
	if (ol.count < kFragmentMinPoints)
		return false;  // a speck of a few pixels has no shape to place a ball by
	const int64_t t0 = rayParam(ray, start);
	int score[2 * kFragmentSteps + 1];
	int bestScore = -1;
	for (int k = -kFragmentSteps; k <= kFragmentSteps; ++k) {
		int &sc = score[k + kFragmentSteps];
		sc = -1;
		const Vec3Mm p = pointAt(ray, t0 + int64_t{k} * kFragmentStepMmQ16);
		if (!inVolume(cfg, p))
			continue;
		// The good view's rim measures the ball: its radius over the model's at this depth
		// corrects the model (lens, marker size) for the fragment's view.
		const int32_t rg = apparentRadiusPxQ16(ball.cam(good.view), p, cfg.markerRadiusMmQ16[c]);
		if (rg <= 0)
			continue;
		const int32_t scale = sat32((int64_t{goodRimQ16} << kQ16) / rg);
		sc = ball.outlineScore(frag, p, kFragmentOutTolQ16, scale);
		bestScore = sc > bestScore ? sc : bestScore;
	}
	if (bestScore < 0 || bestScore < ball.outlineAgreement(frag))
		return false;
	// A point the caller already has (two rims triangulated) that explains the fragment nearly as
	// well as the best depth stays: it is pinned by both views, the search only by one.
	if (keep) {
		const Vec3Mm q = closestOnRay(ray, *keep);
		const int32_t rg = apparentRadiusPxQ16(ball.cam(good.view), q, cfg.markerRadiusMmQ16[c]);
		if (inVolume(cfg, q) && rg > 0 &&
		    ball.outlineScore(frag, q, kFragmentOutTolQ16,
				      sat32((int64_t{goodRimQ16} << kQ16) / rg)) >= bestScore - kFragmentKeepBand)
			return false;
	}
	// A small fragment fits the circle over a stretch of depths (hugging its near or its far
	// side). Among the depths within one outline point of the best, take the one nearest this
	// colour's nearest prediction; without one, only a short stretch is trusted (its middle).
	int lo = kFragmentSteps, hi = -kFragmentSteps;
	for (int k = -kFragmentSteps; k <= kFragmentSteps; ++k) {
		if (score[k + kFragmentSteps] >= bestScore - 4) {
			lo = k < lo ? k : lo;
			hi = k > hi ? k : hi;
		}
	}
	const Vec3Mm mid = pointAt(ray, t0 + int64_t{(lo + hi) / 2} * kFragmentStepMmQ16);
	int predM = -1;
	int32_t predD = INT32_MAX;
	for (int arm = 0; arm < 2; ++arm) {
		const int m = markerOf(arm, c);
		if (pred.has[m] && dist3(pred.posMmQ16[m], mid) < predD) {
			predD = dist3(pred.posMmQ16[m], mid);
			predM = m;
		}
	}
	if (hi - lo > (predM < 0 ? kFragmentMaxStretch : kFragmentMaxStretchPred))
		return false;
	*stretchSteps = hi - lo;
	if (predM < 0) {
		*out = mid;
		return true;
	}
	int32_t bestD = INT32_MAX;
	Vec3Mm bestP = mid;
	for (int k = lo; k <= hi; ++k) {
		if (score[k + kFragmentSteps] < bestScore - 4)
			continue;
		const Vec3Mm p = pointAt(ray, t0 + int64_t{k} * kFragmentStepMmQ16);
		const int32_t d = dist3(p, pred.posMmQ16[predM]);
		if (d < bestD) {
			bestD = d;
			bestP = p;
		}
	}
	*out = bestP;
	return true;
}

} // namespace mocapi::dsp::trk
