// Stereo pairing (tracker_stereo.hpp).
#include "tracker_stereo.hpp"

#include "dsp/vec.hpp"
#include "tracker_common.hpp"
#include "tracker_fragment.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int64_t kMergeHintQ16 = 85197;  // round(1.3 * 2^16): the larger of two disagreeing views is a merge
constexpr int32_t kRefitGapMmQ16 = 2 << 16;         // mm: a refit may always bring the ray gap to this
constexpr int64_t kFragmentMaxShareQ16 = 45875;     // round(0.7 * 2^16): a blob below this share of a whole ball
constexpr int64_t kRimAgreeQ16 = 5243;             // round(0.08 * 2^16): rims of one ball differing more disagree

} // namespace

// Every stereo pairing (i, j) of the colour's blobs, then every blob usable alone.
int pairColour(const BallModel &ball, const Predictions &pred, int c, Obs *obs, TrackerDebug *debug)
{
	const TrackerConfig &cfg = ball.cfg();
	const ViewBlobs &vb = ball.views();
	const BodyModel &body = ball.body();
	int n = 0;
	obs[n++] = Obs{kObsNone, 0, {-1, -1}, {}, 0, 0, cfg.missPenaltyMmQ16};
	for (int i = 0; i < kBlobsPerClass; ++i) {
		for (int j = 0; j < kBlobsPerClass; ++j) {
			PairVerdict &verdict = debug->pair[c][i][j];
			debug->pairGapMmQ16[c][i][j] = 0;
			verdict = PairVerdict::kAbsent;
			if (!vb.blob[0][c][i] || !vb.blob[1][c][j])
				continue;
			// Rim centres where the rims are clean; a rim whose radius does not fit the
			// triangulated depth falls back to its centroid (then judged by area and box).
			bool rim[2] = {vb.useRim[0][c][i], vb.useRim[1][c][j]};
			int32_t refU[2] = {}, refV[2] = {};  // refitted centres of bitten rims
			bool hasRef[2] = {false, false};
			TriangulationQ t = triangulate(vb.ray[0][c][i], vb.ray[1][c][j]);
			for (int pass = 0; pass < 2 && t.valid && (rim[0] || rim[1]); ++pass) {
				bool changed = false;
				for (int v = 0; v < 2; ++v) {
					const int bi = v == 0 ? i : j;
					if (rim[v] && !ball.rimFits({.view = v, .colour = c, .index = bi}, t.pointMmQ16)) {
						rim[v] = false;
						changed = true;
					}
				}
				if (!changed)
					break;
				t = triangulate(rim[0] ? vb.ray[0][c][i] : vb.centroidRay[0][c][i],
						rim[1] ? vb.ray[1][c][j] : vb.centroidRay[1][c][j]);
			}
			// Both views' rims measure the same ball: their radii over the model's agree within a
			// few per cent on whole balls. A clear disagreement where the blob farther from the
			// learned size is also short of area or box may be a bite whose fit hugs a short arc
			// and the occluder's edge (still within rimFits' tolerance): that view is tried as a
			// fragment below, and keeps its rim when no depth along the other ray explains it or
			// the two rims' point explains it nearly as well as the best depth.
			int doubt = -1;
			if (t.valid && rim[0] && rim[1]) {
				int64_t s[2] = {};
				for (int v = 0; v < 2; ++v) {
					const int32_t r0 = apparentRadiusPxQ16(ball.cam(v), t.pointMmQ16, cfg.markerRadiusMmQ16[c]);
					const RimCircle &rc = vb.blob[v][c][v == 0 ? i : j]->rim;
					s[v] = r0 > 0 ? (int64_t{rc.rQ16} << kQ16) / r0 : 0;  // < 2^40
				}
				const int64_t lo = s[0] < s[1] ? s[0] : s[1];
				const int64_t hi = s[0] < s[1] ? s[1] : s[0];
				const int odd = abs64(s[0] - body.radiusScaleQ16[c]) > abs64(s[1] - body.radiusScaleQ16[c]) ? 0 : 1;
				int32_t ratio = 0;
				if (lo > 0 && hi * kOneQ16 > lo * (kOneQ16 + kRimAgreeQ16) &&
				    (ball.judgeBlob({.view = odd, .colour = c, .index = odd == 0 ? i : j}, t.pointMmQ16, &ratio) & kBlobSmall))
					doubt = odd;
			}
			// A bitten disc's free rim fit leans with its short arc: refit its centre at the
			// radius the depth gives, then triangulate again.
			if (t.valid && (rim[0] || rim[1])) {
				RayQ rr[2] = {rim[0] ? vb.ray[0][c][i] : vb.centroidRay[0][c][i],
					      rim[1] ? vb.ray[1][c][j] : vb.centroidRay[1][c][j]};
				bool refined = false;
				for (int v = 0; v < 2; ++v) {
					const int bi = v == 0 ? i : j;
					int32_t ratio = 0;
					if (!rim[v] || !(ball.judgeBlob({.view = v, .colour = c, .index = bi}, t.pointMmQ16, &ratio) & kBlobSmall))
						continue;
					const int32_t r0 = apparentRadiusPxQ16(ball.cam(v), t.pointMmQ16, cfg.markerRadiusMmQ16[c]);
					const RimCircle &rc = vb.blob[v][c][bi]->rim;
					int32_t u = 0, w = 0;
					if (r0 > 0 && ball.fixedRadiusCentre({.view = v, .colour = c, .index = bi}, roundShift(int64_t{r0} * body.radiusScaleQ16[c], kQ16),
									rc.cxQ16, rc.cyQ16, 0, 0, 0, &u, &w)) {
						refU[v] = u;
						refV[v] = w;
						hasRef[v] = true;
						rr[v] = pixelRay(ball.cam(v), u, w);
						refined = true;
					}
				}
				// Kept only when the two rays agree at least as well as before (a refit that
				// pulls them apart fitted the wrong arc).
				const TriangulationQ t2 = refined ? triangulate(rr[0], rr[1]) : t;
				if (refined && t2.valid && t2.gapMmQ16 <= (t.gapMmQ16 > kRefitGapMmQ16 ? t.gapMmQ16 : kRefitGapMmQ16)) {
					t = t2;
				} else {
					hasRef[0] = hasRef[1] = false;
				}
			}
			// One rim fits, the other blob is a fragment of the ball (or its rim is in doubt):
			// place the ball on the good view's ray by the fragment's outline.
			bool fragment[2] = {false, false};
			int stretch = 0;
			const int fv = rim[0] != rim[1] ? (rim[0] ? 1 : 0) : doubt;
			if (t.valid && fv >= 0) {
				const int f = fv, g = 1 - f;
				const BlobRef good{.view = g, .colour = c, .index = g == 0 ? i : j};
				const BlobRef frag{.view = f, .colour = c, .index = f == 0 ? i : j};
				int32_t ratio = 0;
				Vec3Mm p;
				// Smaller than a whole ball at this depth, and not merged or clipped.
				const uint8_t bits = ball.judgeBlob(frag, t.pointMmQ16, &ratio);
				const bool smaller = int64_t{ratio} * kOneQ16 < int64_t{body.areaScaleQ16[c]} * kFragmentMaxShareQ16;
				if (!(bits & (kBlobLarge | kBlobBorder)) && (smaller || (bits & kBlobSmall)) &&
				    fragmentAlongRay(ball, pred, good, frag, t.pointMmQ16, doubt >= 0 ? &t.pointMmQ16 : nullptr, &p, &stretch)) {
					fragment[f] = true;
					rim[f] = false;
					hasRef[f] = false;
					t.pointMmQ16 = p;
					t.gapMmQ16 = 0;
				}
			}
			debug->pairGapMmQ16[c][i][j] = t.gapMmQ16;
			if (!t.valid) {
				verdict = PairVerdict::kNoPoint;
				continue;
			}
			if (t.gapMmQ16 > cfg.maxRayGapMmQ16) {
				verdict = PairVerdict::kGap;
				continue;
			}
			if (!inVolume(cfg, t.pointMmQ16)) {
				verdict = PairVerdict::kVolume;
				continue;
			}
			int32_t ra = 0, rb = 0;
			uint8_t ba = ball.judgeBlob({.view = 0, .colour = c, .index = i}, t.pointMmQ16, &ra);
			uint8_t bb = ball.judgeBlob({.view = 1, .colour = c, .index = j}, t.pointMmQ16, &rb);
			// One marker seen from two sides shows the same relative size in both views; a
			// clear disagreement means a bite (the smaller) or a merge (the larger, if big).
			const int64_t rmin = ra < rb ? ra : rb;
			const int64_t rmax = ra < rb ? rb : ra;
			if (rmin * 4 < rmax * 3) {
				const bool largeIsMerge = (rmax << kQ16) / body.areaScaleQ16[c] > kMergeHintQ16;
				uint8_t &victim = (ra < rb) != largeIsMerge ? ba : bb;
				victim = static_cast<uint8_t>(victim | (largeIsMerge ? kBlobLarge : kBlobSmall));
			}
			debug->areaRatioQ16[0][c][i] = ra;
			debug->areaRatioQ16[1][c][j] = rb;
			debug->blobBits[0][c][i] |= ba;
			debug->blobBits[1][c][j] |= bb;
			const int64_t scale = body.areaScaleQ16[c] < kOneQ16 ? body.areaScaleQ16[c] : kOneQ16;
			if (!rim[0] && !rim[1] && !fragment[0] && !fragment[1] && rmin * kOneQ16 > scale * cfg.ghostAreaRatioQ16) {
				// Both blobs too large for the depth (TrackerConfig::ghostAreaRatioQ16): the
				// depth is too far for either, as where two different balls' rays cross.
				verdict = PairVerdict::kBlobShape;
				continue;
			}
			// A fitting rim vouches for its blob whatever its area or box; a centroid only for
			// a whole, unclipped disc.
			if ((!rim[0] && !fragment[0] && ba) || (!rim[1] && !fragment[1] && bb)) {
				verdict = PairVerdict::kBlobShape;
				continue;
			}
			const bool partial = (rim[0] && ba) || (rim[1] && bb) || fragment[0] || fragment[1];
			const Vec3Mm pt = t.pointMmQ16;
			const int32_t gap = t.gapMmQ16;
			const Blob *bls[2] = {vb.blob[0][c][i], vb.blob[1][c][j]};
			int32_t cu[2], cv[2];
			for (int v = 0; v < 2; ++v) {
				cu[v] = hasRef[v] ? refU[v] : (rim[v] ? bls[v]->rim.cxQ16 : bls[v]->cxQ16);
				cv[v] = hasRef[v] ? refV[v] : (rim[v] ? bls[v]->rim.cyQ16 : bls[v]->cyQ16);
			}
			int64_t err = 0;
			bool ok = true;
			for (int v = 0; v < 2 && ok; ++v) {
				int32_t u = 0, w = 0;
				ok = projectPoint(ball.cam(v), pt, &u, &w);
				if (fragment[v])
					continue;  // on its circle by construction; its centroid is no centre
				const int64_t du = clampDiff(int64_t{u} - cu[v]);
				const int64_t dv = clampDiff(int64_t{w} - cv[v]);
				err += isqrt64(static_cast<uint64_t>(du * du + dv * dv));
			}
			err /= 2;
			if (!ok || err > cfg.maxReprojPxQ16) {
				verdict = PairVerdict::kReproj;
				continue;
			}
			verdict = partial ? PairVerdict::kPartial : PairVerdict::kOk;
			Obs &o = obs[n++];
			o.kind = kObsStereo;
			o.view = 0;
			o.blob[0] = static_cast<int8_t>(i);
			o.blob[1] = static_cast<int8_t>(j);
			o.pMmQ16 = pt;
			o.gapMmQ16 = gap;
			o.reprojPxQ16 = static_cast<int32_t>(err);
			o.partial = partial;
			o.fragment = fragment[0] || fragment[1];
			o.rimViews = static_cast<uint8_t>((rim[0] || hasRef[0] ? 1 : 0) | (rim[1] || hasRef[1] ? 2 : 0));
			o.fragmentStretch = static_cast<uint8_t>(stretch);
			o.lbQ16 = partial ? sat32(int64_t{gap} + cfg.partialPenaltyMmQ16) : gap;
		}
	}
	for (int v = 0; v < 2; ++v) {
		for (int b = 0; b < kBlobsPerClass; ++b) {
			if (!vb.blob[v][c][b] || (vb.shapeBits[v][c][b] && !vb.useRim[v][c][b]))
				continue;
			Obs &o = obs[n++];
			o = Obs{};
			o.kind = kObsSingle;
			o.view = static_cast<uint8_t>(v);
			o.blob[v] = static_cast<int8_t>(b);
			o.lbQ16 = cfg.singlePenaltyMmQ16;
		}
	}
	return n;
}

} // namespace mocapi::dsp::trk
