#pragma once
// What the rim tests (test_rim_*.cpp) share: bit planes with garbage in their padding words
// (plane_reference.hpp), the slow obvious outline reference, and the real-number reference fit (a Kasa fit with
// fitRim's trimming rule, whose threshold-ambiguous trimming decisions branch; fitRim must
// equal one branch's outcome, found by a bounded best-first walk).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <unordered_set>
#include <vector>

#include "dsp/bitplane.hpp"
#include "dsp/rim.hpp"
#include "plane_reference.hpp"

namespace mocapi::dsp::rim_test {


inline constexpr double kPi = 3.14159265358979323846;

static_assert(rimOctantCount(0) == 0);
static_assert(rimOctantCount(0xff) == 8);
static_assert(rimOctantCount(0x81) == 2);
static_assert(rimPointsMax(RimBox{0, 0, 0, 0}) == 4);
static_assert(rimPointsMax(RimBox{10, 20, 19, 24}) == 2 * (10 + 5));

using plane_ref::Plane;  // padding words full of garbage: the scan must never read them

inline bool lessPoint(const RimPoint &a, const RimPoint &b)
{
	if (a.xHalf != b.xHalf)
		return a.xHalf < b.xHalf;
	return a.yHalf != b.yHalf ? a.yHalf < b.yHalf : a.side < b.side;
}
inline bool operator==(const RimPoint &a, const RimPoint &b)
{
	return a.xHalf == b.xHalf && a.yHalf == b.yHalf && a.side == b.side;
}

// ---- slow obvious outline reference ----

inline std::vector<RimPoint> refOutline(const BitPlane &p, const RimBox &b)
{
	std::vector<RimPoint> out;
	if (b.x0 < 0 || b.y0 < 0 || b.x1 >= p.width || b.y1 >= p.height || b.x1 < b.x0 || b.y1 < b.y0)
		return out;
	if (b.x1 - b.x0 + 1 > kRimMaxSpanPx || b.y1 - b.y0 + 1 > kRimMaxSpanPx)
		return out;
	for (int32_t y = b.y0; y <= b.y1; y++) {
		int32_t l = -1, r = -1;
		for (int32_t x = b.x0; x <= b.x1; x++)
			if (p.get(x, y)) {
				if (l < 0)
					l = x;
				r = x;
			}
		if (l < 0)
			continue;
		if (l > 0)
			out.push_back({2 * l - 1, 2 * y, kRimLeft});
		if (r < p.width - 1)
			out.push_back({2 * r + 1, 2 * y, kRimRight});
	}
	for (int32_t x = b.x0; x <= b.x1; x++) {
		int32_t t = -1, bo = -1;
		for (int32_t y = b.y0; y <= b.y1; y++)
			if (p.get(x, y)) {
				if (t < 0)
					t = y;
				bo = y;
			}
		if (t < 0)
			continue;
		if (t > 0)
			out.push_back({2 * x, 2 * t - 1, kRimTop});
		if (bo < p.height - 1)
			out.push_back({2 * x, 2 * bo + 1, kRimBottom});
	}
	return out;
}

inline std::vector<RimPoint> fastOutline(const BitPlane &p, const RimBox &b, int maxPoints = kRimMaxPoints)
{
	std::vector<RimPoint> buf(size_t(std::max(maxPoints, 0)) + 16, RimPoint{-7777, -7777, kRimLeft});
	const int n = rimOutline(p, b, buf.data(), maxPoints);
	EXPECT_GE(n, 0);
	EXPECT_LE(n, std::max(maxPoints, 0));
	for (size_t i = size_t(n); i < buf.size(); i++)
		EXPECT_EQ(buf[i].xHalf, -7777) << "written past the returned count at " << i;
	buf.resize(size_t(n));
	return buf;
}

::testing::AssertionResult sameMultiset(std::vector<RimPoint> a, std::vector<RimPoint> b)
{
	std::sort(a.begin(), a.end(), lessPoint);
	std::sort(b.begin(), b.end(), lessPoint);
	if (a.size() != b.size())
		return ::testing::AssertionFailure() << "sizes " << a.size() << " vs " << b.size();
	for (size_t i = 0; i < a.size(); i++)
		if (!(a[i] == b[i]))
			return ::testing::AssertionFailure() << "sorted point " << i << ": (" << a[i].xHalf << ","
							     << a[i].yHalf << " side " << int(a[i].side) << ") vs ("
							     << b[i].xHalf << "," << b[i].yHalf << " side " << int(b[i].side) << ")";
	return ::testing::AssertionSuccess();
}

// Random structure: a few discs and rectangles plus salt.
inline void fillRandom(Plane &pl, std::mt19937 &rng, double salt)
{
	const int32_t w = pl.p.width, h = pl.p.height;
	std::uniform_real_distribution<double> u(0, 1);
	const int shapes = 1 + int(rng() % 5);
	for (int s = 0; s < shapes; s++) {
		const double cx = u(rng) * w, cy = u(rng) * h, r = 1 + u(rng) * std::max(w, h) * 0.3;
		const bool rect = rng() & 1;
		for (int32_t y = 0; y < h; y++)
			for (int32_t x = 0; x < w; x++) {
				const bool in = rect ? std::abs(x - cx) < r && std::abs(y - cy) < r * 0.6
						     : (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r;
				if (in)
					pl.set(x, y);
			}
	}
	for (int32_t y = 0; y < h; y++)
		for (int32_t x = 0; x < w; x++)
			if (u(rng) < salt)
				pl.set(x, y, !pl.get(x, y));
}

inline bool inDisc(double x, double y, double cx, double cy, double R)
{
	return (x - cx) * (x - cx) + (y - cy) * (y - cy) < R * R;
}

inline RimBox boundingBox(const BitPlane &p)
{
	RimBox b{p.width, p.height, -1, -1};
	for (int32_t y = 0; y < p.height; y++)
		for (int32_t x = 0; x < p.width; x++)
			if (p.get(x, y)) {
				b.x0 = std::min(b.x0, x);
				b.y0 = std::min(b.y0, y);
				b.x1 = std::max(b.x1, x);
				b.y1 = std::max(b.y1, y);
			}
	return b;
}


// ---- the real-number reference fit ----


struct RefFit {
	bool ok = false;
	double cx = 0, cy = 0, r = 0, rms = 0;  // px
	int inliers = 0;
	uint8_t surelyOct = 0, maybeOct = 0;
	double sensPx = 0;  // bound on the centre shift from rounding the moments (below)
};

// Real-number reference: Kasa fit in centred coordinates, trimming as rim.hpp states
// (fit, r = rms distance of the inliers, keep the points with d >= r - kRimInsideTolQ16,
// refit; at most kRimIterations fits, stop when the set is unchanged).
//
// A point whose distance lies within the rounding margin of the threshold can go either
// way in fixed point, so the trimming is a tree: a state is (fit number, inlier set), and
// each threshold-ambiguous point doubles a state's children. refSearch walks the distinct
// states best-first by the number of such points decided against the real-number rule
// ("flips"), so the plain real-number trajectory comes first, and offers every outcome it
// reaches to `accept`; it stops at the first accepted outcome. The walk is bounded: at most
// kRefMaxStates fits, and a state with more than kRefMaxAmbiguous ambiguous points gets only
// its children with up to two flips. A walk cut short by either is incomplete: when nothing
// was accepted it proves neither a match nor a mismatch (the caller counts it as given up).
inline constexpr int kRefMaxStates = 1000;
inline constexpr size_t kRefMaxAmbiguous = 10;

struct RefCtx {
	std::vector<double> x, y;  // px
	double ox = 0, oy = 0;     // the points' box centre, px (fitRim's origin)
};

struct RefKasa {
	bool ok = false;
	double cx = 0, cy = 0, r = 0, sens = 0;
};

// One Kasa fit over the points whose mask byte is 1.
inline RefKasa refKasa(const RefCtx &c, const std::string &mask)
{
	const size_t n = mask.size();
	RefKasa f;
	double cnt = 0, mx = 0, my = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i]) {
			cnt++;
			mx += c.x[i];
			my += c.y[i];
		}
	if (cnt < kRimMinPoints)
		return f;
	mx /= cnt;
	my /= cnt;
	double suu = 0, suv = 0, svv = 0, suz = 0, svz = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i]) {
			const double u = c.x[i] - mx, v = c.y[i] - my, z = u * u + v * v;
			suu += u * u;
			suv += u * v;
			svv += v * v;
			suz += u * z;
			svz += v * z;
		}
	const double det = suu * svv - suv * suv;
	if (det <= 1e-9 * (suu * svv + 1))
		return f;
	f.cx = mx + (suz * svv - svz * suv) / (2 * det);
	f.cy = my + (svz * suu - suz * suv) / (2 * det);
	if (std::abs(f.cx - c.ox) > 2 * kRimMaxSpanPx || std::abs(f.cy - c.oy) > 2 * kRimMaxSpanPx)
		return f;
	// Conditioning: fitRim rounds each centred moment (half-pixel units, relative to the
	// box centre) to an integer, an error up to 1/2 each. The centre then moves by at most
	// |M^-1| (|db| / 2 + |dM| |c|) half px, M the 2x2 moment matrix (half px^2 = 4 px^2),
	// |dM| <= 1, |db| <= 0.71, c the centre from the origin in half px. Short arcs of few
	// points make M nearly singular: the fit is ill-conditioned. Only this fit's own
	// rounding matters for its centre: earlier fits chose the mask, which is given here.
	const double tr = 4 * (suu + svv), d4 = 16 * det;
	const double lmin = (tr - std::sqrt(std::max(tr * tr - 4 * d4, 0.0))) / 2;
	const double cc = 2 * std::hypot(f.cx - c.ox, f.cy - c.oy);
	f.sens = (0.36 + cc) / lmin / 2;
	double ss = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i])
			ss += (c.x[i] - f.cx) * (c.x[i] - f.cx) + (c.y[i] - f.cy) * (c.y[i] - f.cy);
	f.r = std::sqrt(ss / cnt);
	f.ok = true;
	return f;
}

// The outcome of stopping with fit f over mask: rms residual, inliers, octants (sure and
// possible: an inlier within the rounding margin of an octant boundary may fall either side).
inline RefFit refFinish(const RefCtx &c, const std::string &mask, const RefKasa &k)
{
	RefFit f;
	double ss = 0;
	int cnt = 0;
	for (size_t i = 0; i < mask.size(); i++) {
		if (!mask[i])
			continue;
		const double dx = c.x[i] - k.cx, dy = c.y[i] - k.cy, d = std::hypot(dx, dy);
		ss += (d - k.r) * (d - k.r);
		cnt++;
		double a = std::atan2(dy, dx);
		if (a < 0)
			a += 2 * kPi;
		const int o = std::min(7, int(a / (kPi / 4)));
		const double toLo = (a - o * kPi / 4) * d, toHi = ((o + 1) * kPi / 4 - a) * d;  // px along the arc
		const double margin = 0.01 + 2 * k.sens;
		if (toLo > margin && toHi > margin)
			f.surelyOct = uint8_t(f.surelyOct | (1u << o));
		f.maybeOct = uint8_t(f.maybeOct | (1u << o));
		if (toLo <= margin)
			f.maybeOct = uint8_t(f.maybeOct | (1u << ((o + 7) & 7)));
		if (toHi <= margin)
			f.maybeOct = uint8_t(f.maybeOct | (1u << ((o + 1) & 7)));
	}
	f.ok = true;
	f.cx = k.cx;
	f.cy = k.cy;
	f.r = k.r;
	f.rms = std::sqrt(ss / cnt);
	f.inliers = cnt;
	f.sensPx = k.sens;
	return f;
}

struct RefSearch {
	std::vector<RefFit> outs;  // the distinct outcomes reached, fewest flips first
	bool complete = true;      // every state was expanded fully
	bool accepted = false;     // outs.back() was accepted
	int states = 0;            // fits made
	int flips = 0;             // flips on the way to the accepted outcome
	double worstSens = 0;      // largest rounding bound met
};

// Accept: bool(const RefFit &), true to stop.
template <typename Accept>
inline RefSearch refSearch(const std::vector<RimPoint> &p, Accept accept)
{
	RefSearch s;
	const int n = int(p.size());
	auto offer = [&](const RefFit &f, int flips) {
		s.outs.push_back(f);
		if (accept(f)) {
			s.accepted = true;
			s.flips = flips;
		}
		return s.accepted;
	};
	if (n < kRimMinPoints || n > kRimMaxPoints) {
		offer(RefFit{}, 0);
		return s;
	}
	int32_t minX = p[0].xHalf, maxX = minX, minY = p[0].yHalf, maxY = minY;
	for (const RimPoint &q : p) {
		minX = std::min(minX, q.xHalf);
		maxX = std::max(maxX, q.xHalf);
		minY = std::min(minY, q.yHalf);
		maxY = std::max(maxY, q.yHalf);
	}
	if (maxX - minX > 2 * kRimMaxSpanPx + 2 || maxY - minY > 2 * kRimMaxSpanPx + 2) {
		offer(RefFit{}, 0);
		return s;
	}
	RefCtx c;
	c.ox = (minX + maxX) / 4.0;
	c.oy = (minY + maxY) / 4.0;
	for (const RimPoint &q : p) {
		c.x.push_back(q.xHalf / 2.0);
		c.y.push_back(q.yHalf / 2.0);
	}
	const double thrIn = kRimInsideTolQ16 / 65536.0;  // px
	// buckets[k]: states first reached with k flips: (fit number, mask) to fit, or (-1, mask)
	// for a trimming that left the mask as it was (an outcome, taken in its turn so that
	// outcomes come fewest flips first).
	std::vector<std::vector<std::pair<int, std::string>>> buckets(1);
	std::unordered_set<std::string> seen, outSeen;  // state keys; final masks ("" = no fit)
	auto push = [&](size_t flips, int it, const std::string &mask) {
		if (!seen.insert(mask + char('A' + it)).second)
			return;
		if (buckets.size() <= flips)
			buckets.resize(flips + 1);
		buckets[flips].emplace_back(it, mask);
	};
	auto leaf = [&](const std::string &mask, const RefKasa *k, int flips) {
		if (!outSeen.insert(k ? mask : std::string()).second)
			return false;
		return offer(k ? refFinish(c, mask, *k) : RefFit{}, flips);
	};
	push(0, 0, std::string(size_t(n), 1));
	for (size_t cost = 0; cost < buckets.size(); cost++)
		for (size_t q = 0; q < buckets[cost].size(); q++) {
			if (s.states >= kRefMaxStates) {
				s.complete = false;
				return s;
			}
			s.states++;
			const int it = buckets[cost][q].first;
			const std::string mask = buckets[cost][q].second;  // a copy: push may grow the bucket
			const RefKasa k = refKasa(c, mask);
			if (it < 0) {  // converged
				if (leaf(mask, &k, int(cost)))
					return s;
				continue;
			}
			if (!k.ok) {
				if (leaf(mask, nullptr, int(cost)))
					return s;
				continue;
			}
			s.worstSens = std::max(s.worstSens, k.sens);
			if (it == kRimIterations - 1) {  // the last fit: its trimming is not used
				if (leaf(mask, &k, int(cost)))
					return s;
				continue;
			}
			std::string next(size_t(n), 0);
			std::vector<size_t> amb;
			const double margin = 5e-4 + 3 * k.sens;
			for (size_t i = 0; i < size_t(n); i++) {
				const double d = std::hypot(c.x[i] - k.cx, c.y[i] - k.cy);
				next[i] = d >= k.r - thrIn;
				if (std::abs(d - (k.r - thrIn)) < margin)
					amb.push_back(i);
			}
			// The flip sets: all subsets, or (too many points) those of up to two.
			std::vector<std::vector<size_t>> flipSets;
			if (amb.size() <= kRefMaxAmbiguous) {
				for (uint32_t bits = 0; bits < (1u << amb.size()); bits++) {
					std::vector<size_t> f;
					for (size_t j = 0; j < amb.size(); j++)
						if ((bits >> j) & 1)
							f.push_back(amb[j]);
					flipSets.push_back(f);
				}
			} else {
				s.complete = false;
				flipSets.push_back({});
				for (size_t a = 0; a < amb.size(); a++) {
					flipSets.push_back({amb[a]});
					for (size_t b = a + 1; b < amb.size(); b++)
						flipSets.push_back({amb[a], amb[b]});
				}
			}
			std::sort(flipSets.begin(), flipSets.end(),
				  [](const auto &a, const auto &b) { return a.size() < b.size(); });
			for (const std::vector<size_t> &f : flipSets) {
				std::string nx = next;
				for (size_t i : f)
					nx[i] ^= 1;
				push(cost + f.size(), nx == mask ? -1 : it + 1, nx);
			}
		}
	return s;
}

// Every outcome the real-number fit allows, fewest flips first (so [0] follows the
// real-number rule throughout); empty when the walk was cut short.
inline std::vector<RefFit> refFits(const std::vector<RimPoint> &p)
{
	RefSearch s = refSearch(p, [](const RefFit &) { return false; });
	if (!s.complete)
		return {};
	return s.outs;
}

inline RimCircle fit(const std::vector<RimPoint> &p)
{
	RimCircle c;
	c.cxQ16 = 12345;  // fitRim must overwrite everything
	c.octants = 0x5a;
	fitRim(p.data(), int(p.size()), &c);
	return c;
}

inline double q16(int32_t v) { return v / 65536.0; }

// Points of a noisy arc (half pixels), optionally with occluder edges inside it.
inline std::vector<RimPoint> randomArc(std::mt19937 &rng)
{
	std::uniform_real_distribution<double> u(0, 1);
	std::normal_distribution<double> g(0, 1);
	const double R = 1.5 + std::pow(u(rng), 2) * 126;
	const double cx = 2 * R + 2 + u(rng) * 30000, cy = 2 * R + 2 + u(rng) * 30000;  // px
	const double sigma = std::array<double, 4>{0.0, 0.25, 0.5, 1.0}[rng() % 4];
	const double a0 = u(rng) * 2 * kPi, extent = (0.25 + 0.75 * u(rng)) * 2 * kPi;
	const int n = kRimMinPoints + int(rng() % 500);
	std::vector<RimPoint> p;
	for (int i = 0; i < n; i++) {
		const double a = a0 + extent * u(rng), rr = R + sigma * g(rng);
		p.push_back({int32_t(std::lround(2 * (cx + rr * std::cos(a)))), int32_t(std::lround(2 * (cy + rr * std::sin(a))))});
	}
	if (rng() & 1) {
		// A chord-like occluder edge well inside the circle.
		const int m = int(rng() % uint32_t(n / 2 + 1));
		const double b = u(rng) * 2 * kPi, depth = 0.2 + 0.6 * u(rng);
		for (int i = 0; i < m; i++) {
			const double t = (u(rng) - 0.5) * R;
			const double px = cx + depth * R * std::cos(b) - t * std::sin(b);
			const double py = cy + depth * R * std::sin(b) + t * std::cos(b);
			p.push_back({int32_t(std::lround(2 * px)), int32_t(std::lround(2 * py))});
		}
	}
	std::shuffle(p.begin(), p.end(), rng);
	if (p.size() > size_t(kRimMaxPoints))
		p.resize(size_t(kRimMaxPoints));
	return p;
}


} // namespace mocapi::dsp::rim_test
