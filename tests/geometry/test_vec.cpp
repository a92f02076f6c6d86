// The shared fixed-point helpers of fixed.hpp and vec.hpp against real-number references.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <type_traits>

#include "dsp/vec.hpp"

using namespace mocapi::dsp;

namespace {

constexpr double kQ16 = 65536.0;
constexpr double kQ30 = 1073741824.0;

// Positions (mm q15_16) and unit directions (q1_30) do not mix: no conversion either way, and
// the helpers that take a point refuse a direction (a swap is a compile error, not a bug).
static_assert(!std::is_convertible_v<Vec3Dir, Vec3Mm> && !std::is_convertible_v<Vec3Mm, Vec3Dir>);
template <typename A, typename B>
constexpr bool kDist3Takes = requires(A a, B b) { dist3(a, b); };
static_assert(kDist3Takes<Vec3Mm, Vec3Mm> && !kDist3Takes<Vec3Dir, Vec3Mm> && !kDist3Takes<Vec3Mm, Vec3Dir>);
template <typename P>
constexpr bool kRayParamTakes = requires(RayQ r, P p) { rayParam(r, p); };
static_assert(kRayParamTakes<Vec3Mm> && !kRayParamTakes<Vec3Dir>);
static_assert(std::is_same_v<decltype(RayQ{}.dirQ30), Vec3Dir> && std::is_same_v<decltype(RayQ{}.originMmQ16), Vec3Mm>);

TEST(Vec, ScalarHelpersSaturateAndClamp)
{
	EXPECT_EQ(sat32(int64_t{INT32_MAX} + 1), INT32_MAX);
	EXPECT_EQ(sat32(int64_t{INT32_MIN} - 1), INT32_MIN);
	EXPECT_EQ(sat32(-12345), -12345);
	EXPECT_EQ(abs64(-7), 7);
	EXPECT_EQ(abs64(7), 7);
	EXPECT_EQ(clamp64(5, 0, 3), 3);
	EXPECT_EQ(clamp64(-5, 0, 3), 0);
	EXPECT_EQ(clamp64(2, 0, 3), 2);
	EXPECT_EQ(clampDiff(int64_t{1} << 40), int64_t{1} << 30);
	EXPECT_EQ(clampDiff(-(int64_t{1} << 40)), -(int64_t{1} << 30));
}

TEST(Vec, Dist3MatchesTheEuclideanNormAndClampsFarPoints)
{
	std::mt19937 rng(7);
	std::uniform_int_distribution<int32_t> mm(-2000 << 16, 2000 << 16);
	for (int i = 0; i < 1000; ++i) {
		const Vec3Mm a{mm(rng), mm(rng), mm(rng)}, b{mm(rng), mm(rng), mm(rng)};
		const double ref = std::sqrt(std::pow(double(a.x) - b.x, 2) + std::pow(double(a.y) - b.y, 2) +
					     std::pow(double(a.z) - b.z, 2));
		EXPECT_LE(std::fabs(dist3(a, b) - ref), 1.0) << i;  // floor of the root: < 1 LSB
	}
	// Components farther apart than 2^30 (16384 mm) count as 2^30 each.
	const Vec3Mm far{INT32_MAX, 0, 0}, near{INT32_MIN, 0, 0};
	EXPECT_EQ(dist3(far, near), int32_t{1} << 30);
}

TEST(Vec, ClosestOnRayIsTheFootOfThePerpendicularNeverBehindTheOrigin)
{
	std::mt19937 rng(11);
	std::uniform_real_distribution<double> u(-1.0, 1.0);
	for (int i = 0; i < 1000; ++i) {
		double d[3] = {u(rng), u(rng), u(rng) + 2.0};
		const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
		RayQ r;
		r.originMmQ16 = {int32_t(u(rng) * 500 * kQ16), int32_t(u(rng) * 500 * kQ16), 0};
		r.dirQ30 = {int32_t(std::lround(d[0] / n * kQ30)), int32_t(std::lround(d[1] / n * kQ30)),
			    int32_t(std::lround(d[2] / n * kQ30))};
		const Vec3Mm p{int32_t(u(rng) * 1500 * kQ16), int32_t(u(rng) * 1500 * kQ16), int32_t(u(rng) * 3000 * kQ16)};
		const double o[3] = {r.originMmQ16.x / kQ16, r.originMmQ16.y / kQ16, r.originMmQ16.z / kQ16};
		const double dir[3] = {r.dirQ30.x / kQ30, r.dirQ30.y / kQ30, r.dirQ30.z / kQ30};
		double t = (p.x / kQ16 - o[0]) * dir[0] + (p.y / kQ16 - o[1]) * dir[1] + (p.z / kQ16 - o[2]) * dir[2];
		EXPECT_NEAR(rayParam(r, p) / kQ16, t, 1e-3) << i;
		t = t < 0 ? 0 : t;
		const Vec3Mm q = closestOnRay(r, p);
		EXPECT_NEAR(q.x / kQ16, o[0] + t * dir[0], 1e-3) << i;
		EXPECT_NEAR(q.y / kQ16, o[1] + t * dir[1], 1e-3) << i;
		EXPECT_NEAR(q.z / kQ16, o[2] + t * dir[2], 1e-3) << i;
	}
	// pointAt clamps t <= 0 to the origin.
	RayQ r;
	r.originMmQ16 = {1 << 16, 2 << 16, 3 << 16};
	r.dirQ30 = {0, 0, kOneQ30};
	const Vec3Mm at = pointAt(r, -(100 << 16));
	EXPECT_EQ(at.x, r.originMmQ16.x);
	EXPECT_EQ(at.y, r.originMmQ16.y);
	EXPECT_EQ(at.z, r.originMmQ16.z);
	EXPECT_EQ(pointAt(r, 10 << 16).z, 13 << 16);
}

} // namespace
