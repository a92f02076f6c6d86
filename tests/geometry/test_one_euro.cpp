// Fixed-point One Euro filter against a real-number One Euro, plus its lag and jitter.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "dsp/one_euro.hpp"
#include "support/report.hpp"

using namespace mocapi;
using dsp::Vec3Mm;

namespace {

using V3 = std::array<double, 3>;

Vec3Mm toQ16(V3 v) { return {int32_t(std::llround(v[0] * 65536)), int32_t(std::llround(v[1] * 65536)), int32_t(std::llround(v[2] * 65536))}; }
V3 fromQ16(Vec3Mm v) { return {v.x / 65536.0, v.y / 65536.0, v.z / 65536.0}; }
double dist(V3 a, V3 b) { return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])); }

// Real-number One Euro with the same conventions (vector speed, reset rules).
struct RefOneEuro {
	double minCutoff, beta, dCutoff;
	bool primed = false;
	uint64_t last = 0;
	V3 x{}, dx{};
	static double alpha(double fc, double te) { return 1.0 / (1.0 + 1.0 / (2 * M_PI * fc * te)); }
	V3 filter(V3 s, uint64_t t)
	{
		if (!primed || t < last || t - last > dsp::kOneEuroMaxGapUs) {
			primed = true;
			last = t;
			x = s;
			dx = {};
			return x;
		}
		if (t == last)
			return x;
		const double te = double(t - last) * 1e-6;
		last = t;
		const double ad = alpha(dCutoff, te);
		double sp = 0;
		for (int i = 0; i < 3; ++i) {
			const double raw = (s[size_t(i)] - x[size_t(i)]) / te;
			dx[size_t(i)] += ad * (raw - dx[size_t(i)]);
			sp += dx[size_t(i)] * dx[size_t(i)];
		}
		const double a = alpha(minCutoff + beta * std::sqrt(sp), te);
		for (int i = 0; i < 3; ++i)
			x[size_t(i)] += a * (s[size_t(i)] - x[size_t(i)]);
		return x;
	}
};

dsp::OneEuroParamsQ params(double mc, double beta, double dc)
{
	dsp::OneEuroParamsQ p;
	p.minCutoffHzQ16 = int32_t(std::llround(mc * 65536));
	p.betaQ16 = int32_t(std::llround(beta * 65536));
	p.dCutoffHzQ16 = int32_t(std::llround(dc * 65536));
	return p;
}

constexpr uint64_t kFrameUs = 16667;  // 60 Hz
constexpr double kFrameS = 1.0 / 60;

} // namespace

TEST(OneEuro, AlphaMatchesFormula)
{
	double worst = 0;
	for (double fc : {0.01, 0.1, 1.0, 1.5, 4.0, 15.5, 60.0, 300.0, 1000.0})
		for (uint64_t dt : {1ull, 10ull, 1000ull, 16667ull, 33333ull, 100000ull, 250000ull}) {
			const double ref = 1.0 / (1.0 + 1.0 / (2 * M_PI * fc * double(dt) * 1e-6));
			const double got = dsp::oneEuroAlphaQ30(int32_t(std::llround(fc * 65536)), dt) / 1073741824.0;
			// fc itself is quantised to q16: compare with the same quantised cutoff.
			const double fq = std::llround(fc * 65536) / 65536.0;
			const double refQ = 1.0 / (1.0 + 1.0 / (2 * M_PI * fq * double(dt) * 1e-6));
			worst = std::max(worst, std::fabs(got - refQ));
			EXPECT_NEAR(got, ref, 1e-3 * ref + 1e-9);  // q16 cutoff quantisation (0.05 % at 0.01 Hz)
		}
	EXPECT_LT(worst, 1e-8);
	// Clamped at the cutoff limits rather than dividing by zero.
	EXPECT_GT(dsp::oneEuroAlphaQ30(0, 16667), 0);
	EXPECT_LE(dsp::oneEuroAlphaQ30(INT32_MAX, 16667), 1 << 30);
}

TEST(OneEuro, MatchesRealNumberReference)
{
	std::mt19937_64 rng(21);
	std::normal_distribution<double> g(0, 1);
	std::uniform_int_distribution<int> jitter(-2000, 2000);
	double worst = 0;
	for (const V3 p : {V3{1.5, 0.007, 1.0}, V3{0.5, 0.02, 2.0}, V3{4.0, 0.0, 1.0}, V3{1.0, 0.1, 0.5}}) {
		dsp::OneEuro3 f;
		f.configure(params(p[0], p[1], p[2]));
		RefOneEuro ref{std::llround(p[0] * 65536) / 65536.0, std::llround(p[1] * 65536) / 65536.0,
			       std::llround(p[2] * 65536) / 65536.0};
		V3 pos = {100, 1200, -300}, vel = {0, 0, 0};
		uint64_t t = 5000000;
		for (int n = 0; n < 3000; ++n) {
			// Random accelerations up to a few m/s, irregular frame times, dropped frames.
			for (int i = 0; i < 3; ++i) {
				vel[size_t(i)] = std::clamp(vel[size_t(i)] + 300 * g(rng), -3000.0, 3000.0);
				pos[size_t(i)] += vel[size_t(i)] * kFrameS;
			}
			t += uint64_t(int64_t(kFrameUs) + jitter(rng)) * (n % 97 == 0 ? 3 : 1);
			const V3 s = {pos[0] + 0.5 * g(rng), pos[1] + 0.5 * g(rng), pos[2] + 0.5 * g(rng)};
			const Vec3Mm sq = toQ16(s);
			const V3 got = fromQ16(f.filter(sq, t));
			const V3 want = ref.filter(fromQ16(sq), t);
			worst = std::max(worst, dist(got, want));
		}
	}
	mocapi::test::report("OneEuro vs real-number reference: worst %.3g mm\n", worst);
	EXPECT_LT(worst, 1e-3);
}

// A marker moving at 2 m/s sampled at 60 Hz with 0.5 mm noise: the steady-state error of the
// ramp divided by the speed is the lag.
TEST(OneEuro, DefaultsFollowFastRampWithinOneFrame)
{
	std::mt19937_64 rng(22);
	std::normal_distribution<double> noise(0, 0.5);
	dsp::OneEuro3 f;  // defaults
	const V3 dir = {0.6, 0.0, 0.8};
	const double speed = 2000;
	double lagSum = 0;
	int n = 0;
	for (int k = 0; k < 600; ++k) {
		const double t = k * kFrameS;
		const V3 truth = {-600 + dir[0] * speed * t, 1000.0, -800 + dir[2] * speed * t};
		const V3 s = {truth[0] + noise(rng), truth[1] + noise(rng), truth[2] + noise(rng)};
		const V3 out = fromQ16(f.filter(toQ16(s), uint64_t(std::llround(t * 1e6)) + 1000000));
		if (k >= 60) {  // after the start-up transient
			lagSum += ((truth[0] - out[0]) * dir[0] + (truth[2] - out[2]) * dir[2]) / speed;
			++n;
		}
	}
	const double lagFrames = lagSum / n / kFrameS;
	mocapi::test::report("OneEuro defaults: ramp lag at 2 m/s = %.3f frames\n", lagFrames);
	EXPECT_GT(lagFrames, 0.0);
	EXPECT_LE(lagFrames, 1.0);
}

// Back-and-forth motion peaking at 2 m/s: the time shift of the true trajectory that best
// matches the filtered one is the lag.
TEST(OneEuro, DefaultsFollowOscillationWithinOneFrame)
{
	std::mt19937_64 rng(23);
	std::normal_distribution<double> noise(0, 0.5);
	const double amp = 300, w = 2000 / amp;  // peak speed amp * w = 2 m/s
	auto truth = [&](double t) { return V3{amp * std::sin(w * t), 900 + 0.5 * amp * std::cos(w * t), 0}; };
	dsp::OneEuro3 f;
	std::vector<double> ts;
	std::vector<V3> out;
	for (int k = 0; k < 1200; ++k) {
		const double t = k * kFrameS;
		const V3 p = truth(t);
		const V3 s = {p[0] + noise(rng), p[1] + noise(rng), p[2] + noise(rng)};
		const V3 o = fromQ16(f.filter(toQ16(s), uint64_t(std::llround(t * 1e6)) + 1000000));
		if (k >= 60) {
			ts.push_back(t);
			out.push_back(o);
		}
	}
	double bestShift = 0, bestErr = 1e30;
	for (double shift = -3; shift <= 3; shift += 0.01) {
		double e = 0;
		for (size_t i = 0; i < ts.size(); ++i) {
			const V3 p = truth(ts[i] - shift * kFrameS);
			e += dist(p, out[i]) * dist(p, out[i]);
		}
		if (e < bestErr) {
			bestErr = e;
			bestShift = shift;
		}
	}
	double rawErr = 0;
	for (size_t i = 0; i < ts.size(); ++i)
		rawErr += dist(truth(ts[i]), out[i]) * dist(truth(ts[i]), out[i]);
	mocapi::test::report("OneEuro defaults: oscillation (peak 2 m/s) lag = %.2f frames, rms error %.2f mm "
		    "(after the shift %.2f mm)\n",
		    bestShift, std::sqrt(rawErr / double(ts.size())), std::sqrt(bestErr / double(ts.size())));
	EXPECT_GE(bestShift, 0.0);
	EXPECT_LE(bestShift, 1.0);
}

TEST(OneEuro, DefaultsReduceJitterOnStillMarker)
{
	std::mt19937_64 rng(24);
	std::normal_distribution<double> noise(0, 0.5);
	dsp::OneEuro3 f;
	const V3 p = {250, 1100, -400};
	double inSq = 0, outSq = 0;
	int n = 0;
	for (int k = 0; k < 3000; ++k) {
		const V3 s = {p[0] + noise(rng), p[1] + noise(rng), p[2] + noise(rng)};
		const V3 o = fromQ16(f.filter(toQ16(s), uint64_t(k) * kFrameUs + 1000000));
		if (k >= 120) {
			inSq += dist(s, p) * dist(s, p);
			outSq += dist(o, p) * dist(o, p);
			++n;
		}
	}
	const double ratio = std::sqrt(inSq / outSq);
	mocapi::test::report("OneEuro defaults: still-marker jitter %.3f mm -> %.3f mm rms (%.1fx less)\n",
		    std::sqrt(inSq / n / 3), std::sqrt(outSq / n / 3), ratio);
	EXPECT_GT(ratio, 2.5);
}

TEST(OneEuro, ResetsAndRepeatedTimestamps)
{
	dsp::OneEuro3 f;
	const Vec3Mm a = toQ16({10, 20, 30}), b = toQ16({11, 20, 30});
	// First sample passes through.
	Vec3Mm o = f.filter(a, 1000);
	EXPECT_EQ(o.x, a.x);
	// A step is smoothed...
	o = f.filter(b, 1000 + kFrameUs);
	EXPECT_GT(o.x, a.x);
	EXPECT_LT(o.x, b.x);
	// ...a repeated timestamp changes nothing...
	const Vec3Mm same = f.filter(toQ16({500, 500, 500}), 1000 + kFrameUs);
	EXPECT_EQ(same.x, o.x);
	EXPECT_EQ(same.y, o.y);
	// ...a gap longer than kOneEuroMaxGapUs resets (the sample passes through)...
	const Vec3Mm c = toQ16({-40, 5, 7});
	o = f.filter(c, 1000 + kFrameUs + dsp::kOneEuroMaxGapUs + 1);
	EXPECT_EQ(o.x, c.x);
	EXPECT_EQ(o.z, c.z);
	// ...and so does time going backwards.
	o = f.filter(a, 500);
	EXPECT_EQ(o.x, a.x);
	// A huge jump in one frame saturates the velocity instead of overflowing.
	o = f.filter(toQ16({30000, -30000, 30000}), 500 + 1);
	EXPECT_GT(o.x, a.x);
	EXPECT_LE(o.x, toQ16({30000, 0, 0}).x);
	// Disabled: pass-through.
	dsp::OneEuroParamsQ p;
	p.enabled = false;
	f.configure(p);
	o = f.filter(b, 10000000);
	EXPECT_EQ(o.x, b.x);
	f.reset();
	p.enabled = true;
	f.configure(p);
	o = f.filter(a, 20000000);
	EXPECT_EQ(o.x, a.x);
}
