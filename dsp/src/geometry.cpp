// Per-frame stereo geometry in fixed point (see geometry.hpp for the camera layout).
// int32/int64 only: no 128-bit products (armhf has none), every product bounded below.
#include "dsp/geometry.hpp"

namespace mocapi::dsp {

namespace {

constexpr int kQ28 = 28;
constexpr int64_t kOneQ28 = int64_t{1} << kQ28;
// Positions and camera offsets are limited to |component| < 2^30 in q15_16 (16384 mm)
// so that products with q1_30 directions stay below 2^60.
constexpr int64_t kMaxOffsetQ16 = int64_t{1} << 30;
// Rays whose sine of angle is below 2^-9 (0.11 degrees) are treated as parallel.
constexpr int64_t kMinSinQ30 = int64_t{1} << 21;  // round(2^-9 * 2^30)
constexpr int kMaxNewton = 12;
// Newton stops when a step is <= 4 LSB of R (1.5e-8): the rounding noise of h is a few LSB,
// and a 4 LSB error in R moves f by |f'| * 1.5e-8 < 1.5e-7 relative, under 2e-4 px.
constexpr int64_t kNewtonTolQ28 = 4;

bool fitsQ16(int64_t v) { return v > -(int64_t{1} << 31) && v < (int64_t{1} << 31); }

// Distortion factor f(R) = 1 + k1' R + k2' R^2 in q30, R = r'^2 in q28.
// Scaling and overflow: R <= maxR <= 2^30 (value 4) and |k| < 2^30 (value 4):
// k1 R <= 2^60, R^2 >> 28 <= 2^32, k2 R^2 <= 2^62; each term is shifted to q30 first.
int64_t distFactorQ30(const CameraQ &cam, int64_t rQ28)
{
	const int64_t r2Q28 = roundShift(rQ28 * rQ28, kQ28);
	return kOneQ30 + roundShift(int64_t{cam.k1Q28} * rQ28, 26) + roundShift(int64_t{cam.k2Q28} * r2Q28, 26);
}

// Pixel q16 -> normalised coordinate q28: (u - cx) / s'.
// Scaling and overflow: |u - cx| < 2^32 and the result |x| < 2^62 is checked by divShiftRound.
bool toNorm(const CameraQ &cam, int32_t uQ16, int32_t vQ16, int64_t *x, int64_t *y)
{
	return divShiftRound(int64_t{uQ16} - cam.cxQ16, cam.scalePxQ16, kQ28, x) &&
	       divShiftRound(int64_t{vQ16} - cam.cyQ16, cam.scalePxQ16, kQ28, y);
}

// Normalised q28 -> pixel q16: c + x s'. Scaling: |x| < 2^31, s' < 2^30 -> product < 2^61.
bool fromNorm(const CameraQ &cam, int64_t x, int64_t y, int32_t *uQ16, int32_t *vQ16)
{
	if (abs64(x) >= (int64_t{1} << 31) || abs64(y) >= (int64_t{1} << 31))
		return false;
	const int64_t u = cam.cxQ16 + roundShift(x * cam.scalePxQ16, kQ28);
	const int64_t v = cam.cyQ16 + roundShift(y * cam.scalePxQ16, kQ28);
	if (!fitsQ16(u) || !fitsQ16(v))
		return false;
	*uQ16 = int32_t(u);
	*vQ16 = int32_t(v);
	return true;
}

// Observed normalised (q28) -> undistorted normalised (q28), Newton on R = r'^2:
//   h(R) = R f(R)^2 - Rd = 0,   h'(R) = f (f + 2 R f'(R)),   f' = k1' + 2 k2' R.
// h' > 0 on [0, maxR] (checked at load), so h is monotone, the root is unique and Newton
// from R = Rd converges quadratically; it stops when a step is <= kNewtonTolQ28, which for
// the mild lenses we accept takes 3-5 steps. False when out of domain or not converged
// within kMaxNewton steps.
// Scaling and overflow: |xd|,|yd| < 2^30 (Rd < 8, squares < 2^61); R <= 2^30; on the domain
// (checked at load) f in [0.25, 1.4] and g = f + 2 R f' in [0.1, 4]; |k1'| <= 2, |k2'| <= 1 so
// |f'| <= 10 (2 R f' < 2^63); R f^2 < 2^61; f g < 2^63; h << 30 < 2^62.
bool undistortNorm(const CameraQ &cam, int64_t xd, int64_t yd, int64_t *x, int64_t *y)
{
	if (abs64(xd) >= (int64_t{1} << 30) || abs64(yd) >= (int64_t{1} << 30))
		return false;
	const int64_t rd = roundShift(xd * xd + yd * yd, kQ28);
	if (rd > cam.maxRdQ28)
		return false;
	if (cam.k1Q28 == 0 && cam.k2Q28 == 0) {
		*x = xd;
		*y = yd;
		return true;
	}
	int64_t r = rd;
	bool converged = false;
	for (int i = 0; i < kMaxNewton; ++i) {
		const int64_t f = distFactorQ30(cam, r);
		const int64_t f2 = roundShift(f * f, kQ30);
		const int64_t h = roundShift(r * f2, kQ30) - rd;                         // q28
		const int64_t fp = cam.k1Q28 + roundShift(2 * int64_t{cam.k2Q28} * r, kQ28); // q28
		const int64_t g = f + roundShift(2 * r * fp, 26);                         // q30
		const int64_t hp = roundShift(f * g, kQ30);                               // q30
		if (hp <= 0)
			return false;
		int64_t step = 0;
		if (!divShiftRound(h, hp, kQ30, &step))
			return false;
		r -= step;
		if (r < 0)
			r = 0;
		if (r > cam.maxRQ28)
			r = cam.maxRQ28;
		if (abs64(step) <= kNewtonTolQ28) {
			converged = true;
			break;
		}
	}
	if (!converged)
		return false;
	const int64_t f = distFactorQ30(cam, r);
	if (f <= 0)
		return false;
	return divShiftRound(xd, f, kQ30, x) && divShiftRound(yd, f, kQ30, y);
}

// Unit vector (q30) along v (any scale, components < 2^62). Zero stays zero.
Vec3Dir unitQ30(const int64_t v[3])
{
	int32_t c[3];
	unitBlockQ30(v, 3, c);
	return Vec3Dir{c[0], c[1], c[2]};
}

// Camera-frame projection of a world point: x = q0/q2, y = q1/q2 in q28, with q = B (X - C).
// Scaling and overflow: |X - C| components < 2^30 (q16), B q30 <= 2^30 -> q < 3 * 2^60,
// exact; the quotient is bounded by |x| < 4 before dividing.
bool projectNorm(const CameraQ &cam, const Vec3Mm &p, int64_t *x, int64_t *y)
{
	const int64_t d[3] = {int64_t{p.x} - cam.centreMmQ16.x, int64_t{p.y} - cam.centreMmQ16.y,
			      int64_t{p.z} - cam.centreMmQ16.z};
	for (int64_t c : d)
		if (abs64(c) >= kMaxOffsetQ16)
			return false;
	int64_t q[3];
	for (int i = 0; i < 3; ++i)
		q[i] = cam.projQ30[i][0] * d[0] + cam.projQ30[i][1] * d[1] + cam.projQ30[i][2] * d[2];
	if (q[2] <= 0)
		return false;
	// |q0 / q2| < 4 keeps x within the lens domain's bound (r' <= 2) and the quotient small.
	if (abs64(q[0]) / 4 >= q[2] || abs64(q[1]) / 4 >= q[2])
		return false;
	return divShiftRound(q[0], q[2], kQ28, x) && divShiftRound(q[1], q[2], kQ28, y);
}

// Applies the lens to a normalised undistorted point (q28). R is held at maxR beyond the
// domain (the map is only monotone inside it). Scaling: |x| < 2^30, f < 2^31 -> < 2^61.
void distortNorm(const CameraQ &cam, int64_t x, int64_t y, int64_t *xo, int64_t *yo)
{
	int64_t r = roundShift(x * x + y * y, kQ28);
	if (r > cam.maxRQ28)
		r = cam.maxRQ28;
	const int64_t f = distFactorQ30(cam, r);
	*xo = roundShift(x * f, kQ30);
	*yo = roundShift(y * f, kQ30);
}

} // namespace

Vec3Dir unitVectorQ30(int64_t x, int64_t y, int64_t z)
{
	const int64_t v[3] = {x, y, z};
	return unitQ30(v);
}

// Long division of (r << shift) by ud, r < ud, in chunks: each chunk shifts in as many
// bits as ud's leading zeros leave room for (r < ud, so r << z fits for z = clz(ud)) and
// divides once; a den of 2^63 (no leading zero) goes one bit at a time. The quotient bits are
// the bit-serial division's, so the result is identical to it.
bool divShiftRound(int64_t num, int64_t den, int shift, int64_t *out)
{
	if (den == 0 || shift < 0 || shift > 62)
		return false;
	const bool neg = (num < 0) != (den < 0);
	const uint64_t un = num < 0 ? uint64_t(0) - uint64_t(num) : uint64_t(num);
	const uint64_t ud = den < 0 ? uint64_t(0) - uint64_t(den) : uint64_t(den);
	uint64_t q = un / ud;
	uint64_t r = un - q * ud;
	if (q >= (uint64_t{1} << (62 - shift)))
		return false;
	const int room = __builtin_clzll(ud);
	for (int left = shift; left > 0;) {
		if (room == 0) {  // ud = 2^63: r < 2^63, so 2r fits
			r <<= 1;
			q <<= 1;
			if (r >= ud) {
				r -= ud;
				q |= 1;
			}
			--left;
			continue;
		}
		const int k = left < room ? left : room;
		r <<= k;
		const uint64_t d = r / ud;
		q = (q << k) | d;
		r -= d * ud;
		left -= k;
	}
	if (r >= ud - r)  // 2r >= ud: half away from zero
		++q;
	if (q >= (uint64_t{1} << 62))
		return false;
	*out = neg ? -int64_t(q) : int64_t(q);
	return true;
}

bool undistortPixel(const CameraQ &cam, int32_t uQ16, int32_t vQ16, int32_t *outUQ16, int32_t *outVQ16)
{
	int64_t xd, yd, x, y;
	if (!toNorm(cam, uQ16, vQ16, &xd, &yd) || !undistortNorm(cam, xd, yd, &x, &y))
		return false;
	return fromNorm(cam, x, y, outUQ16, outVQ16);
}

void distortPixel(const CameraQ &cam, int32_t uQ16, int32_t vQ16, int32_t *outUQ16, int32_t *outVQ16)
{
	int64_t x, y, xo, yo;
	*outUQ16 = uQ16;
	*outVQ16 = vQ16;
	if (!toNorm(cam, uQ16, vQ16, &x, &y) || abs64(x) >= (int64_t{1} << 30) ||
	    abs64(y) >= (int64_t{1} << 30))
		return;
	distortNorm(cam, x, y, &xo, &yo);
	int32_t u, v;
	if (fromNorm(cam, xo, yo, &u, &v)) {
		*outUQ16 = u;
		*outVQ16 = v;
	}
}

// Scaling and overflow: n = (x, y, 1) in q28 with |x|,|y| <= 2^29 (r' <= 2); A q30 <= 2^30:
// each d_i < 3 * 2^59, then normalised by unitQ30. A failed undistortion gives a zero
// direction (the caller sees dirQ30 == 0).
RayQ pixelRay(const CameraQ &cam, int32_t uQ16, int32_t vQ16)
{
	RayQ ray;
	ray.originMmQ16 = cam.centreMmQ16;
	int64_t xd, yd, x, y;
	if (!toNorm(cam, uQ16, vQ16, &xd, &yd) || !undistortNorm(cam, xd, yd, &x, &y))
		return ray;
	const int64_t n[3] = {x, y, kOneQ28};
	int64_t d[3];
	for (int i = 0; i < 3; ++i)
		d[i] = cam.rayQ30[i][0] * n[0] + cam.rayQ30[i][1] * n[1] + cam.rayQ30[i][2] * n[2];
	ray.dirQ30 = unitQ30(d);
	return ray;
}

// Closest points of the lines a.o + t1 a.d and b.o + t2 b.d (unit directions):
//   n = da x db, w = ob - oa, t1 = (w x db).n / |n|^2, t2 = (w x da).n / |n|^2,
//   point = midpoint of the closest points (it minimises the sum of squared distances to
//   both lines), gap = |w.n| / |n|.
// valid = false when sin(angle) < 2^-9, when |w| components >= 2^30 (16 m), when a closest
// point lies behind its camera (t <= 0) or when the result leaves the q15_16 range.
// Scaling and overflow: n q60 (< 2^61) is block-shifted to n' with max component in
// [2^29, 2^30) (its scale cancels in every ratio); w x d q46 < 2^61 -> q16 (< 2^31);
// (w x d).n' <= |w x d||n'| < 3 * 2^60; |n'|^2 < 3 * 2^60; t q16 checked < 2^31;
// t d < 2^61 -> q16.
TriangulationQ triangulate(const RayQ &a, const RayQ &b)
{
	TriangulationQ res;
	const Vec3Dir &da = a.dirQ30;
	const Vec3Dir &db = b.dirQ30;
	const int64_t w[3] = {int64_t{b.originMmQ16.x} - a.originMmQ16.x,
			      int64_t{b.originMmQ16.y} - a.originMmQ16.y,
			      int64_t{b.originMmQ16.z} - a.originMmQ16.z};
	for (int64_t c : w)
		if (abs64(c) >= kMaxOffsetQ16)
			return res;
	const int64_t n[3] = {int64_t{da.y} * db.z - int64_t{da.z} * db.y,
			      int64_t{da.z} * db.x - int64_t{da.x} * db.z,
			      int64_t{da.x} * db.y - int64_t{da.y} * db.x};
	// sin^2 of the angle (q60, from n rounded to q30) against the threshold.
	int64_t sinSq = 0;
	for (int64_t c : n) {
		const int64_t c30 = roundShift(c, kQ30);
		sinSq += c30 * c30;
	}
	if (sinSq < kMinSinQ30 * kMinSinQ30)
		return res;
	// Block shift: n' = n >> s with max |n'_i| in [2^29, 2^30). n >= 2^50 here, so s >= 20.
	int64_t m = 0;
	for (int64_t c : n)
		m = abs64(c) > m ? abs64(c) : m;
	const int s = bitLength(uint64_t(m)) > 30 ? bitLength(uint64_t(m)) - 30 : 0;  // least s: m >> s < 2^30
	int64_t np[3];
	for (int i = 0; i < 3; ++i)
		np[i] = roundShift(n[i], s);
	const int64_t den = np[0] * np[0] + np[1] * np[1] + np[2] * np[2];

	auto crossQ16 = [&](const Vec3Dir &d, int64_t out[3]) {
		out[0] = roundShift(w[1] * d.z - w[2] * d.y, kQ30);
		out[1] = roundShift(w[2] * d.x - w[0] * d.z, kQ30);
		out[2] = roundShift(w[0] * d.y - w[1] * d.x, kQ30);
	};
	int64_t m1[3], m2[3];
	crossQ16(db, m1);
	crossQ16(da, m2);
	const int64_t num1 = m1[0] * np[0] + m1[1] * np[1] + m1[2] * np[2];
	const int64_t num2 = m2[0] * np[0] + m2[1] * np[1] + m2[2] * np[2];
	// t (q16) = num / den * 2^(60 - s): num is in 2^(76 - s), den in 2^(120 - 2s).
	int64_t t1 = 0, t2 = 0;
	if (!divShiftRound(num1, den, 60 - s, &t1) || !divShiftRound(num2, den, 60 - s, &t2))
		return res;
	if (t1 <= 0 || t2 <= 0 || !fitsQ16(t1) || !fitsQ16(t2))
		return res;
	const int64_t p1[3] = {a.originMmQ16.x + roundShift(t1 * da.x, kQ30),
			       a.originMmQ16.y + roundShift(t1 * da.y, kQ30),
			       a.originMmQ16.z + roundShift(t1 * da.z, kQ30)};
	const int64_t p2[3] = {b.originMmQ16.x + roundShift(t2 * db.x, kQ30),
			       b.originMmQ16.y + roundShift(t2 * db.y, kQ30),
			       b.originMmQ16.z + roundShift(t2 * db.z, kQ30)};
	int64_t mid[3];
	for (int i = 0; i < 3; ++i) {
		mid[i] = roundShift(p1[i] + p2[i], 1);
		if (!fitsQ16(mid[i]))
			return res;
	}
	uint64_t lenN = isqrt64(uint64_t(den));
	if (uint64_t(den) - lenN * lenN > lenN)
		++lenN;
	const int64_t wn = w[0] * np[0] + w[1] * np[1] + w[2] * np[2];
	const int64_t gap = roundDiv(abs64(wn), int64_t(lenN));
	res.pointMmQ16 = {int32_t(mid[0]), int32_t(mid[1]), int32_t(mid[2])};
	res.gapMmQ16 = fitsQ16(gap) ? int32_t(gap) : INT32_MAX;
	res.valid = true;
	return res;
}

bool projectPoint(const CameraQ &cam, const Vec3Mm &pMmQ16, int32_t *uQ16, int32_t *vQ16)
{
	int64_t x, y, xo, yo;
	if (!projectNorm(cam, pMmQ16, &x, &y))
		return false;
	if (roundShift(x * x + y * y, kQ28) > cam.maxRQ28)
		return false;
	distortNorm(cam, x, y, &xo, &yo);
	return fromNorm(cam, xo, yo, uQ16, vQ16);
}

} // namespace mocapi::dsp

namespace mocapi::dsp {

// Ray o + t d (unit d) against |X - c| = r:  w = o - c, b = d.w, t = -b -+ sqrt(b^2 - |w|^2 + r^2).
// Only t >= 0 counts (a ray, not a line). A tangent ray (discriminant exactly 0) gives 1 point.
// Scaling and overflow: |w| components and r < 2^30 (q16); d.w q46 < 2^61 -> q16; b^2 and
// |w|^2 q32 < 3 * 2^60, b^2 - |w|^2 <= 0 (Cauchy-Schwarz) so the discriminant is < 2^60;
// t q16 is checked < 2^31 before t d (< 2^61).
int raySphere(const RayQ &ray, const Vec3Mm &centreMmQ16, int32_t radiusMmQ16, Vec3Mm out[2])
{
	const int64_t w[3] = {int64_t{ray.originMmQ16.x} - centreMmQ16.x, int64_t{ray.originMmQ16.y} - centreMmQ16.y,
			      int64_t{ray.originMmQ16.z} - centreMmQ16.z};
	for (int64_t c : w)
		if (abs64(c) >= kMaxOffsetQ16)
			return 0;
	if (radiusMmQ16 <= 0 || int64_t{radiusMmQ16} >= kMaxOffsetQ16)
		return 0;
	const Vec3Dir &d = ray.dirQ30;
	const int64_t b = roundShift(w[0] * d.x + w[1] * d.y + w[2] * d.z, kQ30);
	const int64_t ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
	const int64_t disc = b * b - ww + int64_t{radiusMmQ16} * radiusMmQ16;
	if (disc < 0)
		return 0;
	uint64_t sq = isqrt64(uint64_t(disc));
	if (uint64_t(disc) - sq * sq > sq)
		++sq;
	const int64_t ts[2] = {-b - int64_t(sq), -b + int64_t(sq)};
	int count = 0;
	for (int i = 0; i < (disc == 0 ? 1 : 2); ++i) {
		const int64_t t = ts[i];
		if (t < 0 || !fitsQ16(t))
			continue;
		const int64_t p[3] = {ray.originMmQ16.x + roundShift(t * d.x, kQ30), ray.originMmQ16.y + roundShift(t * d.y, kQ30),
				      ray.originMmQ16.z + roundShift(t * d.z, kQ30)};
		if (!fitsQ16(p[0]) || !fitsQ16(p[1]) || !fitsQ16(p[2]))
			continue;
		out[count++] = {int32_t(p[0]), int32_t(p[1]), int32_t(p[2])};
	}
	return count;
}

// Approximation: the equal-area radius of the sphere's image under the local linearisation
// of the camera map (DLT + lens) at the centre P. Two orthonormal offsets e1, e2 perpendicular
// to the view direction, of length L = R D / sqrt(D^2 - R^2) (so each subtends the tangent-cone
// half-angle asin(R / D) exactly), are projected as P +- L e; with the half-differences
// g1, g2 (px) the radius is sqrt(|g1 x g2|). The area of the parallelogram does not depend on
// the choice of e1, e2. It ignores the off-axis ellipse's asymmetry and the lens curvature
// across the blob (both second order in R / D). Returns 0 when the camera is inside the sphere
// or a probe point does not project.
// Scaling and overflow: |P - C| components < 2^30 (q16): D^2 q32 < 3 * 2^60; R D < 2^61;
// L q16 < 2^31 checked; L e q46 < 2^61; g in px q16 checked < 2^30, so |g1 x g2| q32 < 2^61.
int32_t apparentRadiusPxQ16(const CameraQ &cam, const Vec3Mm &pMmQ16, int32_t radiusMmQ16)
{
	const int64_t u[3] = {int64_t{pMmQ16.x} - cam.centreMmQ16.x, int64_t{pMmQ16.y} - cam.centreMmQ16.y,
			      int64_t{pMmQ16.z} - cam.centreMmQ16.z};
	for (int64_t c : u)
		if (abs64(c) >= kMaxOffsetQ16)
			return 0;
	if (radiusMmQ16 <= 0)
		return 0;
	const int64_t r = radiusMmQ16;
	const int64_t d2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
	if (d2 <= r * r)
		return 0;
	const int64_t dist = int64_t(isqrt64(uint64_t(d2)));
	const int64_t side = int64_t(isqrt64(uint64_t(d2 - r * r)));
	if (side == 0)
		return 0;
	const int64_t len = roundDiv(r * dist, side);
	if (!fitsQ16(len))
		return 0;
	const Vec3Dir uh = unitQ30(u);
	// Cross with the world axis least aligned with the view direction.
	const int64_t ax = abs64(uh.x), ay = abs64(uh.y), az = abs64(uh.z);
	const int64_t axis[3] = {ax <= ay && ax <= az ? kOneQ30 : 0, ay < ax && ay <= az ? kOneQ30 : 0,
				 az < ax && az < ay ? kOneQ30 : 0};
	const int64_t c1[3] = {uh.y * axis[2] - uh.z * axis[1], uh.z * axis[0] - uh.x * axis[2],
			       uh.x * axis[1] - uh.y * axis[0]};
	const Vec3Dir e1 = unitQ30(c1);
	const int64_t c2[3] = {int64_t{uh.y} * e1.z - int64_t{uh.z} * e1.y, int64_t{uh.z} * e1.x - int64_t{uh.x} * e1.z,
			       int64_t{uh.x} * e1.y - int64_t{uh.y} * e1.x};
	const Vec3Dir e2 = unitQ30(c2);
	int64_t g[2][2];
	const Vec3Dir *es[2] = {&e1, &e2};
	for (int k = 0; k < 2; ++k) {
		const Vec3Dir &e = *es[k];
		const int64_t o[3] = {roundShift(len * e.x, kQ30), roundShift(len * e.y, kQ30), roundShift(len * e.z, kQ30)};
		const Vec3Mm plus = {int32_t(pMmQ16.x + o[0]), int32_t(pMmQ16.y + o[1]), int32_t(pMmQ16.z + o[2])};
		const Vec3Mm minus = {int32_t(pMmQ16.x - o[0]), int32_t(pMmQ16.y - o[1]), int32_t(pMmQ16.z - o[2])};
		if (!fitsQ16(int64_t{pMmQ16.x} + o[0]) || !fitsQ16(int64_t{pMmQ16.x} - o[0]) ||
		    !fitsQ16(int64_t{pMmQ16.y} + o[1]) || !fitsQ16(int64_t{pMmQ16.y} - o[1]) ||
		    !fitsQ16(int64_t{pMmQ16.z} + o[2]) || !fitsQ16(int64_t{pMmQ16.z} - o[2]))
			return 0;
		int32_t up, vp, um, vm;
		if (!projectPoint(cam, plus, &up, &vp) || !projectPoint(cam, minus, &um, &vm))
			return 0;
		g[k][0] = (int64_t{up} - um) / 2;
		g[k][1] = (int64_t{vp} - vm) / 2;
		if (abs64(g[k][0]) >= kMaxOffsetQ16 || abs64(g[k][1]) >= kMaxOffsetQ16)
			return 0;
	}
	const int64_t area = abs64(g[0][0] * g[1][1] - g[0][1] * g[1][0]);
	const int64_t rad = int64_t(isqrt64(uint64_t(area)));
	return fitsQ16(rad) ? int32_t(rad) : 0;
}

} // namespace mocapi::dsp
