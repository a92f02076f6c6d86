#include "dsp/tracker.hpp"

#include "dsp/quat.hpp"
#include "dsp/vec.hpp"
#include "tracker_ball.hpp"
#include "tracker_merged.hpp"
#include "tracker_stereo.hpp"
#include "tracker_views.hpp"

// Scaling and overflow (whole file): positions mm q15_16 in int32; every difference is
// taken in int64 and clamped to +-2^30 before squaring, so a squared 3D norm is below
// 3 * 2^60 < 2^62. Velocities are mm/s q15_16 (|v| < 32768 mm/s); v * dt with dt below
// 2^32 us fits int64. Costs are mm q15_16 summed in int64 (a few thousand mm at most).

namespace mocapi::dsp {

using namespace trk;

namespace {

constexpr int64_t kGrazeCosQ16 = 22938;   // round(0.35 * 2^16): below, the sphere depth is weak
constexpr int64_t kAreaAgreeQ16 = 9830;        // round(0.15 * 2^16): both views' ratios within 15 %
constexpr int64_t kDiscFillLoQ16 = 40632;     // round(0.62 * 2^16): a disc fills ~pi/4 = 0.785 of its box
constexpr int64_t kDiscFillHiQ16 = 62259;     // round(0.95 * 2^16) (small pixel discs vary)
constexpr int64_t kUsPerS = 1000000;
constexpr int32_t kFragmentPredGateMmQ16 = 50 << 16; // a fragment farther from its prediction is not this marker
constexpr int32_t kTrackSlowMmPerSQ16 = 150 << 16;  // mm/s: a track this slow predicts its depth well
constexpr int32_t kCorroborateTolQ16 = 98304;       // round(1.5 * 2^16) px: a sphere point is a few mm off
constexpr int64_t kHugeCost = int64_t{1} << 60;

TrackStatus weaker(TrackStatus a, TrackStatus b) { return a < b ? a : b; }

int32_t median(const int32_t *v, int n)
{
	int32_t tmp[kBoneSamplesMax];
	for (int i = 0; i < n; ++i) {
		int32_t x = v[i];
		int j = i;
		for (; j > 0 && tmp[j - 1] > x; --j)
			tmp[j] = tmp[j - 1];
		tmp[j] = x;
	}
	return (n & 1) ? tmp[n / 2] : static_cast<int32_t>((int64_t{tmp[n / 2 - 1]} + tmp[n / 2]) / 2);
}

int boneOf(int m) { return (m / 3) * 2 + (m % 3) - 1; }  // colour 1 -> upper, 2 -> fore

} // namespace

void Tracker::init(const CameraQ &left, const CameraQ &right, const TrackerConfig &config)
{
	cam_[0] = left;
	cam_[1] = right;
	cfg_ = config;
	if (cfg_.boneLearnFrames < 1)
		cfg_.boneLearnFrames = 1;
	if (cfg_.boneLearnFrames > kBoneSamplesMax)
		cfg_.boneLearnFrames = kBoneSamplesMax;
	cfg_.leftSign = cfg_.leftSign < 0 ? int8_t{-1} : int8_t{1};
	reset();
}

void Tracker::reset()
{
	for (int m = 0; m < kNumMarkers; ++m) {
		tracks_.track[m] = trk::Track{};
		tracks_.euro[m].configure(cfg_.oneEuro);
		tracks_.euro[m].reset();
	}
	for (trk::SampleStat &b : body_.bones)
		b = trk::SampleStat{};
	for (int c = 0; c < kNumColours; ++c) {
		body_.areaStat[c] = trk::SampleStat{};
		body_.areaScaleQ16[c] = kOneQ16;
		body_.radiusScaleQ16[c] = kOneQ16;
		body_.areaKnown[c] = false;
	}
	body_.midlineXMmQ16 = cfg_.midlineXMmQ16;
	frame_ = 0;
	debug_ = TrackerDebug{};
}

bool Tracker::inVolume(const Vec3i &p) const
{
	const Vec3i &a = cfg_.volumeMinMmQ16;
	const Vec3i &b = cfg_.volumeMaxMmQ16;
	return p.x >= a.x && p.x <= b.x && p.y >= a.y && p.y <= b.y && p.z >= a.z && p.z <= b.z;
}

int32_t Tracker::boneTol(int bone) const
{
	const int32_t t = static_cast<int32_t>(mulQ(body_.bones[bone].lengthMmQ16, cfg_.boneTolRatioQ16, kQ16));
	return t > cfg_.boneTolMinMmQ16 ? t : cfg_.boneTolMinMmQ16;
}

void Tracker::buildHyps(int c)
{
	const Obs *obs = obs_.obs[c];
	Hyp *hyps = obs_.hyps[c];
	int n = 0;
	for (int a = 0; a < obs_.numObs[c]; ++a) {
		for (int b = 0; b < obs_.numObs[c]; ++b) {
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
				clash |= debug_.pair[c][i][j] == PairVerdict::kOk || debug_.pair[c][i][j] == PairVerdict::kPartial;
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
	obs_.numHyps[c] = n;
}

bool Tracker::singlePoint(int m, const RayQ &ray, const Cand *centre, int32_t radiusMmQ16, Vec3i *out,
			  bool *rayOnly, bool *depthPredicted) const
{
	*rayOnly = false;
	*depthPredicted = false;
	if (centre) {
		Vec3i pts[2];
		const int n = raySphere(ray, centre->pMmQ16, radiusMmQ16, pts);
		Vec3i p;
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
				const Vec3i q = closestOnRay(ray, pred_.posMmQ16[m]);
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

bool Tracker::evalMarker(int m, const Obs &o, const Cand *parent, const Cand *peer, Cand *out, int64_t *cost)
{
	const trk::BallModel ball(cam_, cfg_, views_, body_);
	const int c = m % 3;
	const int arm = m / 3;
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
			radius = body_.bones[boneOf(m)].lengthMmQ16;
		} else if (c == 0 && peer && peer->status != TrackStatus::kMissing && body_.bones[kBoneWidth].learned) {
			centre = peer;
			radius = body_.bones[kBoneWidth].lengthMmQ16;
		}
		if (!singlePoint(m, views_.ray[o.view][c][b], centre, radius, &out->pMmQ16, &out->rayOnly,
				 &out->depthPredicted))
			return false;
		int32_t ratio = 0;
		const uint8_t bits = ball.judgeBlob(o.view, c, b, out->pMmQ16, &ratio);
		if (views_.useRim[o.view][c][b] ? !ball.rimFits(o.view, c, b, out->pMmQ16) : bits != 0)
			return false;
		out->status = TrackStatus::kSingleView;
		// The other camera sees part of the ball (a sliver too small to pair) right where the
		// sphere puts it: measured by both views after all.
		if (!out->rayOnly) {
			const int w = 1 - o.view;
			for (int bo = 0; bo < kBlobsPerClass; ++bo) {
				if (views_.blob[w][c][bo] && ball.outlineScore(w, bo, c, out->pMmQ16, kCorroborateTolQ16, 0) >= ball.outlineAgreement(w, bo, c)) {
					out->status = TrackStatus::kMeasured;
					break;
				}
			}
		}
		out->reprojPxQ16 = 0;  // on the blob's ray by construction
		k = out->rayOnly ? 2 * int64_t{cfg_.singlePenaltyMmQ16} : cfg_.singlePenaltyMmQ16;
	}
	const Vec3i &p = out->pMmQ16;
	if (!inVolume(p))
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
		const trk::SampleStat &bone = body_.bones[bi];
		if (bone.learned) {
			const int64_t dev = abs64(int64_t{len} - bone.lengthMmQ16);
			if (dev > boneTol(bi))
				return false;
			k += 2 * dev;
		} else if (body_.bones[mirror].learned) {
			// Arms are near symmetric: the other arm's bone, at twice the tolerance.
			const int64_t dev = abs64(int64_t{len} - body_.bones[mirror].lengthMmQ16);
			if (dev > 2 * int64_t{boneTol(mirror)})
				return false;
			k += dev;
		} else {
			if (len < kTrackMinBoneMmQ16 || len > kTrackMaxBoneMmQ16)
				return false;
			if (!pred_.has[m])  // unknown identity: prefer the chain closest to a typical bone
				k += abs64(int64_t{len} - kTrackNominalBoneMmQ16) / 2;
		}
	} else if (c > 0 && !pred_.has[m]) {
		// No chain and no history: side of the body midline decides.
		const int64_t side = (int64_t{p.x} - body_.midlineXMmQ16) * cfg_.leftSign;
		if ((arm == 0) != (side > 0))
			return false;
	}
	*cost = k;
	return true;
}

bool Tracker::evalColour(int c, const Hyp &h, const Cand *parents, Cand *out, int64_t *cost)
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
		const trk::SampleStat &bone = body_.bones[kBoneWidth];
		if (bone.learned) {
			const int64_t dev = abs64(int64_t{w} - bone.lengthMmQ16);
			if (dev > boneTol(kBoneWidth))
				return false;
			k += 2 * dev;
		} else if (w < kTrackMinWidthMmQ16 || w > kTrackMaxWidthMmQ16) {
			return false;
		}
	}
	// Identity from the config: the left shoulder is on the leftSign side (shoulders never
	// cross the body midline, so this holds for any shoulder without a history).
	if (pa && pb && !pred_.has[0] && !pred_.has[3] &&
	    (int64_t{out[0].pMmQ16.x} - out[1].pMmQ16.x) * cfg_.leftSign <= 0)
		return false;
	for (int arm = 0; arm < 2; ++arm) {
		if (out[arm].status == TrackStatus::kMissing || pred_.has[arm * 3])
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
bool Tracker::claimsTwin(int c, const Cand *out) const
{
	for (int arm = 0; arm < 2; ++arm) {
		const int m = arm * 3 + c;
		const int twin = (1 - arm) * 3 + c;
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

void Tracker::search()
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
					best_.best[c] = cs3[c][0];
					best_.best[3 + c] = cs3[c][1];
					best_.obs[c] = hs[c]->a;
					best_.obs[3 + c] = hs[c]->b;
				}
			}
		}
	}
	debug_.bestCostQ16 = best;
	debug_.evaluated = evaluated;
}

void Tracker::addBoneSample(int bone, int32_t len)
{
	trk::SampleStat &b = body_.bones[bone];
	if (!b.learned) {
		b.samples[b.count++] = len;
		if (b.count >= cfg_.boneLearnFrames) {
			b.lengthMmQ16 = median(b.samples, b.count);
			b.learned = true;
		}
		return;
	}
	// Slow tracking afterwards; samples far from the learned length are outliers.
	const int64_t dev = int64_t{len} - b.lengthMmQ16;
	if (abs64(dev) * 2 <= boneTol(bone))
		b.lengthMmQ16 = static_cast<int32_t>(b.lengthMmQ16 + roundShift(dev, 6));  // 1/64 per sample
}

// Segmentation scale per colour: the median raw area ratio of measured markers whose two
// views agree (an occlusion or merge rarely affects both views alike), then tracked slowly.
void Tracker::learnArea()
{
	const trk::BallModel ball(cam_, cfg_, views_, body_);
	for (int m = 0; m < kNumMarkers; ++m) {
		const int c = m % 3;
		const Obs &o = obs_.obs[c][best_.obs[m]];
		if (best_.best[m].status != TrackStatus::kMeasured || o.kind != kObsStereo || o.partial)
			continue;
		// Only round blobs that fill their box like a disc (pi/4): a ball bitten alike in both
		// views (an elbow behind its forearm) would otherwise teach a too small scale.
		bool round = true;
		for (int v = 0; v < 2; ++v) {
			const Blob &bl = *views_.blob[v][c][o.blob[v]];
			const int64_t w = bl.x1 - bl.x0 + 1;
			const int64_t h = bl.y1 - bl.y0 + 1;
			const int64_t hi = w < h ? h : w;
			const int64_t fillQ16 = (int64_t{bl.area} << kQ16) / (w * h);
			round &= abs64(w - h) * 10 <= hi + 10 && fillQ16 >= kDiscFillLoQ16 && fillQ16 <= kDiscFillHiQ16;
		}
		if (!round)
			continue;
		int32_t ra = 0, rb = 0;
		(void)ball.judgeBlob(0, c, o.blob[0], best_.best[m].pMmQ16, &ra);
		(void)ball.judgeBlob(1, c, o.blob[1], best_.best[m].pMmQ16, &rb);
		const int64_t mean = (int64_t{ra} + rb) / 2;
		if (mean <= 0 || abs64(int64_t{ra} - rb) > mulQ(mean, kAreaAgreeQ16, kQ16))
			continue;
		trk::SampleStat &st = body_.areaStat[c];
		if (!st.learned) {
			st.samples[st.count++] = static_cast<int32_t>(mean);
			if (st.count >= cfg_.boneLearnFrames) {
				st.lengthMmQ16 = median(st.samples, st.count);
				st.learned = true;
			}
		} else if (abs64(mean - st.lengthMmQ16) * 8 < st.lengthMmQ16) {
			st.lengthMmQ16 = static_cast<int32_t>(st.lengthMmQ16 + roundShift(mean - st.lengthMmQ16, 7));
		}
	}
	// A colour not learned yet borrows the mean scale of the learned ones (same kind of ball,
	// same segmentation) and its tight bounds: a bitten elbow must not pass as whole.
	int64_t sum = 0;
	int n = 0;
	for (const trk::SampleStat &st : body_.areaStat)
		if (st.learned && st.lengthMmQ16 > 0) {
			sum += st.lengthMmQ16;
			++n;
		}
	for (int c = 0; c < kNumColours; ++c) {
		const trk::SampleStat &st = body_.areaStat[c];
		const int64_t scale = st.learned && st.lengthMmQ16 > 0 ? st.lengthMmQ16 : (n ? sum / n : kOneQ16);
		body_.areaScaleQ16[c] = static_cast<int32_t>(scale);
		body_.areaKnown[c] = (st.learned && st.lengthMmQ16 > 0) || n > 0;
		body_.radiusScaleQ16[c] = static_cast<int32_t>(isqrt64(static_cast<uint64_t>(scale) << kQ16));
	}
}

void Tracker::learnBones()
{
	auto confident = [&](int m) {
		const Obs &o = obs_.obs[m % 3][best_.obs[m]];
		return best_.best[m].status == TrackStatus::kMeasured && o.kind == kObsStereo && !o.fragment &&
		       o.splitArm < 0 && o.gapMmQ16 * 2 <= cfg_.maxRayGapMmQ16;
	};
	for (int arm = 0; arm < 2; ++arm) {
		for (int c = 1; c < 3; ++c) {
			const int m = arm * 3 + c;
			if (confident(m) && confident(m - 1))
				addBoneSample(boneOf(m), dist3(best_.best[m].pMmQ16, best_.best[m - 1].pMmQ16));
		}
	}
	if (confident(0) && confident(3)) {
		addBoneSample(kBoneWidth, dist3(best_.best[0].pMmQ16, best_.best[3].pMmQ16));
		body_.midlineXMmQ16 = static_cast<int32_t>((int64_t{best_.best[0].pMmQ16.x} + best_.best[3].pMmQ16.x) / 2);
	}
	bool all = true;
	for (const trk::SampleStat &b : body_.bones)
		all &= b.learned;
	debug_.bonesLearned = all;
}

void Tracker::commit(uint64_t tUs, PoseFrame *out)
{
	const trk::BallModel ball(cam_, cfg_, views_, body_);
	for (int m = 0; m < kNumMarkers; ++m) {
		const Cand &cd = best_.best[m];
		const Obs &o = obs_.obs[m % 3][best_.obs[m]];
		debug_.partial[m] = cd.status == TrackStatus::kMeasured && o.partial;
		for (int v = 0; v < 2; ++v) {
			debug_.blob[v][m] = -1;
			if (cd.status == TrackStatus::kMissing || o.blob[v] < 0)
				continue;
			if (o.kind == kObsSingle && o.view != v)
				continue;
			debug_.blob[v][m] = o.blob[v];
			int32_t ratio = 0;
			debug_.blobBits[v][m % 3][o.blob[v]] = static_cast<uint8_t>(
				ball.judgeBlob(v, m % 3, o.blob[v], cd.pMmQ16, &ratio) | kBlobUsed);
			debug_.areaRatioQ16[v][m % 3][o.blob[v]] = ratio;
		}
	}
	learnArea();
	learnBones();

	for (int m = 0; m < kNumMarkers; ++m) {
		const Cand &cd = best_.best[m];
		Track &tr = tracks_.track[m];
		MarkerEstimate &me = out->markers[m];
		if (cd.status != TrackStatus::kMissing) {
			if (cd.rayOnly) {
				// Keep the velocity: a ray-only point has no depth information of its own.
			} else if (tr.alive && tUs > tr.seenUs) {
				const int64_t dt = static_cast<int64_t>(tUs - tr.seenUs);
				const Vec3i vn = {
					sat32(clampDiff(int64_t{cd.pMmQ16.x} - tr.posMmQ16.x) * kUsPerS / dt),
					sat32(clampDiff(int64_t{cd.pMmQ16.y} - tr.posMmQ16.y) * kUsPerS / dt),
					sat32(clampDiff(int64_t{cd.pMmQ16.z} - tr.posMmQ16.z) * kUsPerS / dt)};
				if (tr.hasVel) {
					tr.velMmPerSQ16 = {sat32((int64_t{tr.velMmPerSQ16.x} + vn.x) / 2),
							   sat32((int64_t{tr.velMmPerSQ16.y} + vn.y) / 2),
							   sat32((int64_t{tr.velMmPerSQ16.z} + vn.z) / 2)};
				} else {
					tr.velMmPerSQ16 = vn;
				}
				tr.hasVel = true;
			} else if (!tr.alive) {
				tr.hasVel = false;
				tr.velMmPerSQ16 = {};
				tracks_.euro[m].reset();  // re-acquired after missing
			}
			tr.alive = true;
			tr.posMmQ16 = cd.pMmQ16;
			tr.seenUs = tUs;
			if (!cd.rayOnly) {
				tr.anchorUs = tUs;
				tr.anchorMmQ16 = cd.pMmQ16;
				tr.anchored = true;
			}
			me.posMmQ16 = tracks_.euro[m].filter(cd.pMmQ16, tUs);
			// A point whose depth is the prediction's alone (no bone sphere) is predicted.
			me.status = cd.depthPredicted ? TrackStatus::kPredicted : cd.status;
			// A single view at grazing incidence on its bone sphere takes its depth partly from
			// the prediction: trusted as seen only while the track moves slowly (a seated
			// actor's shoulders), where the predicted depth cannot have drifted. A fragment's
			// depth is its outline's: it stays measured.
			const bool slow = tr.hasVel && dist3(tr.velMmPerSQ16, Vec3i{}) <= kTrackSlowMmPerSQ16;
			me.depthFromTrack = me.status != TrackStatus::kMeasured && cd.rayOnly && !slow;
			me.reprojErrPxQ16 = cd.reprojPxQ16;
		} else if (pred_.has[m]) {
			me.posMmQ16 = pred_.posMmQ16[m];
			me.status = TrackStatus::kPredicted;
			me.depthFromTrack = true;
			me.reprojErrPxQ16 = 0;
		} else {
			tr.alive = false;
			me.posMmQ16 = {};
			me.status = TrackStatus::kMissing;
			me.depthFromTrack = false;
			me.reprojErrPxQ16 = 0;
		}
		tr.last = me.status;
	}

	// Joints: upper from shoulder->elbow, fore from elbow->hand relative to upper.
	for (int arm = 0; arm < 2; ++arm) {
		const MarkerEstimate &s = out->markers[arm * 3];
		const MarkerEstimate &e = out->markers[arm * 3 + 1];
		const MarkerEstimate &h = out->markers[arm * 3 + 2];
		JointEstimate &up = out->joints[arm * 2];
		JointEstimate &fo = out->joints[arm * 2 + 1];
		up = JointEstimate{};
		fo = JointEstimate{};
		if (e.status == TrackStatus::kMissing)
			continue;
		up.status = weaker(s.status, e.status);
		fo.status = weaker(e.status, h.status);
		Vec3i sp = s.posMmQ16;
		Vec3i hp = h.posMmQ16;
		if (s.status == TrackStatus::kMissing) {
			// Stand-in shoulder at rest above the elbow, so fore is the world forearm rotation.
			const trk::SampleStat &b = body_.bones[arm * 2];
			const int64_t len = b.learned ? b.lengthMmQ16 : int64_t{300} << kQ16;
			sp = {sat32(e.posMmQ16.x - roundShift(len * cfg_.restQ30.x, kQ30)),
			      sat32(e.posMmQ16.y - roundShift(len * cfg_.restQ30.y, kQ30)),
			      sat32(e.posMmQ16.z - roundShift(len * cfg_.restQ30.z, kQ30))};
		}
		if (h.status == TrackStatus::kMissing)
			hp = {sat32(2 * int64_t{e.posMmQ16.x} - sp.x), sat32(2 * int64_t{e.posMmQ16.y} - sp.y),
			      sat32(2 * int64_t{e.posMmQ16.z} - sp.z)};
		QuatQ30 qu, qf;
		armJoints(cfg_.restQ30, sp, e.posMmQ16, hp, &qu, &qf);
		if (up.status != TrackStatus::kMissing)
			up.q = qu;
		if (fo.status != TrackStatus::kMissing)
			fo.q = qf;
	}
}

void Tracker::update(const DetectResult &left, const DetectResult &right, uint64_t tUs, PoseFrame *out)
{
	nowUs_ = tUs;
	// Predictions: constant velocity, damped beyond dampUs since the last sighting.
	for (int m = 0; m < kNumMarkers; ++m) {
		Track &tr = tracks_.track[m];
		pred_.has[m] = false;
		if (!tr.alive || tUs < tr.seenUs || tUs - tr.seenUs > cfg_.predictUs) {
			tr.alive = false;
			continue;
		}
		int64_t dt = static_cast<int64_t>(tUs - tr.seenUs);
		const int64_t tau = cfg_.dampUs > 0 ? cfg_.dampUs : 1;
		if (dt > tau)
			dt = tau + (dt - tau) * tau / dt;  // tends to 2 tau: the marker slows to a stop
		pred_.posMmQ16[m] = tr.posMmQ16;
		if (tr.hasVel) {
			pred_.posMmQ16[m] = {sat32(tr.posMmQ16.x + int64_t{tr.velMmPerSQ16.x} * dt / kUsPerS),
				    sat32(tr.posMmQ16.y + int64_t{tr.velMmPerSQ16.y} * dt / kUsPerS),
				    sat32(tr.posMmQ16.z + int64_t{tr.velMmPerSQ16.z} * dt / kUsPerS)};
		}
		pred_.has[m] = true;
	}
	trk::prepareView(cam_[0], cfg_, 0, left, &views_, &debug_);
	trk::prepareView(cam_[1], cfg_, 1, right, &views_, &debug_);
	const trk::BallModel ball(cam_, cfg_, views_, body_);
	for (int c = 0; c < kNumColours; ++c) {
		int n = trk::pairColour(ball, pred_, c, obs_.obs[c], &debug_);
		trk::splitMerged(ball, pred_, c, obs_.obs[c], &n);
		obs_.numObs[c] = n;
		buildHyps(c);
	}
	search();
	out->frame = frame_++;
	out->tUs = tUs;
	commit(tUs, out);
}

static_assert(sizeof(Tracker) <= kTrackerMaxBytes, "Tracker grew beyond its documented size");
// The state grouped for the stages kept the layout: 8384 bytes on LP64 targets.
static_assert(sizeof(void *) != 8 || sizeof(Tracker) == 8384, "Tracker changed size");

} // namespace mocapi::dsp
