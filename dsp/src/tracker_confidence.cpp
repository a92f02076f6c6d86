// Confidence: each marker's estimated 3D error (tracker_confidence.hpp).
#include "tracker_confidence.hpp"

#include "dsp/vec.hpp"
#include "tracker_common.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int32_t kBasePxQ16 = 1 << 14;              // 1/4 px: a whole blob's centre under noise and compression
constexpr int32_t kOutlinePxQ16 = 1 << 15;           // 1/2 px: a fragment's outline against its circle
constexpr int kRimWellCoveredOctants = 6;            // of 8: fewer leave the centre less pinned down
constexpr int32_t kBoneSigmaMmQ16 = 5 << 16;         // learned bone length against the true one
constexpr int32_t kShoulderCentreErrMmQ16 = 5 << 16;   // peer shoulder's error, when on its width sphere
constexpr int32_t kRayOnlyMmQ16 = 30 << 16;          // depth leaning on the prediction
constexpr int32_t kMinCosQ16 = kOneQ16 / 4;          // incidence on a sphere: cos clamped here
constexpr int32_t kMinSinQ16 = kOneQ16 / 16;         // angle between lines of sight: sin clamped here
constexpr int64_t kMaxPxQ16 = int64_t{1} << 24;      // pixel uncertainties clamped (256 px)
constexpr int64_t kMaxErrMmQ16 = int64_t{4000} << 16;  // estimates clamped (beyond any use)
constexpr int32_t kFragmentStepMmQ16 = 2 << 16;      // tracker_fragment's step along the ray
constexpr int64_t kSizeSlackQ16 = 75366;             // round(1.15 * 2^16): blob radius over the expected one tolerated

int popcount8(uint8_t b)
{
	int n = 0;
	for (; b; b = static_cast<uint8_t>(b & (b - 1)))
		++n;
	return n;
}

// Pixel uncertainty of the locator of blob ref judged at p (see the header's model).
int64_t locatorPxQ16(const BallModel &ball, BlobRef ref, const Vec3Mm &p, bool usedRim, int32_t rPxQ16,
		     int32_t reprojPxQ16)
{
	const Blob &bl = ball.blob(ref);
	int32_t ratio = 0;
	const uint8_t bits = ball.judgeBlob(ref, p, &ratio);
	int64_t u = kBasePxQ16 + int64_t{reprojPxQ16};
	if (bl.rim.rQ16 > 0) {
		if (usedRim)
			u += int64_t{bl.rim.rmsQ16} * (popcount8(bl.rim.octants) >= kRimWellCoveredOctants ? 1 : 2);
		const int64_t du = clampDiff(int64_t{bl.rim.cxQ16} - bl.cxQ16);
		const int64_t dv = clampDiff(int64_t{bl.rim.cyQ16} - bl.cyQ16);
		const int64_t d = isqrt64(static_cast<uint64_t>(du * du + dv * dv));
		u += bits == 0 ? d : d / 8;
	}
	if (!usedRim && (bits & kBlobSmall))
		u += rPxQ16 / 2;
	return u < kMaxPxQ16 ? u : kMaxPxQ16;
}

// A blob larger than a ball at p would show (its radius times the learned segmentation scale,
// capped at 1, plus kSizeSlack; a smaller one may be hidden
// in part) puts the ball nearer its camera: the apparent radius scales as 1 / distance, so the
// depth its size implies differs from p's by distance * (1 - slack * expected / seen radius).
int64_t sizeDepthMmQ16(const BallModel &ball, BlobRef ref, const Vec3Mm &p, int32_t rPxQ16)
{
	const Blob &bl = ball.blob(ref);
	// Seen equal-area radius, q16: sqrt(area / pi) = sqrt(area * 2^32 * 20861 / 2^16) with
	// 20861 = round(2^16 / pi); area < 2^20 keeps the product below 2^52.
	const int64_t seen = isqrt64(static_cast<uint64_t>(bl.area) * 20861u << 16);
	// The learned segmentation scale, but never above the silhouette itself: a ball cannot
	// show more than pi r^2 beyond edge and blur slack, and a scale above 1 was learned from
	// something that is not a ball (a backdrop patch the tracker followed).
	const int32_t scale = ball.body().radiusScaleQ16[ref.colour] < kOneQ16 ? ball.body().radiusScaleQ16[ref.colour] : kOneQ16;
	const int64_t expected = (int64_t{rPxQ16} * scale) >> kQ16;
	const int64_t tolerated = (expected * kSizeSlackQ16) >> kQ16;
	if (seen <= tolerated || seen <= 0)
		return 0;
	const int64_t d = dist3(p, ball.views().ray[ref.view][ref.colour][ref.index].originMmQ16);
	return d - d * tolerated / seen;
}

// mm per pixel at p in view v (marker radius over its apparent radius), q16; 0 if not projectable.
int64_t mmPerPxQ16(const BallModel &ball, int v, int c, const Vec3Mm &p, int32_t *rPxQ16)
{
	const int32_t r = ball.cfg().markerRadiusMmQ16[c];
	*rPxQ16 = apparentRadiusPxQ16(ball.cam(v), p, r);
	if (*rPxQ16 <= 0)
		return 0;
	const int64_t m = (int64_t{r} << kQ16) / *rPxQ16;
	return m < kMaxPxQ16 ? m : kMaxPxQ16;
}

// sin of the angle at p between the lines of sight from the two origins, q16, clamped below.
int32_t sinBetweenQ16(const Vec3Mm &p, const Vec3Mm &o0, const Vec3Mm &o1)
{
	const int64_t ax = clampDiff(int64_t{p.x} - o0.x) >> kQ16, ay = clampDiff(int64_t{p.y} - o0.y) >> kQ16,
		      az = clampDiff(int64_t{p.z} - o0.z) >> kQ16;
	const int64_t bx = clampDiff(int64_t{p.x} - o1.x) >> kQ16, by = clampDiff(int64_t{p.y} - o1.y) >> kQ16,
		      bz = clampDiff(int64_t{p.z} - o1.z) >> kQ16;
	const int64_t cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
	const int64_t cross = isqrt64(static_cast<uint64_t>(cx * cx + cy * cy + cz * cz));
	const int64_t la = isqrt64(static_cast<uint64_t>(ax * ax + ay * ay + az * az));
	const int64_t lb = isqrt64(static_cast<uint64_t>(bx * bx + by * by + bz * bz));
	if (la == 0 || lb == 0)
		return kMinSinQ16;
	const int64_t s = (cross << kQ16) / (la * lb);
	return s < kMinSinQ16 ? kMinSinQ16 : static_cast<int32_t>(s > kOneQ16 ? kOneQ16 : s);
}

int64_t stereoErrMmQ16(const BallModel &ball, const Obs &o, int c, const Vec3Mm &p)
{
	const ViewBlobs &vb = ball.views();
	int64_t lat[2] = {0, 0};
	int32_t rPx[2] = {0, 0};
	int64_t mpp[2] = {0, 0};
	for (int v = 0; v < 2; ++v) {
		mpp[v] = mmPerPxQ16(ball, v, c, p, &rPx[v]);
		if (mpp[v] == 0)
			return kMaxErrMmQ16;
	}
	const int32_t s = sinBetweenQ16(p, vb.ray[0][c][o.blob[0]].originMmQ16, vb.ray[1][c][o.blob[1]].originMmQ16);
	const int64_t stretchQ16 = kOneQ16 + (int64_t{kOneQ16} << kQ16) / s;  // 1 + 1 / sin
	const int32_t radius = ball.cfg().markerRadiusMmQ16[c];
	if (o.fragment) {
		// The good view's ray holds the centre; the fragment's outline sets the depth.
		const int g = (o.rimViews & 1) ? 0 : 1, f = 1 - g;
		const int64_t lg = (locatorPxQ16(ball, {.view = g, .colour = c, .index = o.blob[g]}, p, true, rPx[g], 0) * mpp[g]) >> kQ16;
		const int64_t lf = (int64_t{kBasePxQ16 + kOutlinePxQ16} * mpp[f]) >> kQ16;
		int64_t e = lg + ((lf * (stretchQ16 - kOneQ16)) >> kQ16);
		e += int64_t{o.fragmentStretch} * kFragmentStepMmQ16 / 2 + radius / 4;
		return e;
	}
	for (int v = 0; v < 2; ++v) {
		const bool rim = (o.rimViews >> v) & 1;
		lat[v] = (locatorPxQ16(ball, {.view = v, .colour = c, .index = o.blob[v]}, p, rim, rPx[v], o.reprojPxQ16) * mpp[v]) >> kQ16;
	}
	int64_t e = int64_t{o.gapMmQ16} + ((((lat[0] + lat[1]) / 2) * stretchQ16) >> kQ16);
	if (o.splitArm >= 0) {
		// Each view's centre fitted to its own ball's arc at the depth's radius: the
		// fragment's outline term.
		e += radius / 4;
	} else {
		// A blob too large for this depth (whatever located it): a ghost pairing or a merge;
		// the depth its size implies weighs in at half.
		for (int v = 0; v < 2; ++v)
			e += sizeDepthMmQ16(ball, {.view = v, .colour = c, .index = o.blob[v]}, p, rPx[v]) / 2;
	}
	return e;
}

int64_t singleErrMmQ16(const BallModel &ball, const Obs &o, const Assignment &asg, int m, const PoseFrame &out)
{
	const int c = colourOf(m);
	const BlobRef ref{.view = o.view, .colour = c, .index = o.blob[o.view]};
	const Cand &cd = asg.best[m];
	int32_t rPx = 0;
	const int64_t mpp = mmPerPxQ16(ball, ref.view, c, cd.pMmQ16, &rPx);
	if (mpp == 0)
		return kMaxErrMmQ16;
	const RayQ &ray = ball.views().ray[ref.view][c][ref.index];
	const int64_t lat =
		(locatorPxQ16(ball, ref, cd.pMmQ16, ball.views().useRim[ref.view][c][ref.index], rPx, 0) * mpp) >> kQ16;
	// The sphere: a colour-1/2 marker's around its parent (same arm), a shoulder's around the
	// other shoulder. Its radial uncertainty, stretched along the ray by the incidence.
	const int centreM = c > 0 ? m - 1 : twinOf(m);
	const int64_t centreErr = c > 0 ? int64_t{out.markers[centreM].errMmQ16} : kShoulderCentreErrMmQ16;
	const Vec3Mm &centre = asg.best[centreM].pMmQ16;
	const int64_t nx = clampDiff(int64_t{cd.pMmQ16.x} - centre.x) >> kQ16;
	const int64_t ny = clampDiff(int64_t{cd.pMmQ16.y} - centre.y) >> kQ16;
	const int64_t nz = clampDiff(int64_t{cd.pMmQ16.z} - centre.z) >> kQ16;
	const int64_t n = isqrt64(static_cast<uint64_t>(nx * nx + ny * ny + nz * nz));
	int64_t cosQ16 = kMinCosQ16;
	if (n > 0) {
		int64_t dot = int64_t{ray.dirQ30.x} * nx + int64_t{ray.dirQ30.y} * ny + int64_t{ray.dirQ30.z} * nz;
		dot = dot < 0 ? -dot : dot;
		cosQ16 = (dot / n) >> (kQ30 - kQ16);
		cosQ16 = cosQ16 < kMinCosQ16 ? kMinCosQ16 : cosQ16;
	}
	int64_t e = lat + ((kBoneSigmaMmQ16 + centreErr) << kQ16) / cosQ16;
	e += sizeDepthMmQ16(ball, ref, cd.pMmQ16, rPx) / 2;
	if (cd.rayOnly)
		e += kRayOnlyMmQ16;
	return e;
}

// How far the distance between markers a and b misses the learned bone beyond its tolerance,
// mm q16; -1 when the bone is not learned or b was not seen this frame.
int64_t boneMissMmQ16(const BallModel &ball, const PoseFrame &out, int a, int b, int bone)
{
	const SampleStat &st = ball.body().bones[bone];
	if (!st.learned || !seenThisFrame(out.markers[b]))
		return -1;
	const TrackerConfig &cfg = ball.cfg();
	const int64_t len = st.valueQ16;
	int64_t tol = len * cfg.boneTolRatioQ16 >> kQ16;
	tol = tol > cfg.boneTolMinMmQ16 ? tol : cfg.boneTolMinMmQ16;
	const int64_t d = dist3(out.markers[a].posMmQ16, out.markers[b].posMmQ16);
	const int64_t miss = (d > len ? d - len : len - d) - tol;
	return miss > 0 ? miss : 0;
}

// The least miss of m's learned bones to its seen neighbours (both ends of its bones, the
// other shoulder for a shoulder), mm q16; -1 when no such bone is learned. A seen marker that
// misses every one is the likelier culprit of the inconsistency: that least miss joins its
// error. A marker agreeing with one neighbour (least miss 0) keeps its estimate, and its
// depth is checked by that bone.
int64_t leastBoneMissMmQ16(const BallModel &ball, const PoseFrame &out, int m)
{
	const int c = colourOf(m);
	int64_t least = -1;
	const auto take = [&](int64_t miss) {
		if (miss >= 0 && (least < 0 || miss < least))
			least = miss;
	};
	if (c > 0)
		take(boneMissMmQ16(ball, out, m, m - 1, boneOf(m)));
	if (c < 2)
		take(boneMissMmQ16(ball, out, m, m + 1, boneOf(m + 1)));
	if (c == 0)
		take(boneMissMmQ16(ball, out, m, twinOf(m), kBoneWidth));
	return least;
}

// How far a seen shoulder is beyond the reach of the farthest other marker placed this frame
// (seen or predicted), mm q16: the bones on the way (learned length plus tolerance, else the
// plausible maximum), plus the shoulder width for the other arm's markers, plus that marker's
// own estimated error. A shoulder out of its own hand's reach is a
// ghost pairing (two shoulders' rays crossing behind the actor) or a wrong depth: shoulders
// are the weakest located markers (small, often one view or a crescent), so the shoulder
// takes the miss, not the limb marker.
int64_t shoulderReachMmQ16(const BallModel &ball, const PoseFrame &out, int s)
{
	const BodyModel &body = ball.body();
	const TrackerConfig &cfg = ball.cfg();
	const auto boneReach = [&](int bone, int32_t fallback) {
		const SampleStat &st = body.bones[bone];
		if (!st.learned)
			return int64_t{fallback};
		int64_t tol = int64_t{st.valueQ16} * cfg.boneTolRatioQ16 >> kQ16;
		tol = tol > cfg.boneTolMinMmQ16 ? tol : cfg.boneTolMinMmQ16;
		return st.valueQ16 + tol;
	};
	int64_t worst = 0;
	for (int m = 0; m < kNumMarkers; ++m) {
		const int c = colourOf(m);
		const MarkerEstimate &me = out.markers[m];
		if (m == s || me.status == TrackStatus::kMissing)
			continue;
		const int arm = armOf(m);
		int64_t reach = int64_t{me.errMmQ16} + (arm == armOf(s) ? 0 : boneReach(kBoneWidth, kTrackMaxWidthMmQ16));
		for (int k = 1; k <= c; ++k)
			reach += boneReach(boneOf(markerOf(arm, k)), kTrackMaxBoneMmQ16);
		const int64_t miss = int64_t{dist3(out.markers[s].posMmQ16, out.markers[m].posMmQ16)} - reach;
		worst = miss > worst ? miss : worst;
	}
	return worst;
}

} // namespace

void estimateErrors(const BallModel &ball, const Observations &obs, const Assignment &asg, const Predictions &pred,
		    const Tracks &tracks, uint64_t tUs, PoseFrame *out)
{
	// In marker order: a parent (same arm, one colour lower) is estimated before its child.
	for (int m = 0; m < kNumMarkers; ++m) {
		MarkerEstimate &me = out->markers[m];
		const Track &tr = tracks.track[m];
		const Cand &cd = asg.best[m];
		int64_t e = 0;
		if (me.status == TrackStatus::kMissing) {
			e = 0;
		} else if (me.status == TrackStatus::kPredicted) {
			const uint64_t since = tr.anchored && tUs > tr.anchorUs ? tUs - tr.anchorUs : 0;
			const uint64_t age = since < uint64_t{1} << 32 ? since : uint64_t{1} << 32;
			const int64_t speed = dist3(tr.velMmPerSQ16, Vec3Mm{});
			e = kPredBaseMmQ16 + speed * static_cast<int64_t>(age) / kUsPerS;
		} else {
			const Obs &o = obs.obs[colourOf(m)][asg.obs[m]];
			e = o.kind == kObsStereo ? stereoErrMmQ16(ball, o, colourOf(m), cd.pMmQ16)
						 : singleErrMmQ16(ball, o, asg, m, *out);
			// The reported position is the filtered one.
			e += dist3(me.posMmQ16, cd.pMmQ16);
		}
		me.errMmQ16 = sat32(e < kMaxErrMmQ16 ? e : kMaxErrMmQ16);
	}
	// Bone consistency, judged on the estimates above (all markers first, then the terms, so
	// the order of the markers does not matter).
	int64_t leastMiss[kNumMarkers], bone[kNumMarkers] = {};
	for (int m = 0; m < kNumMarkers; ++m) {
		leastMiss[m] = leastBoneMissMmQ16(ball, *out, m);
		bone[m] = seenThisFrame(out->markers[m]) && leastMiss[m] > 0 ? leastMiss[m] : 0;
	}
	for (int arm = 0; arm < 2; ++arm) {
		const int s = markerOf(arm, 0);
		bone[s] += seenThisFrame(out->markers[s]) ? shoulderReachMmQ16(ball, *out, s) : 0;
	}
	// A marker whose identity is weak (tracks, stage 8) may hold its twin's ball: its error
	// is then the distance to the twin, seen this frame or at its last firm position.
	int64_t ident[kNumMarkers] = {};
	for (int m = 0; m < kNumMarkers; ++m) {
		const int twin = twinOf(m);
		if (!seenThisFrame(out->markers[m]) || !tracks.track[m].identityWeak)
			continue;
		if (seenThisFrame(out->markers[twin]))
			ident[m] = dist3(out->markers[m].posMmQ16, out->markers[twin].posMmQ16);
		else if (tracks.track[twin].anchored)
			ident[m] = dist3(out->markers[m].posMmQ16, tracks.track[twin].anchorMmQ16);
	}
	// A seen marker against its own prediction: the excess beyond both bounds (header); a
	// partial stereo point with no prediction and no learned bone in tolerance to a seen
	// neighbour has nothing that checks its depth: the ball's diameter.
	int64_t track[kNumMarkers] = {};
	for (int m = 0; m < kNumMarkers; ++m) {
		const MarkerEstimate &me = out->markers[m];
		if (me.status != TrackStatus::kMeasured && me.status != TrackStatus::kSingleView)
			continue;
		if (!pred.has[m]) {
			const Obs &o = obs.obs[colourOf(m)][asg.obs[m]];
			if (o.kind == kObsStereo && o.partial && asg.best[m].awayFromAnchor && leastMiss[m] != 0)
				track[m] = int64_t{ball.cfg().markerRadiusMmQ16[colourOf(m)]} * 2;
			continue;
		}
		const int64_t miss = int64_t{dist3(me.posMmQ16, pred.posMmQ16[m])} - pred.errMmQ16[m] - me.errMmQ16;
		track[m] = miss > 0 ? miss : 0;
	}
	for (int m = 0; m < kNumMarkers; ++m) {
		const int64_t e = int64_t{out->markers[m].errMmQ16} + bone[m] + ident[m] + track[m];
		out->markers[m].errMmQ16 = sat32(e < kMaxErrMmQ16 ? e : kMaxErrMmQ16);
	}
}

} // namespace mocapi::dsp::trk
