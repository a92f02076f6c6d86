// The ball model (tracker_ball.hpp).
#include "tracker_ball.hpp"

#include "dsp/rim.hpp"
#include "dsp/vec.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int64_t kPiQ16 = 205887;         // round(pi * 2^16)
constexpr int64_t kBboxSlackQ16 = 183501;  // round(2.8 * 2^16): a disc's bbox side is <= 2r, allow 1.4x
constexpr int64_t kBboxShortQ16 = 104858;  // round(1.6 * 2^16): 0.8 of the diameter 2r
constexpr int64_t kBboxShortEarlyQ16 = 78643;  // round(1.2 * 2^16): before the area scale is learned
constexpr int kSplitIterations = 4;                 // fixed-radius centre steps
constexpr int64_t kSplitBandQ16 = 2 << 16;          // px: outline this near a circle is its rim

} // namespace

// Scaling: r px q15_16 (< 2^24 for any sane radius), r^2 >> 16 < 2^32, times pi q16 < 2^50.
// The ratio numerator area << 32 < 2^51.
uint8_t BallModel::judgeBlob(BlobRef ref, const Vec3Mm &p, int32_t *ratioQ16) const
{
	const int v = ref.view, c = ref.colour, b = ref.index;
	const Blob &bl = *views_.blob[v][c][b];
	uint8_t bits = views_.shapeBits[v][c][b];
	const int32_t r = apparentRadiusPxQ16(cam_[v], p, cfg_.markerRadiusMmQ16[c]);
	if (r <= 0) {
		*ratioQ16 = 0;
		return static_cast<uint8_t>(bits | kBlobSmall);
	}
	int64_t expQ16 = roundShift(roundShift(int64_t{r} * r, kQ16) * kPiQ16, kQ16);
	if (expQ16 < (1 << 14))
		expQ16 = 1 << 14;
	const int64_t raw = (int64_t{bl.area} << 32) / expQ16;
	*ratioQ16 = sat32(raw);
	// Relative to the learned segmentation scale of this colour (real blobs come out smaller
	// or larger than pi r^2); until it is known the occlusion bound is halved and the merged
	// bound raised by half.
	// A borrowed scale (another colour's, same kind of ball) counts as known.
	const bool known = body_.areaKnown[c];
	const int64_t ratio = (raw << kQ16) / body_.areaScaleQ16[c];
	const int64_t lo = known ? cfg_.occlusionRatioQ16 : cfg_.occlusionRatioQ16 / 2;
	const int64_t hiR = known ? cfg_.mergedRatioQ16 : cfg_.mergedRatioQ16 * 3 / 2;
	if (ratio < lo)
		bits |= kBlobSmall;
	if (ratio > hiR)
		bits |= kBlobLarge;
	const int64_t rs = roundShift(int64_t{r} * body_.radiusScaleQ16[c], kQ16);  // segmented radius
	const int w = bl.x1 - bl.x0 + 1;
	const int h = bl.y1 - bl.y0 + 1;
	const int64_t longSide = w < h ? h : w;
	const int64_t shortSide = w < h ? w : h;
	if ((longSide << kQ16) > roundShift(rs * kBboxSlackQ16, kQ16) + (int64_t{2} << kQ16))
		bits |= kBlobLarge;
	// A bite out of the disc shortens one side of its box below the expected diameter.
	const int64_t shortQ16 = known ? kBboxShortQ16 : kBboxShortEarlyQ16;
	if ((shortSide << kQ16) < roundShift(rs * shortQ16, kQ16) - kOneQ16)
		bits |= kBlobSmall;
	return bits;
}

// The rim (a circle fitted to the blob outline, rim.hpp) locates a ball's centre whether or
// not a limb or the image border hides part of it; it is used when the fit is clean and its
// radius matches the ball's expected segmented radius at the candidate's depth.
bool BallModel::rimFits(BlobRef ref, const Vec3Mm &p) const
{
	const int v = ref.view, c = ref.colour, b = ref.index;
	const RimCircle &rim = views_.blob[v][c][b]->rim;
	const int32_t r = apparentRadiusPxQ16(cam_[v], p, cfg_.markerRadiusMmQ16[c]);
	if (r <= 0)
		return false;
	const int64_t rs = roundShift(int64_t{r} * body_.radiusScaleQ16[c], kQ16);  // segmented radius
	return abs64(int64_t{rim.rQ16} - rs) * kOneQ16 <= rs * cfg_.rimRadiusTolQ16;
}

// How well a ball at p would explain blob bf of view f, colour c (its radius the model's times scaleQ16,
// or the model's with the learned segmentation scale when scaleQ16 is 0): 4 per outline point on the ball's
// expected circle (within 1 px inside), -8 per point outside it or well inside it with the
// empty scene beyond (a true rim point); -1 when more than a tenth of the outline is such a
// violation (the blob is not part of such a ball) or p does not project.
// Scaling: pixel positions q15_16 (< 2^27), squared differences < 2^55.
int BallModel::outlineScore(BlobRef ref, const Vec3Mm &p, int32_t tolQ16, int32_t scaleQ16) const
{
	const int f = ref.view, c = ref.colour, bf = ref.index;
	const Blob &bl = *views_.blob[f][c][bf];
	const RimOutlineKept &ol = bl.outline;
	int32_t u = 0, v = 0;
	if (!projectPoint(cam_[f], p, &u, &v))
		return -1;
	int32_t r0 = apparentRadiusPxQ16(cam_[f], p, cfg_.markerRadiusMmQ16[c]);
	if (r0 <= 0)
		return -1;
	if (scaleQ16 > 0)  // the ball's size as another view measured it
		r0 = sat32(roundShift(int64_t{r0} * scaleQ16, kQ16));
	const int64_t rs = scaleQ16 > 0 ? r0 : roundShift(int64_t{r0} * body_.radiusScaleQ16[c], kQ16);
	// Segmentation loses some of the shaded rim (rs < r0 on average), but a ball never shows
	// past its geometric outline r0.
	const int64_t outer = (rs > r0 ? rs : int64_t{r0}) + tolQ16;
	const int64_t inner = rs - kOneQ16 - tolQ16 > 0 ? rs - kOneQ16 - tolQ16 : 0;
	// Squared distances against squared bounds (no root per point): all below 2^56 for the
	// radii and offsets of a blob (< 2^8 px, q16).
	const uint64_t outer2 = static_cast<uint64_t>(outer * outer);
	const uint64_t inner2 = static_cast<uint64_t>(inner * inner);
	const uint64_t deep2 = static_cast<uint64_t>(4 * rs * rs / 9);  // (2 rs / 3)^2
	// outside only grows: once more than a tenth of the outline is outside, the answer is -1.
	const int maxOutside = ol.count / 10;
	int on = 0, outside = 0;
	for (int i = 0; i < ol.count && outside <= maxOutside; ++i) {
		// Half pixels relative to 2 (x0, y0) -> px q16: (2 x0 + xh) * 2^15.
		const int64_t px = (int64_t{2 * bl.x0 + ol.xHalf[i]} << (kQ16 - 1)) - u;
		const int64_t py = (int64_t{2 * bl.y0 + ol.yHalf[i]} << (kQ16 - 1)) - v;
		const uint64_t d2 = static_cast<uint64_t>(px * px + py * py);
		if (d2 > outer2)
			++outside;
		else if (d2 >= inner2)
			++on;
		else if ((ol.flags[i] & kRimBeyondIsBackground) && d2 < deep2)
			++outside;  // the empty scene lies past this edge: rim, not deep inside the circle
	}
	if (outside * 10 > ol.count)
		return -1;
	return 4 * on - 8 * outside;
}

// The least outlineScore that counts as agreement: a third of the outline on the circle.
int BallModel::outlineAgreement(BlobRef ref) const
{
	const int n = blob(ref).outline.count;
	return n < kRimMinPoints ? INT32_MAX : 4 * ((n + 2) / 3);
}

// Centre of a circle of known radius rs (px q16) through the outline points of the blob that
// lie near it: start at (u0, v0), take the points within a band of the circle (4 px, then
// 2 px) and, with another ball's circle (ou, ov, ors; ors 0 = none) in the same blob, nearer
// this circle than that one; each step moves the centre to the mean of the positions that
// would put each point exactly on the circle. False when fewer than kRimMinPoints points or
// fewer than two quadrants of the circle hold one, or the centre moved more than rs.
// Scaling: pixel positions q15_16 (< 2^27), squared differences < 2^55, means of n <= 32.
bool BallModel::fixedRadiusCentre(BlobRef ref, int64_t rs, int32_t u0, int32_t v0, int32_t ou, int32_t ov,
				  int64_t ors, int32_t *uOut, int32_t *vOut) const
{
	const Blob &bl = blob(ref);
	const RimOutlineKept &ol = bl.outline;
	int64_t cu = u0, cv = v0;
	for (int it = 0; it < kSplitIterations; ++it) {
		int64_t su = 0, sv = 0;
		int n = 0;
		uint8_t quad = 0;  // quadrants around the centre holding a rim point
		const int64_t band = it == 0 ? 2 * kSplitBandQ16 : kSplitBandQ16;
		for (int i = 0; i < ol.count; ++i) {
			const int64_t px = int64_t{2 * bl.x0 + ol.xHalf[i]} << (kQ16 - 1);
			const int64_t py = int64_t{2 * bl.y0 + ol.yHalf[i]} << (kQ16 - 1);
			const int64_t dx = px - cu, dy = py - cv;
			const int64_t d = isqrt64(static_cast<uint64_t>(dx * dx + dy * dy));
			if (d == 0 || abs64(d - rs) > band)
				continue;
			if (ors > 0) {
				const int64_t ox = px - ou, oy = py - ov;
				const int64_t dOther = isqrt64(static_cast<uint64_t>(ox * ox + oy * oy));
				if (abs64(d - rs) > abs64(dOther - ors))
					continue;  // the other ball's rim
			}
			su += px - dx * rs / d;
			sv += py - dy * rs / d;
			quad = static_cast<uint8_t>(quad | (1u << (((dx >= 0) ? 0 : 2) + ((dy >= 0) ? 0 : 1))));
			++n;
		}
		if (n < kRimMinPoints || rimOctantCount(quad) < 2)
			return false;
		cu = su / n;
		cv = sv / n;
	}
	const int64_t du = cu - u0, dv = cv - v0;
	if (du * du + dv * dv > rs * rs)
		return false;
	*uOut = sat32(cu);
	*vOut = sat32(cv);
	return true;
}

} // namespace mocapi::dsp::trk
