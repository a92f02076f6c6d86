// Fixed-point camera geometry against the real-number camera model (calib_model) and a
// real-number least-squares triangulation, over random rigs covering the working volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/camera_q.hpp"
#include "dsp/geometry.hpp"
#include "support/look_at.hpp"
#include "support/report.hpp"

using namespace mocapi;

namespace {

using test::lookAtRotation;
using test::pinholeDlt;
using V3 = std::array<double, 3>;

V3 sub(V3 a, V3 b)
{
	return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
V3 add(V3 a, V3 b)
{
	return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
V3 mul(V3 a, double s)
{
	return {a[0] * s, a[1] * s, a[2] * s};
}
double dot(V3 a, V3 b)
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
V3 cross(V3 a, V3 b)
{
	return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(V3 a)
{
	return std::sqrt(dot(a, a));
}
V3 unit(V3 a)
{
	return mul(a, 1 / norm(a));
}

int32_t q16(double v)
{
	return int32_t(std::llround(v * 65536.0));
}
double fromQ16(int32_t v)
{
	return v / 65536.0;
}
dsp::Vec3Mm toQ16(V3 p)
{
	return {q16(p[0]), q16(p[1]), q16(p[2])};
}
V3 fromQ16(const dsp::Vec3Mm &p)
{
	return {fromQ16(p.x), fromQ16(p.y), fromQ16(p.z)};
}
V3 fromQ30(const dsp::Vec3Dir &p)
{
	return {p.x / 1073741824.0, p.y / 1073741824.0, p.z / 1073741824.0};
}

// A pinhole camera at `pos` looking at `target`, as calib_model's DLT + lens.
struct SimCam {
	fw::CalibCamera calib;
	V3 pos;
};

SimCam makeCam(std::mt19937_64 &rng, V3 pos, V3 target, bool hd)
{
	std::uniform_real_distribution<double> uni(0, 1);
	SimCam sc;
	fw::CalibCamera &c = sc.calib;
	c.name = "sim";
	c.width = hd ? 1280 : 640;
	c.height = hd ? 720 : 480;
	const double f = 400 + 800 * uni(rng);
	const double px = (c.width - 1) / 2.0 + 20 * (uni(rng) - 0.5);
	const double py = (c.height - 1) / 2.0 + 20 * (uni(rng) - 0.5);
	// Rotation: rows are the camera axes in world coordinates (x right, y down, z forward),
	// then a small roll about z.
	V3 up = {0, 1, 0};
	if (std::fabs(dot(up, unit(sub(target, pos)))) > 0.95)
		up = {1, 0, 0};
	double R[3][3];
	lookAtRotation(pos.data(), target.data(), up.data(), R);
	const V3 zc = {R[2][0], R[2][1], R[2][2]};
	const V3 xc = {R[0][0], R[0][1], R[0][2]}, yc = {R[1][0], R[1][1], R[1][2]};
	const double roll = 0.3 * (uni(rng) - 0.5);
	const V3 xr = add(mul(xc, std::cos(roll)), mul(yc, std::sin(roll)));
	const V3 yr = cross(zc, xr);
	for (int j = 0; j < 3; ++j) {
		R[0][j] = xr[size_t(j)];
		R[1][j] = yr[size_t(j)];
	}
	pinholeDlt(f, px, py, R, pos.data(), c.dlt.data());
	// Mild barrel distortion: 0-10 % radial shrink at the farthest corner, a small k2 share,
	// expressed with a user scale that is either the focal length or the half width.
	c.cx = px + 6 * (uni(rng) - 0.5);
	c.cy = py + 6 * (uni(rng) - 0.5);
	c.scale = uni(rng) < 0.5 ? f : c.width / 2.0;
	double corner = 0;
	for (double u : {-0.5, c.width - 0.5})
		for (double v : {-0.5, c.height - 0.5})
			corner = std::max(corner, std::hypot(u - c.cx, v - c.cy));
	const double rc2 = (corner / c.scale) * (corner / c.scale);
	const double shrink = 0.10 * uni(rng);
	const double share = 0.3 * uni(rng); // part of the shrink carried by k2
	c.k1 = -shrink * (1 - share) / rc2;
	c.k2 = -shrink * share / (rc2 * rc2);
	sc.pos = pos;
	return sc;
}

// Two cameras 1-3 m from the origin, 0.5-2 m apart, both looking near the origin.
void makeRig(std::mt19937_64 &rng, SimCam *a, SimCam *b)
{
	std::uniform_real_distribution<double> uni(0, 1);
	std::normal_distribution<double> gauss(0, 1);
	auto randUnit = [&] { return unit(V3{gauss(rng), gauss(rng), gauss(rng)}); };
	for (;;) {
		const V3 pa = mul(randUnit(), 1000 + 2000 * uni(rng));
		const V3 pb = add(pa, mul(randUnit(), 500 + 1500 * uni(rng)));
		const double nb = norm(pb);
		if (nb < 1000 || nb > 3000)
			continue;
		const V3 ta = {200 * (uni(rng) - 0.5), 200 * (uni(rng) - 0.5),
			       200 * (uni(rng) - 0.5)};
		const V3 tb = {200 * (uni(rng) - 0.5), 200 * (uni(rng) - 0.5),
			       200 * (uni(rng) - 0.5)};
		const bool hd = uni(rng) < 0.5;
		*a = makeCam(rng, pa, ta, hd);
		*b = makeCam(rng, pb, tb, uni(rng) < 0.5);
		return;
	}
}

bool inImage(const fw::CalibCamera &c, fw::Pixel p)
{
	return p.u >= 0 && p.v >= 0 && p.u <= c.width - 1 && p.v <= c.height - 1;
}

// Real-number reference: calib_model undistort, ray from the DLT inverse, and the point
// minimising the summed squared distance to both lines (normal equations).
struct RefRay {
	V3 o, d;
};

RefRay refRay(const fw::CalibCamera &c, fw::Pixel observed)
{
	const fw::Pixel p = fw::undistort(c, observed);
	// Check the reference itself converged (fixed-point iteration in calib_model).
	const fw::Pixel back = fw::distort(c, p);
	EXPECT_NEAR(back.u, observed.u, 1e-7);
	EXPECT_NEAR(back.v, observed.v, 1e-7);
	const auto &L = c.dlt;
	const double M[3][3] = {{L[0], L[1], L[2]}, {L[4], L[5], L[6]}, {L[8], L[9], L[10]}};
	// Solve M x = b by Cramer's rule.
	auto solve = [&](V3 b) {
		const V3 c0 = {M[0][0], M[1][0], M[2][0]}, c1 = {M[0][1], M[1][1], M[2][1]},
			 c2 = {M[0][2], M[1][2], M[2][2]};
		const double det = dot(c0, cross(c1, c2));
		return V3{dot(b, cross(c1, c2)) / det, dot(c0, cross(b, c2)) / det,
			  dot(c0, cross(c1, b)) / det};
	};
	RefRay r;
	r.o = mul(solve({L[3], L[7], 1.0}), -1);
	r.d = unit(solve({p.u, p.v, 1.0}));
	return r;
}

V3 refTriangulate(const RefRay &a, const RefRay &b, double *gap)
{
	double A[3][3] = {}, rhs[3] = {};
	for (const RefRay *r : {&a, &b})
		for (int i = 0; i < 3; ++i) {
			for (int j = 0; j < 3; ++j) {
				const double m =
				    (i == j ? 1.0 : 0.0) - r->d[size_t(i)] * r->d[size_t(j)];
				A[i][j] += m;
				rhs[i] += m * r->o[size_t(j)];
			}
		}
	const V3 c0 = {A[0][0], A[1][0], A[2][0]}, c1 = {A[0][1], A[1][1], A[2][1]},
		 c2 = {A[0][2], A[1][2], A[2][2]};
	const V3 bb = {rhs[0], rhs[1], rhs[2]};
	const double det = dot(c0, cross(c1, c2));
	const V3 x = {dot(bb, cross(c1, c2)) / det, dot(c0, cross(bb, c2)) / det,
		      dot(c0, cross(c1, bb)) / det};
	const V3 n = unit(cross(a.d, b.d));
	*gap = std::fabs(dot(sub(b.o, a.o), n));
	return x;
}

dsp::CameraQ toCamQ(const fw::CalibCamera &c)
{
	dsp::CameraQ q;
	std::string err;
	EXPECT_TRUE(fw::makeCameraQ(c, &q, &err)) << err;
	return q;
}

// Strong barrel terms fold far-off points back into the image; such a point is not
// really seen. Keep points whose observed pixel undistorts back to their own pixel.
bool unfolded(const fw::CalibCamera &c, const double X[3], fw::Pixel observed)
{
	fw::Pixel p;
	if (!fw::projectUndistorted(c, X, &p))
		return false;
	const fw::Pixel back = fw::undistort(c, observed);
	return std::hypot(back.u - p.u, back.v - p.v) < 1e-6;
}

// A random point of the +-1.5 m volume seen inside both images.
bool visiblePoint(std::mt19937_64 &rng, const SimCam &a, const SimCam &b, V3 *X, fw::Pixel *pa,
		  fw::Pixel *pb)
{
	std::uniform_real_distribution<double> vol(-1500, 1500);
	for (int tries = 0; tries < 2000; ++tries) {
		*X = {vol(rng), vol(rng), vol(rng)};
		if (norm(sub(*X, a.pos)) < 200 || norm(sub(*X, b.pos)) < 200)
			continue;
		if (fw::project(a.calib, X->data(), pa) && fw::project(b.calib, X->data(), pb) &&
		    inImage(a.calib, *pa) && inImage(b.calib, *pb) &&
		    unfolded(a.calib, X->data(), *pa) && unfolded(b.calib, X->data(), *pb))
			return true;
	}
	return false;
}

fw::Pixel quantised(fw::Pixel p)
{
	return {fromQ16(q16(p.u)), fromQ16(q16(p.v))};
}

} // namespace

TEST(Geometry, DivShiftRoundIsExactAndRounds)
{
	int64_t r = 0;
	ASSERT_TRUE(dsp::divShiftRound(1, 3, 30, &r));
	EXPECT_EQ(r, 357913941); // round(2^30 / 3)
	ASSERT_TRUE(dsp::divShiftRound(-1, 3, 30, &r));
	EXPECT_EQ(r, -357913941);
	ASSERT_TRUE(dsp::divShiftRound(3, 2, 0, &r));
	EXPECT_EQ(r, 2); // 1.5 rounds away from zero
	ASSERT_TRUE(dsp::divShiftRound(-3, 2, 0, &r));
	EXPECT_EQ(r, -2);
	EXPECT_FALSE(dsp::divShiftRound(1, 1, 62, &r));
	EXPECT_FALSE(dsp::divShiftRound(1, 0, 0, &r));
	std::mt19937_64 rng(7);
	for (int i = 0; i < 2000; ++i) {
		const int64_t n = int64_t(rng() >> 34) - (int64_t{1} << 29);
		const int64_t d = int64_t(rng() >> 40) + 1;
		const int s = int(rng() % 20);
		ASSERT_TRUE(dsp::divShiftRound(n, d, s, &r));
		const double ref = std::ldexp(double(n), s) / double(d);
		EXPECT_LE(std::fabs(double(r) - ref), 0.5 + 1e-6 * std::fabs(ref));
	}
}

// The reference divShiftRound's chunked division must match bit for bit: restoring division
// one quotient bit at a time over the whole dividend |num| * 2^shift (up to 125 bits, held in
// two words), then rounding half away from zero, then the range check.
bool divShiftRoundSerial(int64_t num, int64_t den, int shift, int64_t *out)
{
	if (den == 0 || shift < 0 || shift > 62)
		return false;
	const auto magnitude = [](int64_t v) { return v < 0 ? ~uint64_t(v) + 1 : uint64_t(v); };
	const uint64_t divisor = magnitude(den);
	const uint64_t dividendHigh = shift == 0 ? 0 : magnitude(num) >> (64 - shift);
	const uint64_t dividendLow = magnitude(num) << shift;
	uint64_t quotient = 0, remainder = 0;
	bool tooLarge = false; // a quotient bit at 2^62 or above
	for (int bit = 127; bit >= 0; --bit) {
		const uint64_t next =
		    bit >= 64 ? (dividendHigh >> (bit - 64)) & 1 : (dividendLow >> bit) & 1;
		remainder = (remainder << 1) | next; // remainder < divisor <= 2^63 before: fits
		tooLarge = tooLarge || (quotient >> 61) != 0;
		quotient <<= 1;
		if (remainder >= divisor) {
			remainder -= divisor;
			quotient |= 1;
		}
	}
	if (2 * remainder >= divisor) // remainder < 2^63: 2 * remainder fits
		++quotient;
	if (tooLarge || quotient >= (uint64_t{1} << 62))
		return false;
	*out = (num < 0) != (den < 0) ? -int64_t(quotient) : int64_t(quotient);
	return true;
}

// Same success and same result as the bit-serial division, over numerators and denominators
// of every magnitude (den = +-2^63 and INT64_MIN-adjacent included) and every shift.
TEST(Geometry, DivShiftRoundMatchesBitSerialDivision)
{
	std::mt19937_64 rng(17);
	auto anyMagnitude = [&] {
		const int bits = int(rng() % 64);
		const uint64_t v = bits == 0 ? 0 : rng() >> (64 - bits);
		return (rng() & 1) ? int64_t(0) - int64_t(v) : int64_t(v);
	};
	const int64_t edges[] = {1,
				 -1,
				 2,
				 3,
				 7,
				 (int64_t{1} << 31) - 1,
				 int64_t{1} << 32,
				 (int64_t{1} << 62) + 1,
				 INT64_MAX,
				 INT64_MIN + 1,
				 -(int64_t{1} << 62)};
	int64_t a = 0, b = 0;
	for (int i = 0; i < 400000; ++i) {
		const int64_t n = i < 121 ? edges[i % 11] : anyMagnitude();
		int64_t d = i < 121 ? edges[i / 11] : anyMagnitude();
		if (d == 0)
			d = 1;
		const int s = int(rng() % 63);
		a = b = 12345;
		const bool okA = dsp::divShiftRound(n, d, s, &a);
		const bool okB = divShiftRoundSerial(n, d, s, &b);
		ASSERT_EQ(okA, okB) << n << " / " << d << " << " << s;
		ASSERT_EQ(a, b) << n << " / " << d << " << " << s;
	}
	// The one denominator without a leading zero: |den| = 2^63 (INT64_MIN).
	for (int s = 0; s <= 62; ++s)
		for (int64_t n : {int64_t{1}, int64_t{3}, INT64_MAX, -(int64_t{1} << 40)}) {
			const bool okA = dsp::divShiftRound(n, INT64_MIN, s, &a);
			const bool okB = divShiftRoundSerial(n, INT64_MIN, s, &b);
			ASSERT_EQ(okA, okB);
			if (okA) {
				ASSERT_EQ(a, b);
			}
		}
}

// isqrt64 (seeded Newton) equals the bit-serial root everywhere: every v below 2^20, squares
// of every root magnitude and their neighbours, and random values of every bit length.
TEST(Geometry, IsqrtMatchesBitSerialRoot)
{
	for (uint64_t v = 0; v < (uint64_t{1} << 20); ++v)
		ASSERT_EQ(dsp::isqrt64(v), dsp::isqrt64Serial(v)) << v;
	std::mt19937_64 rng(23);
	for (int i = 0; i < 200000; ++i) {
		const uint64_t r = rng() >> (32 + rng() % 32);
		for (uint64_t v : {r * r - 1, r * r, r * r + 1, r * r + 2 * r, r * r + 2 * r + 1})
			ASSERT_EQ(dsp::isqrt64(v), dsp::isqrt64Serial(v)) << v;
		const uint64_t x = rng() >> (rng() % 64);
		ASSERT_EQ(dsp::isqrt64(x), dsp::isqrt64Serial(x)) << x;
	}
	for (uint64_t v : {~uint64_t{0}, ~uint64_t{0} - 1, uint64_t{0xFFFFFFFE00000001},
			   uint64_t{0xFFFFFFFE00000000}})
		EXPECT_EQ(dsp::isqrt64(v), dsp::isqrt64Serial(v)) << v;
}

TEST(Geometry, MakeCameraQRejectsBadCameras)
{
	std::mt19937_64 rng(11);
	SimCam a, b;
	makeRig(rng, &a, &b);
	dsp::CameraQ q;
	std::string err;
	fw::CalibCamera c = a.calib;
	ASSERT_TRUE(fw::makeCameraQ(c, &q, &err)) << err;
	c.dlt = {};
	EXPECT_FALSE(fw::makeCameraQ(c, &q, &err));
	EXPECT_FALSE(err.empty());
	c = a.calib;
	c.k1 = -5.0 / ((c.width / c.scale) * (c.width / c.scale)); // folds inside the image
	EXPECT_FALSE(fw::makeCameraQ(c, &q, &err));
	c = a.calib;
	c.scale = 0;
	EXPECT_FALSE(fw::makeCameraQ(c, &q, &err));
}

TEST(Geometry, CameraCentreMatchesRig)
{
	std::mt19937_64 rng(12);
	for (int i = 0; i < 200; ++i) {
		SimCam a, b;
		makeRig(rng, &a, &b);
		const dsp::CameraQ qa = toCamQ(a.calib);
		EXPECT_LT(norm(sub(fromQ16(qa.centreMmQ16), a.pos)), 1e-3);
	}
}

TEST(Geometry, UndistortAndDistortMatchReference)
{
	std::mt19937_64 rng(13);
	std::uniform_real_distribution<double> uni(0, 1);
	double worstU = 0, worstD = 0;
	for (int i = 0; i < 300; ++i) {
		SimCam a, b;
		makeRig(rng, &a, &b);
		const dsp::CameraQ q = toCamQ(a.calib);
		for (int k = 0; k < 20; ++k) {
			const fw::Pixel obs = quantised(
			    {uni(rng) * (a.calib.width - 1), uni(rng) * (a.calib.height - 1)});
			int32_t u, v;
			ASSERT_TRUE(dsp::undistortPixel(q, q16(obs.u), q16(obs.v), &u, &v));
			const fw::Pixel ref = fw::undistort(a.calib, obs);
			worstU =
			    std::max(worstU, std::hypot(fromQ16(u) - ref.u, fromQ16(v) - ref.v));
			const fw::Pixel und = quantised(ref);
			dsp::distortPixel(q, q16(und.u), q16(und.v), &u, &v);
			const fw::Pixel refD = fw::distort(a.calib, und);
			worstD =
			    std::max(worstD, std::hypot(fromQ16(u) - refD.u, fromQ16(v) - refD.v));
		}
	}
	mocapi::test::report("worst undistort error %.3g px, distort error %.3g px\n", worstU,
			     worstD);
	EXPECT_LT(worstU, 1e-3);
	EXPECT_LT(worstD, 1e-3);
}

TEST(Geometry, ProjectPointMatchesReference)
{
	std::mt19937_64 rng(14);
	double worst = 0;
	int count = 0;
	for (int i = 0; i < 400; ++i) {
		SimCam a, b;
		makeRig(rng, &a, &b);
		const dsp::CameraQ qa = toCamQ(a.calib);
		for (int k = 0; k < 10; ++k) {
			V3 X;
			fw::Pixel pa, pb;
			if (!visiblePoint(rng, a, b, &X, &pa, &pb))
				continue;
			const dsp::Vec3Mm Xq = toQ16(X);
			const V3 Xr = fromQ16(Xq); // the reference sees the same quantised point
			fw::Pixel ref;
			ASSERT_TRUE(fw::project(a.calib, Xr.data(), &ref));
			int32_t u, v;
			ASSERT_TRUE(dsp::projectPoint(qa, Xq, &u, &v));
			worst = std::max(worst, std::hypot(fromQ16(u) - ref.u, fromQ16(v) - ref.v));
			++count;
		}
	}
	mocapi::test::report("projectPoint: %d points, worst error %.3g px\n", count, worst);
	EXPECT_GT(count, 3000);
	EXPECT_LT(worst, 0.01);
}

TEST(Geometry, ProjectPointRejectsPointsBehind)
{
	std::mt19937_64 rng(15);
	SimCam a, b;
	makeRig(rng, &a, &b);
	const dsp::CameraQ qa = toCamQ(a.calib);
	// A point behind the camera: mirror the origin through the camera centre.
	const V3 behind = mul(a.pos, 2.0);
	int32_t u, v;
	EXPECT_FALSE(dsp::projectPoint(qa, toQ16(behind), &u, &v));
	EXPECT_TRUE(dsp::projectPoint(qa, toQ16({0, 0, 0}), &u, &v));
}

TEST(Geometry, PixelRayPointsAtTheObservedPoint)
{
	std::mt19937_64 rng(16);
	double worst = 0;
	for (int i = 0; i < 200; ++i) {
		SimCam a, b;
		makeRig(rng, &a, &b);
		const dsp::CameraQ qa = toCamQ(a.calib);
		for (int k = 0; k < 10; ++k) {
			V3 X;
			fw::Pixel pa, pb;
			if (!visiblePoint(rng, a, b, &X, &pa, &pb))
				continue;
			const dsp::RayQ ray = dsp::pixelRay(qa, q16(pa.u), q16(pa.v));
			const V3 d = fromQ30(ray.dirQ30);
			EXPECT_NEAR(norm(d), 1.0, 1e-8);
			const V3 toX = unit(sub(X, a.pos));
			EXPECT_GT(dot(d, toX), 0.0);
			worst = std::max(worst, norm(cross(d, toX)));
		}
	}
	// Only the q16 pixel rounding separates them: < 2^-17 px / 400 px.
	mocapi::test::report("pixelRay: worst angle to the true point %.3g rad\n", worst);
	EXPECT_LT(worst, 1e-7);
}

TEST(Geometry, TriangulationMatchesRealNumberReference)
{
	std::mt19937_64 rng(17);
	double worst = 0, worstGap = 0, worstTrue = 0;
	int count = 0, rigs = 0;
	for (int i = 0; i < 3000; ++i) {
		SimCam a, b;
		makeRig(rng, &a, &b);
		const dsp::CameraQ qa = toCamQ(a.calib);
		const dsp::CameraQ qb = toCamQ(b.calib);
		++rigs;
		for (int k = 0; k < 6; ++k) {
			V3 X;
			fw::Pixel pa, pb;
			if (!visiblePoint(rng, a, b, &X, &pa, &pb))
				continue;
			// Both sides get the same observed (q16) pixels; add centroid-like noise so
			// the rays do not meet exactly.
			std::normal_distribution<double> noise(0, 0.2);
			pa = quantised({pa.u + noise(rng), pa.v + noise(rng)});
			pb = quantised({pb.u + noise(rng), pb.v + noise(rng)});
			double gapRef = 0;
			const V3 ref =
			    refTriangulate(refRay(a.calib, pa), refRay(b.calib, pb), &gapRef);
			const dsp::RayQ ra = dsp::pixelRay(qa, q16(pa.u), q16(pa.v));
			const dsp::RayQ rb = dsp::pixelRay(qb, q16(pb.u), q16(pb.v));
			const dsp::TriangulationQ t = dsp::triangulate(ra, rb);
			ASSERT_TRUE(t.valid);
			const double e = norm(sub(fromQ16(t.pointMmQ16), ref));
			worst = std::max(worst, e);
			worstGap = std::max(worstGap, std::fabs(fromQ16(t.gapMmQ16) - gapRef));
			worstTrue = std::max(worstTrue, norm(sub(ref, X)));
			++count;
		}
	}
	mocapi::test::report(
	    "triangulate: %d points over %d rigs, worst |fixed - reference| %.4g mm, "
	    "worst gap error %.4g mm (reference vs truth with 0.2 px noise: %.1f mm)\n",
	    count, rigs, worst, worstGap, worstTrue);
	EXPECT_GT(count, 12000);
	EXPECT_LT(worst, 0.1);
	EXPECT_LT(worstGap, 0.1);
}

TEST(Geometry, TriangulationRejectsParallelAndBehind)
{
	dsp::RayQ a, b;
	a.originMmQ16 = toQ16({0, 0, 0});
	b.originMmQ16 = toQ16({1000, 0, 0});
	a.dirQ30 = {0, 0, 1 << 30};
	b.dirQ30 = {0, 0, 1 << 30};
	EXPECT_FALSE(dsp::triangulate(a, b).valid);
	// Nearly parallel: 0.05 degrees apart.
	const double ang = 0.05 * M_PI / 180;
	b.dirQ30 = {int32_t(std::llround(-std::sin(ang) * 1073741824.0)), 0,
		    int32_t(std::llround(std::cos(ang) * 1073741824.0))};
	EXPECT_FALSE(dsp::triangulate(a, b).valid);
	// Converging rays meet at (500, 0, 2000), gap 0.
	const V3 da = unit({500, 0, 2000}), db = unit({-500, 0, 2000});
	a.dirQ30 = {int32_t(std::llround(da[0] * 1073741824.0)), 0,
		    int32_t(std::llround(da[2] * 1073741824.0))};
	b.dirQ30 = {int32_t(std::llround(db[0] * 1073741824.0)), 0,
		    int32_t(std::llround(db[2] * 1073741824.0))};
	dsp::TriangulationQ t = dsp::triangulate(a, b);
	ASSERT_TRUE(t.valid);
	EXPECT_LT(norm(sub(fromQ16(t.pointMmQ16), {500, 0, 2000})), 1e-3);
	EXPECT_LT(fromQ16(t.gapMmQ16), 1e-3);
	// Offset one ray by 10 mm in y: gap 10, midpoint at y = 5.
	b.originMmQ16 = toQ16({1000, 10, 0});
	t = dsp::triangulate(a, b);
	ASSERT_TRUE(t.valid);
	EXPECT_NEAR(fromQ16(t.gapMmQ16), 10.0, 1e-3);
	EXPECT_NEAR(fromQ16(t.pointMmQ16.y), 5.0, 1e-3);
	// Diverging rays meet behind both cameras.
	a.dirQ30.x = -a.dirQ30.x;
	a.dirQ30.z = -a.dirQ30.z;
	b.dirQ30.x = -b.dirQ30.x;
	b.dirQ30.z = -b.dirQ30.z;
	EXPECT_FALSE(dsp::triangulate(a, b).valid);
}

TEST(Geometry, RaySphereMatchesReference)
{
	std::mt19937_64 rng(18);
	std::uniform_real_distribution<double> uni(-1, 1);
	double worst = 0;
	int hits2 = 0, misses = 0;
	for (int i = 0; i < 5000; ++i) {
		const V3 o = {1500 * uni(rng), 1500 * uni(rng), 1500 * uni(rng)};
		const V3 c = {1000 * uni(rng), 1000 * uni(rng), 1000 * uni(rng)};
		const double r = 200 + 150 * uni(rng);
		// Aim near the sphere so most rays hit.
		const V3 aim = add(c, {r * 1.2 * uni(rng), r * 1.2 * uni(rng), r * 1.2 * uni(rng)});
		const V3 d = unit(sub(aim, o));
		dsp::RayQ ray;
		ray.originMmQ16 = toQ16(o);
		ray.dirQ30 = {int32_t(std::llround(d[0] * 1073741824.0)),
			      int32_t(std::llround(d[1] * 1073741824.0)),
			      int32_t(std::llround(d[2] * 1073741824.0))};
		// Reference on the same quantised inputs.
		const V3 oq = fromQ16(ray.originMmQ16), dq = fromQ30(ray.dirQ30),
			 cq = fromQ16(toQ16(c));
		const double rq = fromQ16(q16(r));
		const V3 w = sub(oq, cq);
		const double b = dot(dq, w), disc = b * b - dot(w, w) + rq * rq;
		std::vector<V3> ref;
		if (disc > 0)
			for (double t : {-b - std::sqrt(disc), -b + std::sqrt(disc)})
				if (t >= 0)
					ref.push_back(add(oq, mul(dq, t)));
		dsp::Vec3Mm out[2];
		const int n = dsp::raySphere(ray, toQ16(c), q16(r), out);
		// Grazing rays (discriminant within rounding of 0) may legitimately differ.
		if (std::fabs(disc) < 1.0)
			continue;
		ASSERT_EQ(n, int(ref.size()));
		for (int k = 0; k < n; ++k) {
			const double e = norm(sub(fromQ16(out[k]), ref[size_t(k)]));
			worst = std::max(worst, e);
			EXPECT_NEAR(norm(sub(fromQ16(out[k]), cq)), rq, 0.01);
		}
		hits2 += n == 2;
		misses += n == 0;
	}
	mocapi::test::report("raySphere: %d two-point hits, %d misses, worst error %.3g mm\n",
			     hits2, misses, worst);
	EXPECT_GT(hits2, 1000);
	EXPECT_GT(misses, 100);
	EXPECT_LT(worst, 0.01);
}

// The true silhouette: the tangent circle of the cone from the camera centre, projected with
// calib_model, and the radius of the circle of equal area.
double refApparentRadius(const fw::CalibCamera &c, V3 cam, V3 P, double R)
{
	const V3 u = sub(P, cam);
	const double D = norm(u);
	const V3 uh = mul(u, 1 / D);
	const V3 q = sub(P, mul(uh, R * R / D));
	const double a = R * std::sqrt(1 - R * R / (D * D));
	V3 e1 = unit(cross(uh, std::fabs(uh[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0}));
	V3 e2 = cross(uh, e1);
	const int N = 256;
	std::vector<fw::Pixel> poly;
	for (int i = 0; i < N; ++i) {
		const double th = 2 * M_PI * i / N;
		const V3 X = add(q, add(mul(e1, a * std::cos(th)), mul(e2, a * std::sin(th))));
		fw::Pixel p;
		if (!fw::project(c, X.data(), &p))
			return -1;
		poly.push_back(p);
	}
	double area = 0;
	for (int i = 0; i < N; ++i) {
		const fw::Pixel &p0 = poly[size_t(i)], &p1 = poly[size_t((i + 1) % N)];
		area += p0.u * p1.v - p1.u * p0.v;
	}
	return std::sqrt(std::fabs(area) / 2 / M_PI);
}

TEST(Geometry, ApparentRadiusMatchesSilhouette)
{
	std::mt19937_64 rng(19);
	std::uniform_real_distribution<double> uni(0, 1);
	double worstRel = 0, worstAbs = 0;
	int count = 0;
	for (int i = 0; i < 300; ++i) {
		SimCam a, b;
		makeRig(rng, &a, &b);
		const dsp::CameraQ qa = toCamQ(a.calib);
		for (int k = 0; k < 10; ++k) {
			V3 X;
			fw::Pixel pa, pb;
			if (!visiblePoint(rng, a, b, &X, &pa, &pb))
				continue;
			const double R = 10 + 20 * uni(rng); // marker radius 10-30 mm
			if (norm(sub(X, a.pos)) < 10 * R)
				continue;
			const double ref = refApparentRadius(a.calib, a.pos, X, R);
			if (ref < 0)
				continue;
			const double got = fromQ16(dsp::apparentRadiusPxQ16(qa, toQ16(X), q16(R)));
			worstAbs = std::max(worstAbs, std::fabs(got - ref));
			worstRel = std::max(worstRel, std::fabs(got - ref) / ref);
			++count;
		}
	}
	mocapi::test::report("apparentRadius: %d spheres, worst error %.3g px, %.3g %% relative\n",
			     count, worstAbs, 100 * worstRel);
	EXPECT_GT(count, 2000);
	EXPECT_LT(worstRel, 0.002);
	// Camera inside the sphere: no image radius.
	SimCam a, b;
	makeRig(rng, &a, &b);
	EXPECT_EQ(dsp::apparentRadiusPxQ16(toCamQ(a.calib), toQ16(a.pos), q16(50)), 0);
}

TEST(Geometry, PixelOutsideLensDomainGivesInvalidRay)
{
	std::mt19937_64 rng(20);
	SimCam a, b;
	makeRig(rng, &a, &b);
	const dsp::CameraQ qa = toCamQ(a.calib);
	const dsp::CameraQ qb = toCamQ(b.calib);
	// Far beyond every corner: not undistortable, zero direction, no triangulation.
	const dsp::RayQ bad = dsp::pixelRay(qa, q16(-20000), q16(-20000));
	EXPECT_FALSE(dsp::rayValid(bad));
	int32_t u, v;
	EXPECT_FALSE(dsp::undistortPixel(qa, q16(-20000), q16(-20000), &u, &v));
	const dsp::RayQ good =
	    dsp::pixelRay(qb, q16(b.calib.width / 2.0), q16(b.calib.height / 2.0));
	EXPECT_TRUE(dsp::rayValid(good));
	EXPECT_FALSE(dsp::triangulate(bad, good).valid);
	// Image corners are always inside the domain.
	for (double cu : {0.0, a.calib.width - 1.0})
		for (double cv : {0.0, a.calib.height - 1.0})
			EXPECT_TRUE(dsp::rayValid(dsp::pixelRay(qa, q16(cu), q16(cv))));
}
