// Body model learning (tracker_body.hpp).
#include "tracker_body.hpp"

#include "dsp/vec.hpp"
#include "tracker_common.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int64_t kAreaAgreeQ16 = 9830;        // round(0.15 * 2^16): both views' ratios within 15 %
constexpr int64_t kDiscFillLoQ16 = 40632;     // round(0.62 * 2^16): a disc fills ~pi/4 = 0.785 of its box
constexpr int64_t kDiscFillHiQ16 = 62259;     // round(0.95 * 2^16) (small pixel discs vary)
// A ball's blob cannot cover more than its silhouette beyond edge, blur and compression
// slack: a pairing whose blobs are this much larger than a ball at its depth is a ghost (two
// balls' rays crossing behind the actor agree on round blobs too large for that depth), and
// must not teach the scale that would then make it look right.
constexpr int64_t kMaxAreaScaleQ16 = 85197;   // round(1.3 * 2^16)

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

void addBoneSample(const TrackerConfig &cfg, int bone, int32_t len, BodyModel *body)
{
	SampleStat &b = body->bones[bone];
	if (!b.learned) {
		b.samples[b.count++] = len;
		if (b.count >= cfg.boneLearnFrames) {
			b.valueQ16 = median(b.samples, b.count);
			b.learned = true;
		}
		return;
	}
	// Slow tracking afterwards; samples far from the learned length are outliers.
	const int64_t dev = int64_t{len} - b.valueQ16;
	if (abs64(dev) * 2 <= boneTol(*body, cfg, bone))
		b.valueQ16 = static_cast<int32_t>(b.valueQ16 + roundShift(dev, 6));  // 1/64 per sample
}

// A confident shoulder position joins its home: the per-axis median of the first samples,
// then 1/64 per sample of those within the roam (a stray one far off is ignored).
void addHomeSample(const TrackerConfig &cfg, const Vec3Mm &p, ShoulderHome *h)
{
	const int need = cfg.boneLearnFrames < kHomeSamplesMax ? cfg.boneLearnFrames : kHomeSamplesMax;
	if (!h->learned) {
		h->samples[0][h->count] = p.x;
		h->samples[1][h->count] = p.y;
		h->samples[2][h->count] = p.z;
		if (++h->count >= need) {
			h->posMmQ16 = {median(h->samples[0], h->count), median(h->samples[1], h->count),
				       median(h->samples[2], h->count)};
			h->learned = true;
		}
		return;
	}
	if (cfg.shoulderRoamMmQ16 > 0 && int64_t{dist3(p, h->posMmQ16)} * 2 > cfg.shoulderRoamMmQ16)
		return;
	h->posMmQ16 = {static_cast<int32_t>(h->posMmQ16.x + roundShift(int64_t{p.x} - h->posMmQ16.x, 6)),
		       static_cast<int32_t>(h->posMmQ16.y + roundShift(int64_t{p.y} - h->posMmQ16.y, 6)),
		       static_cast<int32_t>(h->posMmQ16.z + roundShift(int64_t{p.z} - h->posMmQ16.z, 6))};
}

} // namespace

void resetBody(const TrackerConfig &cfg, BodyModel *body)
{
	for (ShoulderHome &h : body->home)
		h = ShoulderHome{};
	for (SampleStat &b : body->bones)
		b = SampleStat{};
	for (int c = 0; c < kNumColours; ++c) {
		body->areaRatio[c] = SampleStat{};
		body->areaScaleQ16[c] = kOneQ16;
		body->radiusScaleQ16[c] = kOneQ16;
		body->areaKnown[c] = false;
	}
	body->midlineXMmQ16 = cfg.midlineXMmQ16;
}

int32_t boneTol(const BodyModel &body, const TrackerConfig &cfg, int bone)
{
	const int32_t t = static_cast<int32_t>(mulQ(body.bones[bone].valueQ16, cfg.boneTolRatioQ16, kQ16));
	return t > cfg.boneTolMinMmQ16 ? t : cfg.boneTolMinMmQ16;
}

// Segmentation scale per colour: the median raw area ratio of measured markers whose two
// views agree (an occlusion or merge rarely affects both views alike), then tracked slowly.
void learnArea(const BallModel &ball, const Observations &obs, const Assignment &asg, BodyModel *body)
{
	for (int m = 0; m < kNumMarkers; ++m) {
		const int c = colourOf(m);
		const Obs &o = obs.obs[c][asg.obs[m]];
		if (asg.best[m].status != TrackStatus::kMeasured || o.kind != kObsStereo || o.partial)
			continue;
		// Only round blobs that fill their box like a disc (pi/4): a ball bitten alike in both
		// views (an elbow behind its forearm) would otherwise teach a too small scale.
		bool round = true;
		for (int v = 0; v < 2; ++v) {
			const Blob &bl = *ball.views().blob[v][c][o.blob[v]];
			const int64_t w = bl.x1 - bl.x0 + 1;
			const int64_t h = bl.y1 - bl.y0 + 1;
			const int64_t hi = w < h ? h : w;
			const int64_t fillQ16 = (int64_t{bl.area} << kQ16) / (w * h);
			round &= abs64(w - h) * 10 <= hi + 10 && fillQ16 >= kDiscFillLoQ16 && fillQ16 <= kDiscFillHiQ16;
		}
		if (!round)
			continue;
		int32_t ra = 0, rb = 0;
		(void)ball.judgeBlob({.view = 0, .colour = c, .index = o.blob[0]}, asg.best[m].pMmQ16, &ra);
		(void)ball.judgeBlob({.view = 1, .colour = c, .index = o.blob[1]}, asg.best[m].pMmQ16, &rb);
		const int64_t mean = (int64_t{ra} + rb) / 2;
		if (mean <= 0 || mean > kMaxAreaScaleQ16 || abs64(int64_t{ra} - rb) > mulQ(mean, kAreaAgreeQ16, kQ16))
			continue;
		SampleStat &st = body->areaRatio[c];
		if (!st.learned) {
			st.samples[st.count++] = static_cast<int32_t>(mean);
			if (st.count >= ball.cfg().boneLearnFrames) {
				st.valueQ16 = median(st.samples, st.count);
				st.learned = true;
			}
		} else if (abs64(mean - st.valueQ16) * 8 < st.valueQ16) {
			st.valueQ16 = static_cast<int32_t>(st.valueQ16 + roundShift(mean - st.valueQ16, 7));
		}
	}
	// A colour not learned yet borrows the mean scale of the learned ones (same kind of ball,
	// same segmentation) and its tight bounds: a bitten elbow must not pass as whole.
	int64_t sum = 0;
	int n = 0;
	for (const SampleStat &st : body->areaRatio)
		if (st.learned && st.valueQ16 > 0) {
			sum += st.valueQ16;
			++n;
		}
	for (int c = 0; c < kNumColours; ++c) {
		const SampleStat &st = body->areaRatio[c];
		const int64_t scale = st.learned && st.valueQ16 > 0 ? st.valueQ16 : (n ? sum / n : kOneQ16);
		body->areaScaleQ16[c] = static_cast<int32_t>(scale);
		body->areaKnown[c] = (st.learned && st.valueQ16 > 0) || n > 0;
		body->radiusScaleQ16[c] = static_cast<int32_t>(isqrt64(static_cast<uint64_t>(scale) << kQ16));
	}
}

void learnBones(const TrackerConfig &cfg, const Observations &obs, const Assignment &asg, BodyModel *body,
		TrackerDebug *debug)
{
	auto confident = [&](int m) {
		const Obs &o = obs.obs[colourOf(m)][asg.obs[m]];
		return asg.best[m].status == TrackStatus::kMeasured && o.kind == kObsStereo && !o.fragment &&
		       o.splitArm < 0 && o.gapMmQ16 * 2 <= cfg.maxRayGapMmQ16;
	};
	for (int arm = 0; arm < 2; ++arm) {
		for (int c = 1; c < 3; ++c) {
			const int m = markerOf(arm, c);
			if (confident(m) && confident(m - 1))
				addBoneSample(cfg, boneOf(m), dist3(asg.best[m].pMmQ16, asg.best[m - 1].pMmQ16), body);
		}
	}
	// Shoulder homes: a confident shoulder whose confident elbow is a plausible upper arm away
	// (a ghost pairing behind the actor is not).
	for (int arm = 0; arm < 2; ++arm) {
		const int s = arm * 3;
		if (!confident(s) || !confident(s + 1))
			continue;
		const int32_t len = dist3(asg.best[s].pMmQ16, asg.best[s + 1].pMmQ16);
		const SampleStat &up = body->bones[boneOf(s + 1)];
		const bool plausible = up.learned ? abs64(int64_t{len} - up.valueQ16) <= boneTol(*body, cfg, boneOf(s + 1))
						  : len >= kTrackMinBoneMmQ16 && len <= kTrackMaxBoneMmQ16;
		if (plausible)
			addHomeSample(cfg, asg.best[s].pMmQ16, &body->home[arm]);
	}
	if (confident(0) && confident(3)) {
		addBoneSample(cfg, kBoneWidth, dist3(asg.best[0].pMmQ16, asg.best[3].pMmQ16), body);
		body->midlineXMmQ16 = static_cast<int32_t>((int64_t{asg.best[0].pMmQ16.x} + asg.best[3].pMmQ16.x) / 2);
	}
	bool all = true;
	for (const SampleStat &b : body->bones)
		all &= b.learned;
	debug->bonesLearned = all;
}

} // namespace mocapi::dsp::trk
