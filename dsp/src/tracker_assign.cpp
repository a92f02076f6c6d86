// The assignment (tracker_assign.hpp).
#include "tracker_assign.hpp"

#include "dsp/vec.hpp"
#include "tracker_body.hpp"
#include "tracker_common.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int64_t kGrazeCosQ16 = 22938;   // round(0.35 * 2^16): below, the sphere depth is weak
constexpr int32_t kCorroborateTolQ16 = 98304;       // round(1.5 * 2^16) px: a sphere point is a few mm off
constexpr int64_t kHugeCost = int64_t{1} << 60;
constexpr uint64_t kAnchorIdentityUs = 500000;  // a lost limb marker's last firm position names it this long

// The branch and bound over one frame's observations; holds references to its inputs only.
class Assigner {
public:
	Assigner(const BallModel &ball, const Predictions &pred, const Observations &obs, const BodyModel &body,
		 const Tracks &tracks, uint64_t nowUs, Assignment *out, TrackerDebug *debug)
		: ball_(ball), cfg_(ball.cfg()), vb_(ball.views()), pred_(pred), obs_(obs), body_(body), tracks_(tracks),
		  nowUs_(nowUs), out_(out), debug_(debug)
	{
	}
	void search();

private:
	// Cost of explaining marker m with obs o; false when the explanation is impossible.
	[[nodiscard]] bool evalMarker(int m, const Obs &o, const Cand *parent, const Cand *peer, Cand *out,
				      int64_t *cost) const;
	[[nodiscard]] bool evalColour(int colour, const Hyp &h, const Cand *parents, Cand *out, int64_t *cost) const;
	[[nodiscard]] bool claimsTwin(int colour, const Cand *out) const;
	[[nodiscard]] bool withinReach(int m, const Vec3Mm &p) const;
	[[nodiscard]] bool singlePoint(int m, const RayQ &ray, const Cand *centre, int32_t radiusMmQ16, Vec3Mm *out,
				       bool *rayOnly, bool *depthPredicted) const;

	const BallModel &ball_;
	const TrackerConfig &cfg_;
	const ViewBlobs &vb_;
	const Predictions &pred_;
	const Observations &obs_;
	const BodyModel &body_;
	const Tracks &tracks_;
	uint64_t nowUs_;
	Assignment *out_;
	TrackerDebug *debug_;
};

// The actor's reachable volume (TrackerConfig::shoulderRoamMmQ16): around the arm's own shoulder home
// when learned, else around the other shoulder's; anywhere while neither is learned.
bool Assigner::withinReach(int m, const Vec3Mm &p) const
{
	const int arm = armOf(m), c = colourOf(m);
	const ShoulderHome &own = body_.home[arm];
	const ShoulderHome &other = body_.home[1 - arm];
	if ((!own.learned && !other.learned) || cfg_.shoulderRoamMmQ16 <= 0)
		return true;
	int64_t reach = cfg_.shoulderRoamMmQ16;
	for (int k = 1; k <= c; ++k) {
		const SampleStat &b = body_.bones[boneOf(markerOf(arm, k))];
		reach += b.learned ? int64_t{b.valueQ16} + boneTol(body_, cfg_, boneOf(markerOf(arm, k))) : kTrackMaxBoneMmQ16;
	}
	if (own.learned)
		return dist3(p, own.posMmQ16) <= reach;
	return dist3(p, other.posMmQ16) <= reach + kTrackMaxWidthMmQ16;
}

bool Assigner::singlePoint(int m, const RayQ &ray, const Cand *centre, int32_t radiusMmQ16, Vec3Mm *out,
			  bool *rayOnly, bool *depthPredicted) const
{
	*rayOnly = false;
	*depthPredicted = false;
	if (centre) {
		Vec3Mm pts[2];
		const int n = raySphere(ray, centre->pMmQ16, radiusMmQ16, pts);
		Vec3Mm p;
		if (n == 1) {
			p = pts[0];
		} else if (n == 2) {
			if (!pred_.has[m])
				return false;  // two depths and nothing to choose by
			p = dist3(pts[0], pred_.posMmQ16[m]) <= dist3(pts[1], pred_.posMmQ16[m]) ? pts[0] : pts[1];
		} else {
			// The ray misses the sphere: accept the nearest ray point when it misses only slightly.
			p = closestOnRay(ray, centre->pMmQ16);
			if (abs64(int64_t{dist3(p, centre->pMmQ16)} - radiusMmQ16) > cfg_.sphereSlackMmQ16)
				return false;
		}
		// Depth along the ray is ill-conditioned where the ray grazes the sphere: there, blend
		// towards the prediction's depth. cos = |d . (p - c)| / R, mm q16 over mm q16 -> q16.
		if (pred_.has[m] && radiusMmQ16 > 0) {
			const int64_t dx = clampDiff(int64_t{p.x} - centre->pMmQ16.x);
			const int64_t dy = clampDiff(int64_t{p.y} - centre->pMmQ16.y);
			const int64_t dz = clampDiff(int64_t{p.z} - centre->pMmQ16.z);
			const int64_t along = abs64(roundShift(dx * ray.dirQ30.x + dy * ray.dirQ30.y + dz * ray.dirQ30.z, kQ30));
			const int64_t cosQ16 = (along << kQ16) / radiusMmQ16;
			if (cosQ16 < kGrazeCosQ16) {
				const Vec3Mm q = closestOnRay(ray, pred_.posMmQ16[m]);
				const int64_t w = (cosQ16 << kQ16) / kGrazeCosQ16;  // q16 weight of the sphere point
				*rayOnly = true;  // weak depth: must not anchor the track or its velocity
				p = {sat32(q.x + roundShift((int64_t{p.x} - q.x) * w, kQ16)),
				     sat32(q.y + roundShift((int64_t{p.y} - q.y) * w, kQ16)),
				     sat32(q.z + roundShift((int64_t{p.z} - q.z) * w, kQ16))};
			}
		}
		*out = p;
		return true;
	}
	// No sphere: the prediction places the point along the ray. Only briefly after a firm
	// position, since a ray-only estimate feeds the next prediction and would drift.
	if (!pred_.has[m] || nowUs_ - tracks_.track[m].anchorUs > cfg_.predictUs)
		return false;
	*out = closestOnRay(ray, pred_.posMmQ16[m]);
	*rayOnly = true;
	*depthPredicted = true;
	return true;
}

bool Assigner::evalMarker(int m, const Obs &o, const Cand *parent, const Cand *peer, Cand *out, int64_t *cost) const
{
	const int c = colourOf(m);
	const int arm = armOf(m);
	if (o.kind == kObsNone) {
		out->status = TrackStatus::kMissing;
		out->rayOnly = false;
		out->depthPredicted = false;
		out->pMmQ16 = {};
		out->reprojPxQ16 = 0;
		*cost = cfg_.missPenaltyMmQ16;
		return true;
	}
	if (o.splitArm >= 0 && o.splitArm != arm)
		return false;
	const bool parentOk = parent && parent->status != TrackStatus::kMissing;
	int64_t k = 0;
	if (o.kind == kObsStereo) {
		out->pMmQ16 = o.pMmQ16;
		out->rayOnly = o.fragment;  // a fragment's depth must not steer the track's velocity or anchor
		out->depthPredicted = false;
		out->status = TrackStatus::kMeasured;
		out->reprojPxQ16 = o.reprojPxQ16;
		k = o.partial ? int64_t{o.gapMmQ16} + cfg_.partialPenaltyMmQ16 : o.gapMmQ16;
	} else {
		const int b = o.blob[o.view];
		const Cand *centre = nullptr;
		int32_t radius = 0;
		if (c > 0 && parentOk && body_.bones[boneOf(m)].learned) {
			centre = parent;
			radius = body_.bones[boneOf(m)].valueQ16;
		} else if (c == 0 && peer && peer->status != TrackStatus::kMissing && body_.bones[kBoneWidth].learned) {
			centre = peer;
			radius = body_.bones[kBoneWidth].valueQ16;
		}
		if (!singlePoint(m, vb_.ray[o.view][c][b], centre, radius, &out->pMmQ16, &out->rayOnly,
				 &out->depthPredicted))
			return false;
		int32_t ratio = 0;
		const uint8_t bits = ball_.judgeBlob({.view = o.view, .colour = c, .index = b}, out->pMmQ16, &ratio);
		if (vb_.useRim[o.view][c][b] ? !ball_.rimFits({.view = o.view, .colour = c, .index = b}, out->pMmQ16) : bits != 0)
			return false;
		out->status = TrackStatus::kSingleView;
		// The other camera sees part of the ball (a sliver too small to pair) right where the
		// sphere puts it: measured by both views after all.
		if (!out->rayOnly) {
			const int w = 1 - o.view;
			for (int bo = 0; bo < kBlobsPerClass; ++bo) {
				if (vb_.blob[w][c][bo] && ball_.outlineScore({.view = w, .colour = c, .index = bo}, out->pMmQ16, kCorroborateTolQ16, 0) >= ball_.outlineAgreement({.view = w, .colour = c, .index = bo})) {
					out->status = TrackStatus::kMeasured;
					break;
				}
			}
		}
		out->reprojPxQ16 = 0;  // on the blob's ray by construction
		k = out->rayOnly ? 2 * int64_t{cfg_.singlePenaltyMmQ16} : cfg_.singlePenaltyMmQ16;
	}
	const Vec3Mm &p = out->pMmQ16;
	if (!inVolume(cfg_, p) || !withinReach(m, p))
		return false;
	if (pred_.has[m]) {
		const int32_t d = dist3(p, pred_.posMmQ16[m]);
		// A fragment's depth is the weakest measurement: it must also agree with the track.
		if (d > cfg_.predGateMmQ16 || (o.kind == kObsStereo && o.fragment && d > kFragmentPredGateMmQ16))
			return false;
		k += d / 2;
	} else if (tracks_.track[m].anchored && cfg_.reacqMmPerS[c] > 0 && nowUs_ >= tracks_.track[m].anchorUs) {
		// Lost, not forgotten: a candidate farther from the last firm position than the marker
		// could have moved is a ghost pairing or a stray blob. dt is capped at 100 s so that
		// speed (< 2^15 mm/s) << 16 times dt (< 2^27 us) stays below 2^58.
		uint64_t dt = nowUs_ - tracks_.track[m].anchorUs;
		if (dt > 100 * uint64_t{kUsPerS})
			dt = 100 * uint64_t{kUsPerS};
		const int64_t gate = cfg_.predGateMmQ16 +
				     (int64_t{cfg_.reacqMmPerS[c]} << kQ16) * static_cast<int64_t>(dt) / kUsPerS;
		if (dist3(p, tracks_.track[m].anchorMmQ16) > gate)
			return false;
	}
	if (c > 0 && parentOk) {
		const int32_t len = dist3(p, parent->pMmQ16);
		const int bi = boneOf(m);
		const int mirror = bi ^ 2;  // the same bone of the other arm (kBoneLUpper <-> kBoneRUpper, ...)
		const SampleStat &bone = body_.bones[bi];
		if (bone.learned) {
			const int64_t dev = abs64(int64_t{len} - bone.valueQ16);
			if (dev > boneTol(body_, cfg_, bi))
				return false;
			k += 2 * dev;
		} else if (body_.bones[mirror].learned) {
			// Arms are near symmetric: the other arm's bone, at twice the tolerance.
			const int64_t dev = abs64(int64_t{len} - body_.bones[mirror].valueQ16);
			if (dev > 2 * int64_t{boneTol(body_, cfg_, mirror)})
				return false;
			k += dev;
		} else {
			if (len < kTrackMinBoneMmQ16 || len > kTrackMaxBoneMmQ16)
				return false;
			if (!pred_.has[m])  // unknown identity: prefer the chain closest to a typical bone
				k += abs64(int64_t{len} - kTrackNominalBoneMmQ16) / 2;
		}
	} else if (c > 0 && !pred_.has[m]) {
		const Track &tr = tracks_.track[m];
		if (tr.anchored && nowUs_ >= tr.anchorUs && nowUs_ - tr.anchorUs <= kAnchorIdentityUs) {
			// No chain, lost a moment ago: its last firm position decides (hands that crossed
			// the midline stay on the side they went to).
			k += dist3(p, tr.anchorMmQ16) / 2;
		} else {
			// No chain and no recent history: side of the body midline decides.
			const int64_t side = (int64_t{p.x} - body_.midlineXMmQ16) * cfg_.leftSign;
			if ((arm == 0) != (side > 0))
				return false;
		}
	}
	*cost = k;
	return true;
}

bool Assigner::evalColour(int c, const Hyp &h, const Cand *parents, Cand *out, int64_t *cost) const
{
	const Obs &oa = obs_.obs[c][h.a];
	const Obs &ob = obs_.obs[c][h.b];
	int64_t ka = 0, kb = 0;
	if (c > 0) {
		if (!evalMarker(c, oa, &parents[0], nullptr, &out[0], &ka))
			return false;
		if (!evalMarker(3 + c, ob, &parents[1], nullptr, &out[1], &kb))
			return false;
		if (claimsTwin(c, out))
			return false;
		*cost = ka + kb;
		return true;
	}
	// Shoulders: a single-view shoulder may lean on the other shoulder (learned width).
	if (oa.kind == kObsSingle && ob.kind != kObsSingle) {
		if (!evalMarker(3, ob, nullptr, nullptr, &out[1], &kb) ||
		    !evalMarker(0, oa, nullptr, &out[1], &out[0], &ka))
			return false;
	} else {
		if (!evalMarker(0, oa, nullptr, nullptr, &out[0], &ka) ||
		    !evalMarker(3, ob, nullptr, &out[0], &out[1], &kb))
			return false;
	}
	int64_t k = ka + kb;
	const bool pa = out[0].status != TrackStatus::kMissing;
	const bool pb = out[1].status != TrackStatus::kMissing;
	if (pa && pb) {
		const int32_t w = dist3(out[0].pMmQ16, out[1].pMmQ16);
		const SampleStat &bone = body_.bones[kBoneWidth];
		if (bone.learned) {
			const int64_t dev = abs64(int64_t{w} - bone.valueQ16);
			if (dev > boneTol(body_, cfg_, kBoneWidth))
				return false;
			k += 2 * dev;
		} else if (w < kTrackMinWidthMmQ16 || w > kTrackMaxWidthMmQ16) {
			return false;
		}
	}
	// Identity from the config: the left shoulder is on the leftSign side (shoulders never
	// cross the body midline, so this holds for any shoulder without a history).
	if (pa && pb && !pred_.has[markerOf(0, MarkerColour::kShoulder)] && !pred_.has[markerOf(1, MarkerColour::kShoulder)] &&
	    (int64_t{out[0].pMmQ16.x} - out[1].pMmQ16.x) * cfg_.leftSign <= 0)
		return false;
	for (int arm = 0; arm < 2; ++arm) {
		if (out[arm].status == TrackStatus::kMissing || pred_.has[markerOf(arm, MarkerColour::kShoulder)])
			continue;
		const int64_t side = (int64_t{out[arm].pMmQ16.x} - body_.midlineXMmQ16) * cfg_.leftSign;
		if ((arm == 0) != (side > 0))
			return false;
	}
	if (claimsTwin(0, out))
		return false;
	*cost = k;
	return true;
}

// A marker without a history may not take a point sitting on its twin's (the same colour,
// other arm) prediction when the twin is not given a point closer to it: that point is the
// twin's. Otherwise a lost marker would steal a tracked one's blob at no cost.
bool Assigner::claimsTwin(int c, const Cand *out) const
{
	for (int arm = 0; arm < 2; ++arm) {
		const int m = markerOf(arm, c);
		const int twin = twinOf(m);
		if (out[arm].status == TrackStatus::kMissing || pred_.has[m] || !pred_.has[twin])
			continue;
		const int32_t d = dist3(out[arm].pMmQ16, pred_.posMmQ16[twin]);
		if (d >= cfg_.predGateMmQ16 / 2)
			continue;
		if (out[1 - arm].status == TrackStatus::kMissing || dist3(out[1 - arm].pMmQ16, pred_.posMmQ16[twin]) > d)
			return true;
	}
	return false;
}

void Assigner::search()
{
	int64_t best = kHugeCost;
	uint32_t evaluated = 0;
	const int64_t min1 = obs_.hyps[1][0].lbQ16;
	const int64_t min2 = obs_.hyps[2][0].lbQ16;
	Cand s[2], e[2], h[2];
	for (int i0 = 0; i0 < obs_.numHyps[0]; ++i0) {
		const Hyp &h0 = obs_.hyps[0][i0];
		if (h0.lbQ16 + min1 + min2 >= best)
			break;
		int64_t cs = 0;
		if (!evalColour(0, h0, nullptr, s, &cs) || cs + min1 + min2 >= best)
			continue;
		for (int i1 = 0; i1 < obs_.numHyps[1]; ++i1) {
			const Hyp &h1 = obs_.hyps[1][i1];
			if (cs + h1.lbQ16 + min2 >= best)
				break;
			int64_t ce = 0;
			if (!evalColour(1, h1, s, e, &ce) || cs + ce + min2 >= best)
				continue;
			for (int i2 = 0; i2 < obs_.numHyps[2]; ++i2) {
				const Hyp &h2 = obs_.hyps[2][i2];
				if (cs + ce + h2.lbQ16 >= best)
					break;
				int64_t ch = 0;
				++evaluated;
				if (!evalColour(2, h2, e, h, &ch) || cs + ce + ch >= best)
					continue;
				best = cs + ce + ch;
				const Hyp *hs[3] = {&h0, &h1, &h2};
				const Cand *cs3[3] = {s, e, h};
				for (int c = 0; c < 3; ++c) {
					out_->best[markerOf(0, c)] = cs3[c][0];
					out_->best[markerOf(1, c)] = cs3[c][1];
					out_->obs[markerOf(0, c)] = hs[c]->a;
					out_->obs[markerOf(1, c)] = hs[c]->b;
				}
			}
		}
	}
	debug_->bestCostQ16 = best;
	debug_->evaluated = evaluated;
}

} // namespace

void buildHyps(int c, const TrackerDebug &debug, Observations *all)
{
	const Obs *obs = all->obs[c];
	Hyp *hyps = all->hyps[c];
	int n = 0;
	for (int a = 0; a < all->numObs[c]; ++a) {
		for (int b = 0; b < all->numObs[c]; ++b) {
			if (a == b && a != 0)
				continue;
			bool clash = false;
			// The two balls of one merged blob share it: only their two splits may.
			const bool splits = obs[a].splitArm >= 0 && obs[b].splitArm >= 0 && obs[a].splitArm != obs[b].splitArm;
			for (int v = 0; v < 2 && !splits; ++v)
				clash |= obs[a].blob[v] >= 0 && obs[a].blob[v] == obs[b].blob[v];
			// Two single views from different cameras that triangulate consistently are one
			// marker seen twice, not two markers each seen once.
			if (obs[a].kind == kObsSingle && obs[b].kind == kObsSingle && obs[a].view != obs[b].view) {
				const int i = obs[a].view == 0 ? obs[a].blob[0] : obs[b].blob[0];
				const int j = obs[a].view == 0 ? obs[b].blob[1] : obs[a].blob[1];
				clash |= debug.pair[c][i][j] == PairVerdict::kOk || debug.pair[c][i][j] == PairVerdict::kPartial;
			}
			if (clash)
				continue;
			const int32_t lb = obs[a].lbQ16 + obs[b].lbQ16;
			int k = n++;
			for (; k > 0 && hyps[k - 1].lbQ16 > lb; --k)
				hyps[k] = hyps[k - 1];
			hyps[k] = Hyp{static_cast<uint8_t>(a), static_cast<uint8_t>(b), lb};
		}
	}
	all->numHyps[c] = n;
}

void assign(const BallModel &ball, const Predictions &pred, const Observations &obs, const BodyModel &body,
	    const Tracks &tracks, uint64_t nowUs, Assignment *out, TrackerDebug *debug)
{
	Assigner(ball, pred, obs, body, tracks, nowUs, out, debug).search();
	// Taken up without a prediction: does the track's last firm position (kept after it was
	// lost) vouch for where the marker is now?
	constexpr int32_t kAnchorNearMmQ16 = 50 << 16;
	for (int m = 0; m < kNumMarkers; ++m) {
		Cand &cd = out->best[m];
		const Track &tr = tracks.track[m];
		cd.awayFromAnchor = cd.status != TrackStatus::kMissing && !pred.has[m] &&
				    !(tr.anchored && dist3(cd.pMmQ16, tr.anchorMmQ16) <= kAnchorNearMmQ16);
	}
}

// Which blobs the chosen assignment used, with their verdicts at the chosen depths.
void reportAssignment(const BallModel &ball, const Observations &obs, const Assignment &asg, TrackerDebug *debug)
{
	for (int m = 0; m < kNumMarkers; ++m) {
		const Cand &cd = asg.best[m];
		const int c = colourOf(m);
		const Obs &o = obs.obs[c][asg.obs[m]];
		debug->partial[m] = cd.status == TrackStatus::kMeasured && o.partial;
		for (int v = 0; v < 2; ++v) {
			debug->blob[v][m] = -1;
			if (cd.status == TrackStatus::kMissing || o.blob[v] < 0)
				continue;
			if (o.kind == kObsSingle && o.view != v)
				continue;
			debug->blob[v][m] = o.blob[v];
			int32_t ratio = 0;
			debug->blobBits[v][c][o.blob[v]] = static_cast<uint8_t>(
				ball.judgeBlob({.view = v, .colour = c, .index = o.blob[v]}, cd.pMmQ16, &ratio) | kBlobUsed);
			debug->areaRatioQ16[v][c][o.blob[v]] = ratio;
		}
	}
}

} // namespace mocapi::dsp::trk
