// Fixed-point quaternions against hand-computed values and a real-number reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "dsp/geometry.hpp"
#include "dsp/quat.hpp"
#include "support/report.hpp"

using namespace mocapi;
using dsp::QuatQ30;
using dsp::Vec3Dir;
using dsp::Vec3Mm;

namespace {

using V3 = std::array<double, 3>;
using Q4 = std::array<double, 4>;  // w, x, y, z

constexpr double kQ30 = 1073741824.0;
constexpr double kRadToDeg = 180.0 / M_PI;

double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }
V3 unit(V3 a)
{
	const double n = norm(a);
	return {a[0] / n, a[1] / n, a[2] / n};
}
double angleDeg(V3 a, V3 b) { return std::atan2(norm(cross(a, b)), dot(a, b)) * kRadToDeg; }

Vec3Dir toQ30(V3 v) { return {int32_t(std::llround(v[0] * kQ30)), int32_t(std::llround(v[1] * kQ30)), int32_t(std::llround(v[2] * kQ30))}; }
Vec3Mm toQ16(V3 v) { return {int32_t(std::llround(v[0] * 65536)), int32_t(std::llround(v[1] * 65536)), int32_t(std::llround(v[2] * 65536))}; }
V3 fromQ30(Vec3Dir v) { return {v.x / kQ30, v.y / kQ30, v.z / kQ30}; }
Q4 fromQ(QuatQ30 q) { return {q.w / kQ30, q.x / kQ30, q.y / kQ30, q.z / kQ30}; }
QuatQ30 toQ(Q4 q)
{
	return {int32_t(std::llround(q[0] * kQ30)), int32_t(std::llround(q[1] * kQ30)), int32_t(std::llround(q[2] * kQ30)),
		int32_t(std::llround(q[3] * kQ30))};
}
double qnorm(Q4 q) { return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]); }

Q4 refMul(Q4 a, Q4 b)
{
	return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
		a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
V3 refRotate(Q4 q, V3 v)
{
	const Q4 p = refMul(refMul(q, {0, v[0], v[1], v[2]}), {q[0], -q[1], -q[2], -q[3]});
	return {p[1], p[2], p[3]};
}

V3 randUnit(std::mt19937_64 &rng)
{
	std::normal_distribution<double> g(0, 1);
	return unit({g(rng), g(rng), g(rng)});
}
Q4 randQuat(std::mt19937_64 &rng)
{
	std::normal_distribution<double> g(0, 1);
	Q4 q = {g(rng), g(rng), g(rng), g(rng)};
	const double n = qnorm(q);
	for (double &c : q)
		c /= n;
	return q;
}

} // namespace

TEST(Quat, HamiltonProductOrder)
{
	const QuatQ30 i = {0, 1 << 30, 0, 0}, j = {0, 0, 1 << 30, 0}, k = {0, 0, 0, 1 << 30};
	auto eq = [](QuatQ30 a, QuatQ30 b) { return a.w == b.w && a.x == b.x && a.y == b.y && a.z == b.z; };
	EXPECT_TRUE(eq(dsp::quatMul(i, j), k));
	EXPECT_TRUE(eq(dsp::quatMul(j, k), i));
	EXPECT_TRUE(eq(dsp::quatMul(k, i), j));
	EXPECT_TRUE(eq(dsp::quatMul(j, i), (QuatQ30{0, 0, 0, -(1 << 30)})));
	EXPECT_TRUE(eq(dsp::quatMul(i, i), (QuatQ30{-(1 << 30), 0, 0, 0})));
	// Hand-computed: (1 + i)/sqrt2 * (1 + j)/sqrt2 = (1 + i + j + k) / 2.
	const int32_t h = 759250125;  // round(2^30 / sqrt(2))
	const QuatQ30 p = dsp::quatMul({h, h, 0, 0}, {h, 0, h, 0});
	for (int32_t c : {p.w, p.x, p.y, p.z})
		EXPECT_NEAR(c, 1 << 29, 2);
	// Random products against the reference.
	std::mt19937_64 rng(1);
	for (int n = 0; n < 2000; ++n) {
		const Q4 a = randQuat(rng), b = randQuat(rng);
		const Q4 ref = refMul(a, b), got = fromQ(dsp::quatMul(toQ(a), toQ(b)));
		for (int c = 0; c < 4; ++c)
			EXPECT_NEAR(got[size_t(c)], ref[size_t(c)], 4e-9);
	}
}

TEST(Quat, RotateMatchesReferenceAndIsActive)
{
	// 90 degrees about z takes x onto y (active, right-handed).
	const int32_t h = 759250125;  // round(2^30 / sqrt(2))
	const Vec3Dir r = dsp::quatRotate({h, 0, 0, h}, Vec3Dir{1 << 30, 0, 0});
	EXPECT_NEAR(r.x, 0, 4);
	EXPECT_NEAR(r.y, 1 << 30, 4);
	EXPECT_NEAR(r.z, 0, 4);
	std::mt19937_64 rng(2);
	double worst = 0;
	for (int n = 0; n < 5000; ++n) {
		const Q4 q = randQuat(rng);
		const V3 v = randUnit(rng);
		const V3 ref = refRotate(q, v);
		const V3 got = fromQ30(dsp::quatRotate(toQ(q), toQ30(v)));
		worst = std::max(worst, norm({got[0] - ref[0], got[1] - ref[1], got[2] - ref[2]}));
		// mm q16 vectors rotate too (any format).
		const V3 mm = {v[0] * 1500, v[1] * 1500, v[2] * 1500};
		const Vec3Mm g = dsp::quatRotate(toQ(q), toQ16(mm));
		const V3 refMm = refRotate(q, mm);
		EXPECT_NEAR(g.x / 65536.0, refMm[0], 1e-4);
		EXPECT_NEAR(g.y / 65536.0, refMm[1], 1e-4);
		EXPECT_NEAR(g.z / 65536.0, refMm[2], 1e-4);
	}
	EXPECT_LT(worst, 1e-8);
}

TEST(Quat, NormalizeAndNormPreserved)
{
	std::mt19937_64 rng(3);
	QuatQ30 acc;
	double worst = 0;
	for (int n = 0; n < 5000; ++n) {
		acc = dsp::quatNormalize(dsp::quatMul(acc, toQ(randQuat(rng))));
		worst = std::max(worst, std::fabs(qnorm(fromQ(acc)) - 1));
	}
	EXPECT_LT(worst, 4e-9);
	// Any scale normalises to the same direction.
	const QuatQ30 big = dsp::quatNormalize({3 << 20, 4 << 20, 0, 0});
	EXPECT_NEAR(big.w, 0.6 * kQ30, 2);
	EXPECT_NEAR(big.x, 0.8 * kQ30, 2);
	const QuatQ30 zero = dsp::quatNormalize({0, 0, 0, 0});
	EXPECT_EQ(zero.w, 1 << 30);
}

TEST(Quat, ShortestArcMatchesReference)
{
	std::mt19937_64 rng(4);
	double worstRot = 0, worstQ = 0, worstNorm = 0;
	for (int n = 0; n < 20000; ++n) {
		const V3 a0 = randUnit(rng), b0 = randUnit(rng);
		// Mixed lengths and formats: a as q30 unit, b as an arbitrary-length mm vector; the
		// reference uses the same quantised inputs.
		const Vec3Dir aq = toQ30(a0);
		const Vec3Mm bq = toQ16({b0[0] * 300, b0[1] * 300, b0[2] * 300});
		const V3 a = unit(fromQ30(aq)), b = unit({double(bq.x), double(bq.y), double(bq.z)});
		const QuatQ30 q = dsp::shortestArc(aq, bq);
		const V3 rot = fromQ30(dsp::quatRotate(q, toQ30(a)));
		worstRot = std::max(worstRot, angleDeg(rot, b));
		const V3 c = cross(a, b);
		Q4 ref = {1 + dot(a, b), c[0], c[1], c[2]};
		const double rn = qnorm(ref);
		for (double &x : ref)
			x /= rn;
		const Q4 got = fromQ(q);
		for (int k = 0; k < 4; ++k)
			worstQ = std::max(worstQ, std::fabs(got[size_t(k)] - ref[size_t(k)]));
		worstNorm = std::max(worstNorm, std::fabs(qnorm(got) - 1));
	}
	mocapi::test::report("shortestArc: worst rotated-rest error %.3g deg, component error %.3g, norm error %.3g\n",
		    worstRot, worstQ, worstNorm);
	EXPECT_LT(worstRot, 1e-5);
	EXPECT_LT(worstQ, 1e-7);
	EXPECT_LT(worstNorm, 4e-9);
}

TEST(Quat, ShortestArcAntiparallel)
{
	const Vec3Dir down = {0, -(1 << 30), 0}, up = {0, 1 << 30, 0};
	// No hint: the documented fixed axis, a x e_x = (0, 0, 1) for a = (0, -1, 0).
	QuatQ30 q = dsp::shortestArc(down, up);
	EXPECT_EQ(q.w, 0);
	EXPECT_EQ(q.x, 0);
	EXPECT_EQ(q.y, 0);
	EXPECT_EQ(q.z, 1 << 30);
	V3 r = fromQ30(dsp::quatRotate(q, down));
	EXPECT_LT(angleDeg(r, {0, 1, 0}), 1e-6);
	// Hint about x (slightly tilted): the axis is its part perpendicular to a.
	const QuatQ30 hint = dsp::quatNormalize({1 << 29, 1 << 29, 1 << 26, 0});
	q = dsp::shortestArc(down, up, &hint);
	EXPECT_EQ(q.w, 0);
	EXPECT_NEAR(q.x, 1 << 30, 2);
	EXPECT_EQ(q.y, 0);
	EXPECT_EQ(q.z, 0);
	r = fromQ30(dsp::quatRotate(q, down));
	EXPECT_LT(angleDeg(r, {0, 1, 0}), 1e-6);
	// A hint along a itself is unusable: fixed axis again.
	const QuatQ30 bad = {0, 0, 1 << 30, 0};
	q = dsp::shortestArc(down, up, &bad);
	EXPECT_EQ(q.z, 1 << 30);
	// Random antiparallel pairs: a rotation by pi about an axis perpendicular to a.
	std::mt19937_64 rng(5);
	for (int n = 0; n < 2000; ++n) {
		const Vec3Dir aq = toQ30(randUnit(rng));
		const V3 a = fromQ30(aq);
		const Vec3Dir bq = {-aq.x, -aq.y, -aq.z};
		const QuatQ30 h = toQ(randQuat(rng));
		const QuatQ30 qq = dsp::shortestArc(aq, bq, n % 2 ? &h : nullptr);
		const Q4 g = fromQ(qq);
		EXPECT_EQ(qq.w, 0);
		EXPECT_LT(std::fabs(dot({g[1], g[2], g[3]}, a)), 1e-8);
		EXPECT_NEAR(qnorm(g), 1, 4e-9);
		EXPECT_LT(angleDeg(fromQ30(dsp::quatRotate(qq, aq)), {-a[0], -a[1], -a[2]}), 1e-5);
	}
}

TEST(Quat, ShortestArcNearAntiparallel)
{
	// b = -a tilted by eps: the rotation must still take a onto b accurately.
	std::mt19937_64 rng(6);
	double worst = 0;
	for (double eps : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 3e-7, 1e-7, 1e-8}) {
		for (int n = 0; n < 500; ++n) {
			const V3 a = randUnit(rng);
			const V3 p = unit(cross(a, randUnit(rng)));
			const V3 b = unit({-a[0] + eps * p[0], -a[1] + eps * p[1], -a[2] + eps * p[2]});
			const Vec3Dir aq = toQ30(a), bq = toQ30(b);
			const QuatQ30 q = dsp::shortestArc(aq, bq);
			const V3 rot = fromQ30(dsp::quatRotate(q, aq));
			const double e = angleDeg(rot, fromQ30(bq));
			worst = std::max(worst, e);
			EXPECT_NEAR(qnorm(fromQ(q)), 1, 4e-9);
		}
	}
	mocapi::test::report("shortestArc near antiparallel: worst error %.3g deg\n", worst);
	EXPECT_LT(worst, 1e-5);
}

TEST(Quat, AxisAngleMatchesReference)
{
	std::mt19937_64 rng(7);
	double worstAngle = 0, worstAxis = 0;
	for (int n = 0; n < 20000; ++n) {
		const Q4 q = randQuat(rng);
		const dsp::AxisAngleQ aa = dsp::toAxisAngle(toQ(q));
		const double s = q[0] < 0 ? -1 : 1;
		const V3 v = {s * q[1], s * q[2], s * q[3]};
		const double refAngle = 2 * std::atan2(norm(v), s * q[0]);
		worstAngle = std::max(worstAngle, std::fabs(aa.angleQ29 / 536870912.0 - refAngle));
		worstAxis = std::max(worstAxis, angleDeg(fromQ30(aa.axisQ30), unit(v)));
	}
	mocapi::test::report("toAxisAngle: worst angle error %.3g rad, axis error %.3g deg\n", worstAngle, worstAxis);
	EXPECT_LT(worstAngle, 1e-7);
	EXPECT_LT(worstAxis, 1e-5);
	// Edge cases: identity, half turn, small angle.
	dsp::AxisAngleQ aa = dsp::toAxisAngle(QuatQ30{});
	EXPECT_EQ(aa.angleQ29, 0);
	EXPECT_EQ(aa.axisQ30.x, 1 << 30);
	aa = dsp::toAxisAngle({0, 0, 1 << 30, 0});
	EXPECT_NEAR(aa.angleQ29 / 536870912.0, M_PI, 1e-7);
	EXPECT_EQ(aa.axisQ30.y, 1 << 30);
	aa = dsp::toAxisAngle(toQ({std::cos(5e-5), 0, 0, -std::sin(5e-5)}));
	EXPECT_NEAR(aa.angleQ29 / 536870912.0, 1e-4, 1e-8);
	EXPECT_EQ(aa.axisQ30.z, -(1 << 30));
}

TEST(Quat, ArmJointsReproduceBoneDirections)
{
	std::mt19937_64 rng(8);
	std::uniform_real_distribution<double> uni(-1, 1);
	const V3 rest = {0, -1, 0};
	const Vec3Dir restQ = toQ30(rest);
	double worstUpper = 0, worstFore = 0, worstRef = 0;
	for (int n = 0; n < 10000; ++n) {
		const V3 sh = {200 * uni(rng), 1200 + 100 * uni(rng), 100 * uni(rng)};
		const V3 du = randUnit(rng), df = randUnit(rng);
		const double lu = 250 + 80 * uni(rng), lf = 230 + 80 * uni(rng);
		const V3 el = {sh[0] + lu * du[0], sh[1] + lu * du[1], sh[2] + lu * du[2]};
		const V3 ha = {el[0] + lf * df[0], el[1] + lf * df[1], el[2] + lf * df[2]};
		const Vec3Mm shq = toQ16(sh), elq = toQ16(el), haq = toQ16(ha);
		QuatQ30 upper, fore;
		dsp::armJoints(restQ, shq, elq, haq, &upper, &fore);
		// Directions of the quantised markers (what the joints must reproduce).
		auto diff = [](Vec3Mm a, Vec3Mm b) { return unit({double(a.x) - b.x, double(a.y) - b.y, double(a.z) - b.z}); };
		const V3 tu = diff(elq, shq), tf = diff(haq, elq);
		const V3 gu = fromQ30(dsp::quatRotate(upper, restQ));
		const V3 gf = fromQ30(dsp::quatRotate(dsp::quatMul(upper, fore), restQ));
		worstUpper = std::max(worstUpper, angleDeg(gu, tu));
		worstFore = std::max(worstFore, angleDeg(gf, tf));
		// Real-number reference of the same construction.
		auto arc = [](V3 a, V3 b) {
			const V3 c = cross(a, b);
			Q4 q = {1 + dot(a, b), c[0], c[1], c[2]};
			const double qn = qnorm(q);
			for (double &x : q)
				x /= qn;
			return q;
		};
		const Q4 ru = arc(rest, tu);
		const Q4 rf = arc(rest, refRotate({ru[0], -ru[1], -ru[2], -ru[3]}, tf));
		const Q4 gfq = fromQ(fore);
		for (int k = 0; k < 4; ++k)
			worstRef = std::max(worstRef, std::fabs(gfq[size_t(k)] - rf[size_t(k)]));
	}
	mocapi::test::report("armJoints: worst upper %.3g deg, fore %.3g deg, fore vs reference %.3g\n", worstUpper, worstFore,
		    worstRef);
	EXPECT_LT(worstUpper, 1e-4);
	EXPECT_LT(worstFore, 1e-4);
	EXPECT_LT(worstRef, 1e-6);
	// Degenerate bone (coincident markers): identity.
	QuatQ30 upper, fore;
	dsp::armJoints(restQ, toQ16({0, 0, 0}), toQ16({0, 0, 0}), toQ16({0, -250, 0}), &upper, &fore);
	EXPECT_EQ(upper.w, 1 << 30);
	EXPECT_NEAR(fore.w, 1 << 30, 1);
}
