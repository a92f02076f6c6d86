// The merged-blob split (tracker_merged.hpp).
#include "tracker_merged.hpp"

#include "dsp/vec.hpp"
#include "tracker_common.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int64_t kSplitLoneShareQ16 = 98304;       // round(1.5 * 2^16): one ball's blob this large holds two

// One of two same-colour balls in a merged blob: fixedRadiusCentre from its prediction, the
// other ball's predicted circle (when tracked) claiming the points nearer it.
bool ballInMerged(const BallModel &ball, const Predictions &pred, BlobRef ref, int arm, int32_t *uOut, int32_t *vOut)
{
	const int v = ref.view, c = ref.colour;
	const TrackerConfig &cfg = ball.cfg();
	const BodyModel &body = ball.body();
	const int m = markerOf(arm, c), other = twinOf(m);
	int32_t u[2] = {}, w[2] = {};
	int64_t rs[2] = {};
	const int ms[2] = {m, other};
	const bool hasOther = pred.has[other];
	for (int k = 0; k < (hasOther ? 2 : 1); ++k) {
		if (!projectPoint(ball.cam(v), pred.posMmQ16[ms[k]], &u[k], &w[k]))
			return false;
		const int32_t r0 = apparentRadiusPxQ16(ball.cam(v), pred.posMmQ16[ms[k]], cfg.markerRadiusMmQ16[c]);
		if (r0 <= 0)
			return false;
		rs[k] = roundShift(int64_t{r0} * body.radiusScaleQ16[c], kQ16);
	}
	return ball.fixedRadiusCentre(ref, rs[0], u[0], w[0], u[1], w[1], rs[1], uOut, vOut);
}

} // namespace

// Two balls of one colour touching in a view make one blob (hands clasped, arms crossed). Each
// still shows an arc of its own rim: with both tracks predicted, each ball's centre in each
// view is fitted to the outline points nearer its own predicted circle than the other's, at
// the radius its depth gives; the two centres are triangulated. Only balls already tracked are
// split: both predicted in one blob, or one predicted in a blob far too large for one ball.
void splitMerged(const BallModel &ball, const Predictions &pred, int c, Obs *obs, int *numObs)
{
	const TrackerConfig &cfg = ball.cfg();
	const ViewBlobs &vb = ball.views();
	const BodyModel &body = ball.body();
	if (!pred.has[markerOf(0, c)] && !pred.has[markerOf(1, c)])
		return;
	// The blob holding each arm's predicted ball, per view; a split only where both arms' balls
	// fall in one blob of a view.
	int8_t in[2][2] = {{-1, -1}, {-1, -1}};  // [view][arm]
	for (int v = 0; v < 2; ++v) {
		for (int arm = 0; arm < 2; ++arm) {
			int32_t u = 0, w = 0;
			const int m = markerOf(arm, c);
			if (!pred.has[m] || !projectPoint(ball.cam(v), pred.posMmQ16[m], &u, &w))
				continue;
			for (int b = 0; b < kBlobsPerClass; ++b) {
				const Blob *bl = vb.blob[v][c][b];
				if (bl && u >= (int32_t{bl->x0} << kQ16) && u <= (int32_t{bl->x1} << kQ16) &&
				    w >= (int32_t{bl->y0} << kQ16) && w <= (int32_t{bl->y1} << kQ16))
					in[v][arm] = static_cast<int8_t>(b);
			}
		}
	}
	// Merged where both predicted balls fall in one blob; with one track lost, where the one
	// predicted ball's blob is far too large for a single ball (the other is in it too).
	bool shared[2];
	for (int v = 0; v < 2; ++v) {
		shared[v] = in[v][0] >= 0 && in[v][0] == in[v][1];
		for (int arm = 0; arm < 2 && !shared[v]; ++arm) {
			const int m = markerOf(arm, c);
			int32_t ratio = 0;
			shared[v] = pred.has[m] && !pred.has[twinOf(m)] && in[v][arm] >= 0 &&
				    (ball.judgeBlob({.view = v, .colour = c, .index = in[v][arm]}, pred.posMmQ16[m], &ratio) & kBlobLarge) &&
				    int64_t{ratio} * kOneQ16 > int64_t{body.areaScaleQ16[c]} * kSplitLoneShareQ16;
		}
	}
	if (!shared[0] && !shared[1])
		return;
	for (int arm = 0; arm < 2; ++arm) {
		const int m = markerOf(arm, c);
		if (!pred.has[m] || in[0][arm] < 0 || in[1][arm] < 0)
			continue;
		int32_t cu[2], cv[2];
		RayQ rr[2];
		bool ok = true;
		for (int v = 0; v < 2 && ok; ++v) {
			const int b = in[v][arm];
			if (shared[v]) {
				ok = ballInMerged(ball, pred, {.view = v, .colour = c, .index = b}, arm, &cu[v], &cv[v]);
				rr[v] = pixelRay(ball.cam(v), cu[v], cv[v]);
			} else {
				rr[v] = vb.ray[v][c][b];  // its own blob in this view
			}
		}
		if (!ok)
			continue;
		const TriangulationQ t = triangulate(rr[0], rr[1]);
		if (!t.valid || t.gapMmQ16 > cfg.maxRayGapMmQ16 || !inVolume(cfg, t.pointMmQ16) ||
		    dist3(t.pointMmQ16, pred.posMmQ16[m]) > kFragmentPredGateMmQ16)
			continue;
		Obs &o = obs[(*numObs)++];
		o = Obs{};
		o.kind = kObsStereo;
		o.blob[0] = in[0][arm];
		o.blob[1] = in[1][arm];
		o.pMmQ16 = t.pointMmQ16;
		o.gapMmQ16 = t.gapMmQ16;
		o.partial = true;
		o.splitArm = static_cast<int8_t>(arm);  // steers the track (joined hands move), learns no bone
		o.lbQ16 = sat32(int64_t{t.gapMmQ16} + cfg.partialPenaltyMmQ16);
	}
}

} // namespace mocapi::dsp::trk
