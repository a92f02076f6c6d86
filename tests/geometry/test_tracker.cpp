// Tracker: stereo pairing, left/right identity, occlusion, single-view recovery,
// prediction, merged blobs, bone learning and joint status, against a real-number
// synthetic actor. The synthesiser renders every marker as a disc of its apparent
// radius into a per-view owner map (nearer markers hide farther ones; touching
// same-colour discs merge into one blob), then measures blobs like the detector does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "sim_rig.hpp"
#include "calib/camera_q.hpp"
#include "dsp/quat.hpp"
#include "dsp/tracker.hpp"
#include "support/report.hpp"

namespace {

using namespace mocapi;
using dsp::TrackStatus;

using namespace mocapi::test;  // the real-number rig: V3, SimCam, toQ/fromQ (sim_rig.hpp)

constexpr double kQ30 = 1073741824.0;

constexpr int kW = 640, kH = 480;
constexpr double kRadius[3] = {20, 20, 35};  // shoulder, elbow, hand (matches the defaults)

SimCam makeCam(const char *name, V3 C, V3 target, double f, double k1)
{
	return test::makeSimCam(name, C, target, f, k1, kW, kH);
}

struct Rig {
	SimCam cam[2];
	dsp::CameraQ q[2];
};

// Default rig: cameras 600 mm apart, 1.8 m in front of the actor, toed in, mild barrel.
Rig makeRig(bool parallel = false)
{
	Rig r;
	if (parallel) {
		// Side by side at the markers' height, optical axes parallel: epipolar lines are rows.
		r.cam[0] = makeCam("left", {-300, 300, 1800}, {-300, 300, 0}, 550, 0);
		r.cam[1] = makeCam("right", {300, 300, 1800}, {300, 300, 0}, 550, 0);
	} else {
		r.cam[0] = makeCam("left", {-300, 650, 1800}, {0, 350, 0}, 550, -0.02);
		r.cam[1] = makeCam("right", {320, 640, 1750}, {0, 350, 0}, 560, -0.03);
	}
	for (int i = 0; i < 2; ++i) {
		std::string err;
		EXPECT_TRUE(fw::makeCameraQ(r.cam[i].cal, &r.q[i], &err)) << err;
	}
	return r;
}

struct Pose {
	V3 m[6];  // l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand
};

// Disc rendering of one view into blobs, like the detector would measure them.
struct Renderer {
	// Exact mode: a blob that is one whole marker gets the exact projected centre (the brief's
	// "fully visible: within 0.1 px"), instead of the pixel-quantised centroid.
	bool exact = false;
	std::vector<int8_t> owner = std::vector<int8_t>(kW * kH, -1);
	std::vector<double> depth = std::vector<double>(kW * kH, 1e30);

	// Apparent radius: half the spread of the projections of X -+ R along the image axes.
	static double apparentRadius(const SimCam &c, V3 X, double R)
	{
		fw::Pixel a, b, p, q;
		const V3 dx = R * c.ax, dy = R * c.ay;
		const double A[3] = {X.x - dx.x, X.y - dx.y, X.z - dx.z};
		const double B[3] = {X.x + dx.x, X.y + dx.y, X.z + dx.z};
		const double P[3] = {X.x - dy.x, X.y - dy.y, X.z - dy.z};
		const double Q[3] = {X.x + dy.x, X.y + dy.y, X.z + dy.z};
		if (!fw::project(c.cal, A, &a) || !fw::project(c.cal, B, &b) || !fw::project(c.cal, P, &p) ||
		    !fw::project(c.cal, Q, &q))
			return 0;
		return 0.25 * (std::hypot(b.u - a.u, b.v - a.v) + std::hypot(q.u - p.u, q.v - p.v));
	}

	// Renders all present markers; returns blobs per colour.
	dsp::DetectResult render(const SimCam &c, const Pose &pose, const bool present[6])
	{
		struct Disc {
			double u, v, r, d;
			int x0, y0, x1, y1;
			bool ok;
		} disc[6];
		for (int m = 0; m < 6; ++m) {
			Disc &D = disc[m];
			D.ok = false;
			if (!present[m])
				continue;
			fw::Pixel px;
			const double X[3] = {pose.m[m].x, pose.m[m].y, pose.m[m].z};
			if (!fw::project(c.cal, X, &px))
				continue;
			D.u = px.u;
			D.v = px.v;
			D.r = apparentRadius(c, pose.m[m], kRadius[dsp::colourOf(m)]);
			D.d = norm(pose.m[m] - c.C);
			D.x0 = std::max(0, int(std::ceil(D.u - D.r)));
			D.x1 = std::min(kW - 1, int(std::floor(D.u + D.r)));
			D.y0 = std::max(0, int(std::ceil(D.v - D.r)));
			D.y1 = std::min(kH - 1, int(std::floor(D.v + D.r)));
			D.ok = D.r > 0 && D.x0 <= D.x1 && D.y0 <= D.y1;
		}
		uint32_t total[6] = {0, 0, 0, 0, 0, 0};
		for (int m = 0; m < 6; ++m) {
			const Disc &D = disc[m];
			if (!D.ok)
				continue;
			for (int y = D.y0; y <= D.y1; ++y)
				for (int x = D.x0; x <= D.x1; ++x) {
					const double du = x - D.u, dv = y - D.v;
					if (du * du + dv * dv > D.r * D.r)
						continue;
					++total[m];
					const size_t i = size_t(y) * kW + size_t(x);
					if (D.d < depth[i]) {
						depth[i] = D.d;
						owner[i] = int8_t(m);
					}
				}
		}
		struct Acc {
			double sx = 0, sy = 0;
			bool exact = false;
			double ex = 0, ey = 0;
			uint32_t n = 0;
			int x0 = 1 << 20, y0 = 1 << 20, x1 = -1, y1 = -1;
			void add(int x, int y)
			{
				sx += x;
				sy += y;
				++n;
				x0 = std::min(x0, x);
				y0 = std::min(y0, y);
				x1 = std::max(x1, x);
				y1 = std::max(y1, y);
			}
			void merge(const Acc &o)
			{
				sx += o.sx;
				sy += o.sy;
				n += o.n;
				x0 = std::min(x0, o.x0);
				y0 = std::min(y0, o.y0);
				x1 = std::max(x1, o.x1);
				y1 = std::max(y1, o.y1);
			}
		} acc[6];
		bool touch[3] = {false, false, false};
		for (int m = 0; m < 6; ++m) {
			const Disc &D = disc[m];
			if (!D.ok)
				continue;
			const int other = m < 3 ? m + 3 : m - 3;
			for (int y = D.y0; y <= D.y1; ++y)
				for (int x = D.x0; x <= D.x1; ++x) {
					const size_t i = size_t(y) * kW + size_t(x);
					if (owner[i] != m)
						continue;
					acc[m].add(x, y);
					for (int dy = -1; dy <= 1; ++dy)
						for (int dx = -1; dx <= 1; ++dx) {
							const int xx = x + dx, yy = y + dy;
							if (xx >= 0 && yy >= 0 && xx < kW && yy < kH &&
							    owner[size_t(yy) * kW + size_t(xx)] == other)
								touch[dsp::colourOf(m)] = true;
						}
				}
		}
		for (int m = 0; m < 6; ++m)
			if (exact && disc[m].ok && !touch[dsp::colourOf(m)] && acc[m].n * 100 >= total[m] * 97) {
				acc[m].exact = true;
				acc[m].ex = disc[m].u;
				acc[m].ey = disc[m].v;
			}
		// Clear the touched pixels for the next call.
		for (int m = 0; m < 6; ++m) {
			const Disc &D = disc[m];
			if (!D.ok)
				continue;
			for (int y = D.y0; y <= D.y1; ++y)
				for (int x = D.x0; x <= D.x1; ++x) {
					const size_t i = size_t(y) * kW + size_t(x);
					owner[i] = -1;
					depth[i] = 1e30;
				}
		}
		dsp::DetectResult res;
		res.numClasses = 3;
		for (int c3 = 0; c3 < 3; ++c3) {
			std::vector<Acc> blobs;
			if (touch[c3]) {
				Acc a = acc[c3];
				a.merge(acc[c3 + 3]);
				blobs.push_back(a);
			} else {
				for (int m : {c3, c3 + 3})
					if (acc[m].n >= 4)
						blobs.push_back(acc[m]);
			}
			std::sort(blobs.begin(), blobs.end(), [](const Acc &a, const Acc &b) {
				if (a.n != b.n)
					return a.n > b.n;
				return a.y0 != b.y0 ? a.y0 < b.y0 : a.x0 < b.x0;
			});
			dsp::ClassBlobs &cb = res.cls[c3];
			cb.components = uint32_t(blobs.size());
			cb.count = uint8_t(std::min<size_t>(2, blobs.size()));
			for (int k = 0; k < cb.count; ++k) {
				const Acc &a = blobs[size_t(k)];
				dsp::Blob &b = cb.blob[k];
				b.cxQ16 = int32_t(std::lround((a.exact ? a.ex : a.sx / a.n) * kQ16));
				b.cyQ16 = int32_t(std::lround((a.exact ? a.ey : a.sy / a.n) * kQ16));
				b.area = a.n;
				b.x0 = int16_t(a.x0);
				b.y0 = int16_t(a.y0);
				b.x1 = int16_t(a.x1);
				b.y1 = int16_t(a.y1);
			}
		}
		return res;
	}
};

// A seated actor: shoulders +-180 mm (left arm on +x), smooth random arm angles.
struct Actor {
	double upper[2] = {290, 284};  // left, right
	double fore[2] = {268, 262};
	struct Wave {
		double mid, amp, f1, p1, f2, p2;
		double at(double t) const
		{
			return mid + amp * (0.6 * std::sin(2 * M_PI * f1 * t + p1) + 0.4 * std::sin(2 * M_PI * f2 * t + p2));
		}
	};
	Wave w[2][4];  // per arm: upper flex, upper abduction, fore flex, fore abduction
	Wave sway[3];
	double side = 1;  // leftSign

	explicit Actor(uint32_t seed, double speed = 1.0, bool crossing = true)
	{
		std::mt19937 rng(seed);
		std::uniform_real_distribution<double> U(0, 1);
		auto wave = [&](double lo, double hi) {
			return Wave{(lo + hi) / 2, (hi - lo) / 2, speed * (0.05 + 0.3 * U(rng)), 2 * M_PI * U(rng),
				    speed * (0.1 + 0.4 * U(rng)), 2 * M_PI * U(rng)};
		};
		const double d = M_PI / 180;
		for (int a = 0; a < 2; ++a) {
			w[a][0] = wave(5 * d, 95 * d);
			w[a][1] = wave(-5 * d, 60 * d);
			w[a][2] = wave(25 * d, 120 * d);
			w[a][3] = wave(crossing ? -70 * d : -20 * d, 50 * d);
		}
		for (auto &s : sway)
			s = wave(-15, 15);
	}
	static V3 dirOf(double flex, double abd, double sideSign)
	{
		return unit({sideSign * std::sin(abd), -std::cos(flex) * std::cos(abd), std::sin(flex) * std::cos(abd)});
	}
	Pose at(double t) const
	{
		Pose p;
		const V3 torso = {sway[0].at(t), 450 + 0.5 * sway[1].at(t), sway[2].at(t)};
		for (int a = 0; a < 2; ++a) {
			const double s = (a == 0 ? 1.0 : -1.0) * side;  // outward direction along x
			const V3 sh = torso + V3{s * 180, 0, 0};
			const V3 el = sh + upper[a] * dirOf(w[a][0].at(t), w[a][1].at(t), s);
			const double fl = std::max(w[a][0].at(t) + 10 * M_PI / 180, w[a][2].at(t));
			const V3 ha = el + fore[a] * dirOf(fl, w[a][3].at(t), s);
			p.m[dsp::markerOf(a, 0)] = sh;
			p.m[dsp::markerOf(a, 1)] = el;
			p.m[dsp::markerOf(a, 2)] = ha;
		}
		return p;
	}
};

dsp::TrackerConfig rawConfig()
{
	dsp::TrackerConfig c;
	c.oneEuro.enabled = false;  // accuracy is judged on raw positions
	return c;
}

struct Stats {
	std::vector<double> err[4];  // by status
	int swaps = 0;
	int frames = 0;
	int plausible = 0;  // frames with all six markers measured/single-view within 20 mm
	int counts[4] = {0, 0, 0, 0};
	void add(const dsp::PoseFrame &f, const Pose &truth)
	{
		++frames;
		bool good = true;
		for (int m = 0; m < 6; ++m)
			good &= f.markers[m].status >= TrackStatus::kSingleView &&
				norm(fromQ(f.markers[m].posMmQ16) - truth.m[m]) < 20;
		plausible += good;
		for (int m = 0; m < 6; ++m) {
			const auto st = int(f.markers[m].status);
			++counts[st];
			if (f.markers[m].status == TrackStatus::kMissing)
				continue;
			const V3 p = fromQ(f.markers[m].posMmQ16);
			const double own = norm(p - truth.m[m]);
			const double other = norm(p - truth.m[m < 3 ? m + 3 : m - 3]);
			err[st].push_back(own);
			if (other < own && f.markers[m].status != TrackStatus::kPredicted)
				++swaps;
		}
	}
	static double mean(const std::vector<double> &v)
	{
		double s = 0;
		for (double x : v)
			s += x;
		return v.empty() ? 0 : s / double(v.size());
	}
	static double pct(std::vector<double> v, double q)
	{
		if (v.empty())
			return 0;
		std::sort(v.begin(), v.end());
		return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
	}
	void print(const char *name) const
	{
		const char *names[4] = {"missing", "predicted", "single", "measured"};
		mocapi::test::report("[%s] frames %d swaps %d plausible (all six within 20 mm) %.2f %%\n", name, frames, swaps,
			    100.0 * plausible / frames);
		for (int s = 1; s < 4; ++s)
			mocapi::test::report("  %-9s n=%5d  mean %.2f mm  p50 %.2f  p99 %.2f  max %.2f\n", names[s],
				    int(err[s].size()), mean(err[s]), pct(err[s], 0.5), pct(err[s], 0.99),
				    pct(err[s], 1.0));
		mocapi::test::report("  missing   n=%5d\n", counts[0]);
	}
};

const bool kAll[6] = {true, true, true, true, true, true};

struct Harness {
	Rig rig;
	Renderer ren;
	std::vector<uint8_t> mem;
	dsp::Tracker tr;
	uint64_t tUs = 0;
	explicit Harness(dsp::TrackerConfig cfg, bool parallel = false) : rig(makeRig(parallel))
	{
		cfg.cameras[0] = rig.q[0];
		cfg.cameras[1] = rig.q[1];
		mem.resize(dsp::trackerBytes(cfg));
		EXPECT_TRUE(tr.init(cfg, mem.data(), mem.size()).ok());
	}
	void observe(const Pose &p, const bool presL[6], const bool presR[6], dsp::DetectResult *l, dsp::DetectResult *r)
	{
		*l = ren.render(rig.cam[0], p, presL);
		*r = ren.render(rig.cam[1], p, presR);
	}
	dsp::PoseFrame step(const Pose &p, const bool presL[6] = kAll, const bool presR[6] = kAll)
	{
		dsp::DetectResult l, r;
		observe(p, presL, presR, &l, &r);
		return stepDet(l, r);
	}
	dsp::PoseFrame stepDet(const dsp::DetectResult &l, const dsp::DetectResult &r)
	{
		dsp::PoseFrame f;
		EXPECT_TRUE(tr.update(l, r, tUs, &f).clean());
		tUs += 40000;  // 25 fps
		return f;
	}
};

// Index of the blob in `cls` nearest to the projection of X (or -1).
int blobNear(const SimCam &c, const dsp::ClassBlobs &cls, V3 X)
{
	fw::Pixel px;
	const double P[3] = {X.x, X.y, X.z};
	if (!fw::project(c.cal, P, &px))
		return -1;
	int best = -1;
	double bd = 1e30;
	for (int k = 0; k < cls.count; ++k) {
		const double d = std::hypot(cls.blob[k].cxQ16 / kQ16 - px.u, cls.blob[k].cyQ16 / kQ16 - px.v);
		if (d < bd) {
			bd = d;
			best = k;
		}
	}
	return best;
}

// True when marker X (colour c) shows as an unoccluded, unmerged blob in this view.
bool cleanIn(const SimCam &cam, const dsp::DetectResult &det, V3 X, int c)
{
	fw::Pixel px;
	const double P[3] = {X.x, X.y, X.z};
	if (!fw::project(cam.cal, P, &px))
		return false;
	const double r = Renderer::apparentRadius(cam, X, kRadius[c]);
	for (int k = 0; k < det.cls[c].count; ++k) {
		const dsp::Blob &b = det.cls[c].blob[k];
		const double a = b.area / (M_PI * r * r);
		if (std::hypot(b.cxQ16 / kQ16 - px.u, b.cyQ16 / kQ16 - px.v) < 0.35 && a > 0.85 && a < 1.15)
			return true;
	}
	return false;
}

[[maybe_unused]] void removeBlob(dsp::ClassBlobs *cls, int k)
{
	for (int i = k; i + 1 < cls->count; ++i)
		cls->blob[i] = cls->blob[i + 1];
	--cls->count;
}

// ---------------------------------------------------------------------------

TEST(Tracker, LongRandomSequenceKeepsPairingAndIdentity)
{
	Stats all;
	for (uint32_t seed : {11u, 12u, 13u}) {
		Harness h(rawConfig());
		Actor actor(seed);
		Stats st;
		for (int i = 0; i < 1500; ++i) {
			const Pose p = actor.at(i * 0.04);
			const dsp::PoseFrame f = h.step(p);
			if (i >= 5) {
				st.add(f, p);
				all.add(f, p);
			}
		}
		st.print(("seed " + std::to_string(seed)).c_str());
		EXPECT_EQ(st.swaps, 0) << "seed " << seed;
		EXPECT_TRUE(h.tr.debug().bonesLearned);
	}
	all.print("all seeds");
	EXPECT_EQ(all.swaps, 0);
	const int total = all.frames * 6;
	EXPECT_GT(all.counts[3], total * 85 / 100);  // measured in most frames (occlusions happen)
	EXPECT_LT(all.counts[0] + all.counts[1], total * 3 / 100);  // rarely unexplained
	EXPECT_LT(Stats::mean(all.err[3]), 2.0);
	EXPECT_LT(Stats::pct(all.err[3], 0.99), 8.0);
	EXPECT_LT(Stats::pct(all.err[2], 0.5), 10.0);
	EXPECT_LT(Stats::pct(all.err[2], 0.95), 25.0);
	// Plausible pose (every marker measured or single-view within 20 mm); the paper: 75 %.
	EXPECT_GT(all.plausible, all.frames * 98 / 100);
}

TEST(Tracker, FilteredSequenceStaysCloseAndSmooth)
{
	Harness h(dsp::TrackerConfig{});
	Actor actor(21, 0.5);
	Stats st;
	for (int i = 0; i < 750; ++i) {
		const Pose p = actor.at(i * 0.04);
		const dsp::PoseFrame f = h.step(p);
		if (i >= 10)
			st.add(f, p);
	}
	st.print("one euro on");
	EXPECT_EQ(st.swaps, 0);
	EXPECT_LT(Stats::mean(st.err[3]), 6.0);  // includes filter lag
}

TEST(Tracker, InitialIdentityFollowsLeftSign)
{
	for (int sign : {1, -1}) {
		dsp::TrackerConfig cfg = rawConfig();
		cfg.leftSign = int8_t(sign);
		Harness h(cfg);
		Actor actor(31);
		actor.side = sign;
		const Pose p = actor.at(0);
		const dsp::PoseFrame f = h.step(p);
		int measured = 0;
		for (int m = 0; m < 6; ++m) {
			// A marker occluded at the very first frame may stay missing (nothing to recover
			// it from yet); every estimate given must be the right marker.
			if (f.markers[m].status == TrackStatus::kMissing)
				continue;
			measured += f.markers[m].status == TrackStatus::kMeasured;
			// A partly hidden ball located by its rim (or as a fragment) is good to a few mm, not a pixel.
			const double tol = h.tr.debug().partial[m] ? 8.0 : 3.0;
			EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), tol) << "sign " << sign << " marker " << m;
		}
		EXPECT_GE(measured, 5);
		// The actor's left shoulder is on the configured side.
		EXPECT_GT(sign * f.markers[0].posMmQ16.x, 0);
	}
}

TEST(Tracker, AmbiguousEpipolarPairsResolvedByPrediction)
{
	// Parallel cameras at the hands' height: both hands on the same image row in both views,
	// so both pairings have a ~zero ray gap and plausible depths. The elbows are hidden
	// after the warm-up, so no kinematic chain helps: only the prediction can decide.
	// The ghost pairings sit at depths 15-25 % off, so the blob-size check would already
	// reject many of them; loosen it so that every pairing passes every gate.
	dsp::TrackerConfig cfg = rawConfig();
	cfg.occlusionRatioQ16 = 32768;  // 0.5
	cfg.mergedRatioQ16 = 131072;    // 2.0
	cfg.ghostAreaRatioQ16 = 4 << 16;
	Harness h(cfg, true);
	Pose p;
	p.m[0] = {180, 450, 0};
	p.m[3] = {-180, 450, 0};
	p.m[1] = {260, 200, 150};
	p.m[4] = {-260, 200, 150};
	auto hands = [&](double t) {
		// Hands 100 mm apart in x at y = 300 (the cameras' height), moving together.
		const double cx = 60 * std::sin(t * 1.3), z = 250 + 80 * std::sin(t * 0.9);
		p.m[2] = {cx + 50, 300, z};
		p.m[5] = {cx - 50, 300, z + 20 * std::sin(t * 2.1)};
	};
	for (int i = 0; i < 40; ++i) {  // warm-up: everything visible
		hands(i * 0.04);
		(void)h.step(p);
	}
	bool pres[6] = {true, false, true, true, false, true};
	int ambiguousFrames = 0;
	Stats st;
	for (int i = 40; i < 400; ++i) {
		hands(i * 0.04);
		const dsp::PoseFrame f = h.step(p, pres, pres);
		const auto &dbg = h.tr.debug();
		int ok = 0;
		for (int a = 0; a < 2; ++a)
			for (int b = 0; b < 2; ++b)
				ok += dbg.pair[2][a][b] == dsp::PairVerdict::kOk;
		ambiguousFrames += ok == 4;
		for (int m : {2, 5}) {
			ASSERT_EQ(f.markers[m].status, TrackStatus::kMeasured) << "frame " << i;
			const double e = norm(fromQ(f.markers[m].posMmQ16) - p.m[m]);
			EXPECT_LT(e, 3.0) << "frame " << i << " marker " << m;
		}
		st.add(f, p);
	}
	mocapi::test::report("[epipolar] frames with all four hand pairings passing every gate: %d / 360\n",
		    ambiguousFrames);
	EXPECT_GT(ambiguousFrames, 300);  // the case really is ambiguous
	EXPECT_EQ(st.swaps, 0);
}

TEST(Tracker, HandsCrossingTheMidlineKeepIdentity)
{
	Harness h(rawConfig());
	Actor actor(41);
	const double d = M_PI / 180;
	auto pose = [&](double t) {
		// Elbows forward and a little inward; the forearms sweep across each other, the left
		// one higher and the right one lower so the hands pass above/below each other.
		Pose p;
		const double th = 55 * d * std::sin(t * 1.5) - 15 * d;  // inward when negative
		for (int a = 0; a < 2; ++a) {
			const double s = a == 0 ? 1.0 : -1.0;
			p.m[dsp::markerOf(a, 0)] = {s * 180, 450, 0};
			p.m[dsp::markerOf(a, 1)] = p.m[dsp::markerOf(a, 0)] + actor.upper[a] * Actor::dirOf((a == 0 ? 75 : 55) * d, -10 * d, s);
			const double sweep = th;  // mirrored: both inward at once, so the hands pass each other
			p.m[dsp::markerOf(a, 2)] = p.m[dsp::markerOf(a, 1)] + actor.fore[a] * Actor::dirOf((a == 0 ? 100 : 85) * d, sweep, s);
		}
		return p;
	};
	Stats st;
	int crossedLeft = 0;
	for (int i = 0; i < 500; ++i) {
		const Pose p = pose(i * 0.04);
		const dsp::PoseFrame f = h.step(p);
		st.add(f, p);
		if (f.markers[2].status >= TrackStatus::kSingleView && f.markers[2].posMmQ16.x < -(100 << 16))
			++crossedLeft;
	}
	st.print("crossing");
	EXPECT_EQ(st.swaps, 0);
	EXPECT_GT(crossedLeft, 50);  // the left hand really was tracked on the right side
	EXPECT_LT(Stats::mean(st.err[3]), 2.0);
}

// Warm up on a slow motion, then hold a static pose for the occlusion checks.
Pose warmUp(Harness &h, const Actor &actor, int frames)
{
	Pose p;
	for (int i = 0; i < frames; ++i) {
		p = actor.at(i * 0.04);
		(void)h.step(p);
	}
	return p;
}

// A ball partly hidden in one view: 40 % of its area left, its centroid off by its radius. The
// Detector fits a circle to every blob's outline (rim.hpp), and the visible arc of a partly
// hidden ball gives its true centre: the pairing is located by that rim (kPartial, reported
// measured and partial), not by the biased centroid. Only a blob without a usable rim (the
// Detector fits none when another component's box overlaps the blob's) falls back to the
// other view alone.
TEST(Tracker, PartlyOccludedViewIsLocatedByItsRim)
{
	for (bool withRim : {true, false}) {
		for (bool cutBox : {true, false}) {
			Harness h(rawConfig());
			h.ren.exact = true;
			Actor actor(51, 0.3, false);
			Pose p = warmUp(h, actor, 60);
			ASSERT_TRUE(h.tr.debug().bonesLearned);
			double worst = 0, worstBiased = 0;
			int judged = 0;
			for (int i = 0; i < 20; ++i) {
				p = actor.at((60 + i) * 0.04);
				dsp::DetectResult l, r;
				h.observe(p, kAll, kAll, &l, &r);
				// The left hand in the left view.
				dsp::ClassBlobs &cls = l.cls[2];
				const int k = blobNear(h.rig.cam[0], cls, p.m[2]);
				ASSERT_GE(k, 0);
				dsp::Blob &b = cls.blob[k];
				const double rpx = std::sqrt(b.area / M_PI);
				b.area = uint32_t(std::lround(b.area * 0.4));
				b.cxQ16 += int32_t(std::lround(rpx * kQ16));
				if (cutBox)
					b.x0 = int16_t(std::lround(b.cxQ16 / kQ16 - 0.9 * rpx));
				if (withRim) {
					// What fitRim gives for the visible arc: the true circle, five octants.
					fw::Pixel c;
					const double X[3] = {p.m[2].x, p.m[2].y, p.m[2].z};
					ASSERT_TRUE(fw::project(h.rig.cam[0].cal, X, &c));
					b.rim.cxQ16 = int32_t(std::lround(c.u * kQ16));
					b.rim.cyQ16 = int32_t(std::lround(c.v * kQ16));
					b.rim.rQ16 = int32_t(std::lround(Renderer::apparentRadius(h.rig.cam[0], p.m[2], kRadius[2]) * kQ16));
					b.rim.rmsQ16 = int32_t(0.2 * kQ16);
					b.rim.points = 40;
					b.rim.inliers = 30;
					b.rim.octants = 0x1f;
				}
				if (cls.count == 2 && cls.blob[0].area < cls.blob[1].area)
					std::swap(cls.blob[0], cls.blob[1]);
				// The hand hangs on the elbow: judge only frames whose elbow is itself clean.
				const bool parentClean = cleanIn(h.rig.cam[0], l, p.m[1], 1) && cleanIn(h.rig.cam[1], r, p.m[1], 1) &&
							 cleanIn(h.rig.cam[1], r, p.m[2], 2);
				// What plain triangulation of the biased centroid would give (the error avoided).
				const int kk = blobNear(h.rig.cam[0], cls, p.m[2]);
				const int kr = blobNear(h.rig.cam[1], r.cls[2], p.m[2]);
				const dsp::TriangulationQ naive = dsp::triangulate(
					dsp::pixelRay(h.rig.q[0], cls.blob[kk].cxQ16, cls.blob[kk].cyQ16),
					dsp::pixelRay(h.rig.q[1], r.cls[2].blob[kr].cxQ16, r.cls[2].blob[kr].cyQ16));
				worstBiased = std::max(worstBiased, norm(fromQ(naive.pointMmQ16) - p.m[2]));
				const dsp::PoseFrame f = h.stepDet(l, r);
				EXPECT_TRUE(h.tr.debug().blobBits[0][2][kk] & dsp::kBlobSmall);
				if (withRim) {
					EXPECT_EQ(f.markers[2].status, TrackStatus::kMeasured) << "frame " << i;
					EXPECT_EQ(h.tr.debug().blob[0][2], kk);  // the partly hidden view is used
					EXPECT_TRUE(h.tr.debug().partial[2]);    // located by its rim
				} else {
					EXPECT_EQ(f.markers[2].status, TrackStatus::kSingleView) << "frame " << i;
					EXPECT_EQ(h.tr.debug().blob[0][2], -1);  // the biased view is not used
				}
				if (!parentClean)
					continue;
				++judged;
				const double e = norm(fromQ(f.markers[2].posMmQ16) - p.m[2]);
				worst = std::max(worst, e);
				EXPECT_LT(e, 2.0) << "frame " << i;
			}
			EXPECT_GE(judged, 10);
			mocapi::test::report("[occlusion %s, %s] %d frames judged, worst error %.2f mm (naive triangulation of "
					     "the biased centroid: %.2f mm)\n",
					     cutBox ? "area+bbox" : "area only", withRim ? "rim" : "no rim", judged, worst,
					     worstBiased);
		}
	}
}

TEST(Tracker, SingleViewRecoveryAccuracy)
{
	std::vector<double> errs[2];  // elbow, hand
	int skipped = 0;
	int notSingle = 0;
	for (uint32_t seed : {61u, 62u, 63u}) {
		Harness h(rawConfig());
		Actor actor(seed, 0.5, false);
		for (int i = 0; i < 600; ++i) {
			const Pose p = actor.at(i * 0.04);
			// From frame 60 on, every 3rd frame one elbow or hand is missing in one view.
			bool pl[6] = {true, true, true, true, true, true};
			bool pr[6] = {true, true, true, true, true, true};
			const int m = (i / 3) % 2 == 0 ? 1 + (i / 6) % 2 : 4 + (i / 6) % 2;
			const bool hide = i >= 60 && i % 3 == 0;
			if (hide)
				((i / 12) % 2 ? pl : pr)[m] = false;
			dsp::DetectResult dl, dr;
			h.observe(p, pl, pr, &dl, &dr);
			const dsp::PoseFrame f = h.stepDet(dl, dr);
			if (!hide)
				continue;
			// Judge only when the marker is cleanly seen by the other camera and its parent
			// is cleanly seen by both (the synthetic arms occlude each other at times).
			const bool hidL = (i / 12) % 2;
			const int par = m - 1;
			if (!cleanIn(h.rig.cam[hidL ? 1 : 0], hidL ? dr : dl, p.m[m], dsp::colourOf(m)) ||
			    !cleanIn(h.rig.cam[0], dl, p.m[par], par % 3) || !cleanIn(h.rig.cam[1], dr, p.m[par], par % 3)) {
				++skipped;
				continue;
			}
			if (f.markers[m].status == TrackStatus::kSingleView) {
				errs[dsp::colourOf(m) - 1].push_back(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]));
			} else {
				// Rare: a neighbouring marker located by the rim of a partly hidden blob shifts the
				// joint choice (the marker is then predicted, never wrong).
				++notSingle;
				mocapi::test::report("[single view] seed %u frame %d marker %d status %d\n", seed, i, m,
					    int(f.markers[m].status));
				EXPECT_NE(f.markers[m].status, TrackStatus::kMissing) << "seed " << seed << " frame " << i;
				if (f.markers[m].status == TrackStatus::kMeasured) {
					EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 10.0);
				}
			}
		}
	}
	mocapi::test::report("[single view] %d hidden frames skipped (marker or parent not cleanly visible), %d not single view\n",
		    skipped, notSingle);
	EXPECT_LE(notSingle, 3);  // of ~520 judged
	for (int k = 0; k < 2; ++k) {
		EXPECT_GT(errs[k].size(), 150u);
		mocapi::test::report("[single view %s] n=%zu mean %.2f mm p50 %.2f p95 %.2f max %.2f\n", k ? "hand" : "elbow",
			    errs[k].size(), Stats::mean(errs[k]), Stats::pct(errs[k], 0.5), Stats::pct(errs[k], 0.95),
			    Stats::pct(errs[k], 1.0));
		EXPECT_LT(Stats::mean(errs[k]), 4.0);
		EXPECT_LT(Stats::pct(errs[k], 0.95), 12.0);
	}
}

TEST(Tracker, PredictedThenMissingAfterTimeout)
{
	Harness h(rawConfig());
	Actor actor(71, 0.5, false);
	warmUp(h, actor, 60);
	bool pres[6] = {true, true, true, true, true, false};  // right hand gone in both views
	int predicted = 0;
	for (int i = 0; i < 10; ++i) {
		const Pose p = actor.at((60 + i) * 0.04);
		const dsp::PoseFrame f = h.step(p, pres, pres);
		const uint64_t since = uint64_t(i + 1) * 40000;  // since the last sighting
		if (since <= dsp::kTrackPredictUs) {
			EXPECT_EQ(f.markers[5].status, TrackStatus::kPredicted) << i;
			EXPECT_LT(norm(fromQ(f.markers[5].posMmQ16) - p.m[5]), 60.0) << i;
			++predicted;
		} else {
			EXPECT_EQ(f.markers[5].status, TrackStatus::kMissing) << i;
		}
		EXPECT_EQ(f.joints[3].status, f.markers[5].status);  // r_fore follows its weaker marker
		EXPECT_EQ(f.markers[2].status, TrackStatus::kMeasured);
	}
	EXPECT_EQ(predicted, 3);  // 40, 80, 120 ms; 160 ms is past the 150 ms default
	// Re-acquired with the right identity.
	const Pose p = actor.at(70 * 0.04);
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.markers[5].status, TrackStatus::kMeasured);
	EXPECT_LT(norm(fromQ(f.markers[5].posMmQ16) - p.m[5]), 3.0);
}

TEST(Tracker, MergedBlobMakesThatViewUnusable)
{
	Harness h(rawConfig());
	h.ren.exact = true;
	Actor actor(81, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	double worst = 0;
	for (int i = 0; i < 20; ++i) {
		p = actor.at((60 + i) * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		// Merge the two elbow blobs of the right view into one.
		dsp::ClassBlobs &cls = r.cls[1];
		ASSERT_EQ(cls.count, 2);
		dsp::Blob a = cls.blob[0], b = cls.blob[1], m;
		m.area = a.area + b.area;
		m.cxQ16 = int32_t((int64_t(a.cxQ16) * a.area + int64_t(b.cxQ16) * b.area) / m.area);
		m.cyQ16 = int32_t((int64_t(a.cyQ16) * a.area + int64_t(b.cyQ16) * b.area) / m.area);
		m.x0 = std::min(a.x0, b.x0);
		m.y0 = std::min(a.y0, b.y0);
		m.x1 = std::max(a.x1, b.x1);
		m.y1 = std::max(a.y1, b.y1);
		cls.blob[0] = m;
		cls.count = 1;
		const dsp::PoseFrame f = h.stepDet(l, r);
		for (int e : {1, 4}) {
			EXPECT_EQ(f.markers[e].status, TrackStatus::kSingleView) << "frame " << i;
			const double err = norm(fromQ(f.markers[e].posMmQ16) - p.m[e]);
			worst = std::max(worst, err);
			EXPECT_LT(err, 10.0) << "frame " << i << " marker " << e;  // grazing rays lean on the prediction
			EXPECT_EQ(h.tr.debug().blob[1][e], -1);
		}
		EXPECT_EQ(f.joints[0].status, TrackStatus::kSingleView);
		EXPECT_EQ(f.joints[1].status, TrackStatus::kSingleView);
		EXPECT_TRUE(h.tr.debug().blobBits[1][1][0] & (dsp::kBlobLarge | dsp::kBlobElongated));  // not a disc
		EXPECT_FALSE(h.tr.debug().blobBits[1][1][0] & dsp::kBlobUsed);
	}
	mocapi::test::report("[merged] worst single-view elbow error %.2f mm\n", worst);
}

TEST(Tracker, BoneLengthsLearnedRobustly)
{
	dsp::TrackerConfig cfg = rawConfig();
	Harness h(cfg);
	Actor actor(91, 0.7);
	std::mt19937 rng(5);
	std::normal_distribution<double> noise(0, 0.15);
	for (int i = 0; i < 200; ++i) {
		if (i == 0) {
			EXPECT_FALSE(h.tr.boneLearned(dsp::kBoneLUpper));
		}
		const Pose p = actor.at(i * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		for (auto *d : {&l, &r})
			for (int c = 0; c < 3; ++c)
				for (int k = 0; k < d->cls[c].count; ++k) {
					d->cls[c].blob[k].cxQ16 += int32_t(std::lround(noise(rng) * kQ16));
					d->cls[c].blob[k].cyQ16 += int32_t(std::lround(noise(rng) * kQ16));
				}
		// Every 7th frame during learning, the left elbow is off by 2 px in the left view
		// (a wrong but gated-in measurement): the median must shrug it off.
		if (i % 7 == 3 && i < 60) {
			const int k = blobNear(h.rig.cam[0], l.cls[1], p.m[1]);
			l.cls[1].blob[k].cyQ16 += 2 << 16;
		}
		(void)h.stepDet(l, r);
	}
	const double truth[5] = {actor.upper[0], actor.fore[0], actor.upper[1], actor.fore[1], 360};
	for (int b = 0; b < dsp::kNumBones; ++b) {
		ASSERT_TRUE(h.tr.boneLearned(b));
		const double len = h.tr.boneLengthMmQ16(b) / kQ16;
		mocapi::test::report("[bones] bone %d learned %.2f mm truth %.2f mm\n", b, len, truth[b]);
		if (b == dsp::kBoneWidth)
			continue;  // the shoulder width sways with the torso only through rounding
		EXPECT_NEAR(len, truth[b], 1.5) << b;
	}
	EXPECT_NEAR(h.tr.boneLengthMmQ16(dsp::kBoneWidth) / kQ16, 360, 1.5);
}

TEST(Tracker, JointStatusAndRotationFollowMarkers)
{
	Harness h(rawConfig());
	Actor actor(101, 0.5, false);
	Pose p = warmUp(h, actor, 60);
	// A frame with every marker measured: rotations match the real-number directions.
	dsp::PoseFrame f;
	int i0 = 60;
	for (;; ++i0) {
		ASSERT_LT(i0, 200);
		p = actor.at(i0 * 0.04);
		f = h.step(p);
		bool all = true;
		for (int m = 0; m < 6; ++m)  // cleanly: no marker from a partial blob either
			all &= f.markers[m].status == TrackStatus::kMeasured && !h.tr.debug().partial[m];
		if (all)
			break;
	}
	auto rotRest = [](const dsp::QuatQ30 &q) {
		const dsp::Vec3Dir v = dsp::quatRotate(q, dsp::Vec3Dir{0, -dsp::kOneQ30, 0});
		return unit(V3{v.x / kQ30, v.y / kQ30, v.z / kQ30});
	};
	for (int arm = 0; arm < 2; ++arm) {
		const V3 up = unit(p.m[dsp::markerOf(arm, 1)] - p.m[dsp::markerOf(arm, 0)]);
		const V3 fo = unit(p.m[dsp::markerOf(arm, 2)] - p.m[dsp::markerOf(arm, 1)]);
		const dsp::QuatQ30 qu = f.joints[arm * 2].q;
		const dsp::QuatQ30 qw = dsp::quatMul(qu, f.joints[arm * 2 + 1].q);
		const double au = std::acos(std::min(1.0, dot(rotRest(qu), up))) * 180 / M_PI;
		const double af = std::acos(std::min(1.0, dot(rotRest(qw), fo))) * 180 / M_PI;
		mocapi::test::report("[joints] arm %d upper %.3f deg fore %.3f deg\n", arm, au, af);
		EXPECT_LT(au, 1.0);
		EXPECT_LT(af, 1.0);
		EXPECT_EQ(f.joints[arm * 2].status, TrackStatus::kMeasured);
		EXPECT_EQ(f.joints[arm * 2 + 1].status, TrackStatus::kMeasured);
	}
	// Left elbow seen by one camera only: both left joints single-view, right measured.
	bool pl[6] = {true, false, true, true, true, true};
	f = h.step(actor.at((i0 + 1) * 0.04), pl, kAll);
	EXPECT_EQ(f.markers[1].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[0].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[1].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[2].status, TrackStatus::kMeasured);
	// Left elbow gone from both views for long: both left joints missing; left hand stays.
	for (int i = 0; i < 6; ++i)
		f = h.step(actor.at((i0 + 2 + i) * 0.04), pl, pl);
	EXPECT_EQ(f.markers[1].status, TrackStatus::kMissing);
	EXPECT_EQ(f.joints[0].status, TrackStatus::kMissing);
	EXPECT_EQ(f.joints[1].status, TrackStatus::kMissing);
	EXPECT_GE(f.markers[2].status, TrackStatus::kSingleView);
	EXPECT_EQ(f.joints[3].status, TrackStatus::kMeasured);
}

// Real segmentation gives blobs smaller than pi r^2 (edge pixels lost): the tracker learns
// the scale per colour and judges occlusion relative to it.
void shrinkAreas(dsp::DetectResult *d, double k)
{
	const double rk = std::sqrt(k);
	for (int c = 0; c < 3; ++c)
		for (int i = 0; i < d->cls[c].count; ++i) {
			dsp::Blob &b = d->cls[c].blob[i];
			b.area = uint32_t(std::lround(b.area * k));
			const double cx = (b.x0 + b.x1) / 2.0, cy = (b.y0 + b.y1) / 2.0;
			const double hw = (b.x1 - b.x0) / 2.0 * rk, hh = (b.y1 - b.y0) / 2.0 * rk;
			b.x0 = int16_t(std::lround(cx - hw));
			b.x1 = int16_t(std::lround(cx + hw));
			b.y0 = int16_t(std::lround(cy - hh));
			b.y1 = int16_t(std::lround(cy + hh));
		}
}

TEST(Tracker, SegmentationAreaScaleIsLearned)
{
	Harness h(rawConfig());
	Actor actor(141, 0.5, false);
	Stats st;
	for (int i = 0; i < 300; ++i) {
		const Pose p = actor.at(i * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		shrinkAreas(&l, 0.7);
		shrinkAreas(&r, 0.7);
		const dsp::PoseFrame f = h.stepDet(l, r);
		if (i >= 5)
			st.add(f, p);
	}
	st.print("area scale 0.7");
	for (int c = 0; c < 3; ++c) {
		ASSERT_TRUE(h.tr.areaScaleLearned(c));
		mocapi::test::report("[area scale] colour %d learned %.3f (truth ~0.70 times pixelisation)\n", c,
			    h.tr.areaScaleQ16(c) / kQ16);
		EXPECT_NEAR(h.tr.areaScaleQ16(c) / kQ16, 0.7, 0.06);
	}
	EXPECT_EQ(st.swaps, 0);
	EXPECT_GT(st.counts[3], st.frames * 6 * 85 / 100);
	EXPECT_LT(Stats::mean(st.err[3]), 2.0);
	// Occlusion is still caught relative to the learned scale.
	h.ren.exact = true;
	int single = 0;
	for (int i = 300; i < 310; ++i) {
		const Pose p = actor.at(i * 0.04);
		dsp::DetectResult l, r;
		h.observe(p, kAll, kAll, &l, &r);
		shrinkAreas(&l, 0.7);
		shrinkAreas(&r, 0.7);
		const int k = blobNear(h.rig.cam[0], l.cls[2], p.m[2]);
		ASSERT_GE(k, 0);
		dsp::Blob &b = l.cls[2].blob[k];
		b.area = uint32_t(std::lround(b.area * 0.4));
		b.cxQ16 += int32_t(std::lround(std::sqrt(b.area / 0.4 / 0.7 / M_PI) * kQ16));
		const dsp::PoseFrame f = h.stepDet(l, r);
		single += f.markers[2].status == TrackStatus::kSingleView;
		EXPECT_LT(norm(fromQ(f.markers[2].posMmQ16) - p.m[2]), 4.0);
	}
	EXPECT_GE(single, 9);
}

TEST(Tracker, ShoulderSeenOnceUsesTheShoulderWidth)
{
	Harness h(rawConfig());
	h.ren.exact = true;
	Actor actor(121, 0.3, false);
	warmUp(h, actor, 60);
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneWidth));
	double worst = 0;
	int judged = 0;
	for (int i = 0; i < 20; ++i) {
		const Pose p = actor.at((60 + i) * 0.04);
		bool pl[6] = {true, true, true, i % 2 == 0, true, true};  // right shoulder: one view only
		bool pr[6] = {true, true, true, i % 2 == 1, true, true};
		dsp::DetectResult l, r;
		h.observe(p, pl, pr, &l, &r);
		const dsp::PoseFrame f = h.stepDet(l, r);
		if (!cleanIn(h.rig.cam[i % 2 ? 1 : 0], i % 2 ? r : l, p.m[3], 0))
			continue;
		++judged;
		EXPECT_EQ(f.markers[3].status, TrackStatus::kSingleView) << i;
		const double e = norm(fromQ(f.markers[3].posMmQ16) - p.m[3]);
		worst = std::max(worst, e);
		EXPECT_LT(e, 3.0) << i;
	}
	EXPECT_GE(judged, 15);
	mocapi::test::report("[shoulder single view] %d frames, worst %.2f mm\n", judged, worst);
}

TEST(Tracker, LostShoulderIgnoresAGhostFarFromItsLastPosition)
{
	// Both shoulders hidden longer than the prediction lasts (the tracks are lost), then a
	// shoulder-coloured ball appears on the left shoulder's left-view ray, ~1 m farther away:
	// both views agree on it (zero ray gap, the right size at its depth, in the volume, on the
	// left side of the midline), so only the shoulder's last firm position can reject it.
	// (The failure mode of take "dance" frame 180: a partly hidden shoulder's blob paired into
	// a far ghost and reported as measured 1062 mm off.)
	Harness h(rawConfig());
	Actor actor(141, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	ASSERT_EQ(h.step(p).markers[0].status, TrackStatus::kMeasured);
	const V3 S = p.m[0];
	const V3 ghost = S + 0.55 * (S - h.rig.cam[0].C);
	bool hide[6] = {false, true, true, false, true, true};
	for (int i = 0; i < 10; ++i)  // 400 ms > predictUs
		EXPECT_NE(h.step(p, hide, hide).markers[0].status, TrackStatus::kMeasured) << i;
	Pose g = p;
	g.m[0] = ghost;
	bool onlyGhost[6] = {true, false, false, false, true, true};  // no left arm chain to help
	int ghostPairs = 0;
	for (int i = 0; i < 5; ++i) {
		const dsp::PoseFrame f = h.step(g, onlyGhost, onlyGhost);
		ghostPairs += h.tr.debug().pair[0][0][0] == dsp::PairVerdict::kOk;
		if (f.markers[0].status != TrackStatus::kMissing && f.markers[0].status != TrackStatus::kPredicted) {
			EXPECT_LT(norm(fromQ(f.markers[0].posMmQ16) - S), 100.0) << i;
		}
	}
	EXPECT_EQ(ghostPairs, 5);  // the ghost really passes every pairing gate
	// The real shoulder comes back where it was: re-acquired at once.
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.markers[0].status, TrackStatus::kMeasured);
	EXPECT_LT(norm(fromQ(f.markers[0].posMmQ16) - S), 3.0);
	// Without the re-acquisition gate and the reach around the shoulder homes the ghost is
	// taken (the test really tests the gates).
	dsp::TrackerConfig open = rawConfig();
	open.reacqMmPerS[0] = 0;
	open.shoulderRoamMmQ16 = 0;
	Harness h2(open);
	p = warmUp(h2, actor, 60);
	(void)h2.step(p);
	for (int i = 0; i < 10; ++i)
		(void)h2.step(p, hide, hide);
	const dsp::PoseFrame f2 = h2.step(g, onlyGhost, onlyGhost);
	EXPECT_EQ(f2.markers[0].status, TrackStatus::kMeasured);
	EXPECT_GT(norm(fromQ(f2.markers[0].posMmQ16) - S), 500.0);
	// Even then it is not reported ok: the ghost is beyond the reach of the right arm's
	// elbow and hand (shoulder width plus the bones on the way), and takes the miss in M_err.
	const double reachMiss = norm(ghost - p.m[4]) - (360 + actor.upper[1]) * 1.25 - 10;
	ASSERT_GT(reachMiss, 100.0);
	EXPECT_GT(f2.markers[0].errMmQ16 / kQ16, reachMiss);
	EXPECT_FALSE(dsp::seenThisFrame(f2.markers[0]));
	EXPECT_TRUE(dsp::seenThisFrame(f2.markers[5]));
}

TEST(Tracker, PairingsOutsideTheWorkingVolumeAreRejected)
{
	dsp::TrackerConfig cfg = rawConfig();
	cfg.volumeMaxMmQ16.y = 400 << 16;  // cuts off the shoulders (y ~ 450)
	Harness h(cfg);
	Actor actor(131, 0.3, false);
	const Pose p = actor.at(0);
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.markers[0].status, TrackStatus::kMissing);
	EXPECT_EQ(f.markers[3].status, TrackStatus::kMissing);
	int volume = 0;
	for (int i = 0; i < 2; ++i)
		for (int j = 0; j < 2; ++j)
			volume += h.tr.debug().pair[0][i][j] == dsp::PairVerdict::kVolume;
	EXPECT_GE(volume, 2);  // at least the two true shoulder pairings
	int kept = 0;
	for (int m : {1, 2, 4, 5}) {  // the rest is still found, on the right arm
		if (p.m[m].y > 380)
			continue;  // (also outside, or too close to the cut)
		++kept;
		ASSERT_NE(f.markers[m].status, TrackStatus::kMissing) << m;
		EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 3.0) << m;
	}
	EXPECT_GE(kept, 2);
}

// A fast hand that goes out of sight: its prediction names it only while its uncertainty
// (20 mm + speed x time since its last own depth, the M_err of a predicted marker) stays
// within the 200 mm prediction gate; beyond, the track is lost (missing, not predicted), so
// a drifted prediction cannot hold it off a ball while its twin takes the wrong one.
TEST(Tracker, FastHandPredictionIsDroppedOnceAsUncertainAsItsGate)
{
	Harness h(rawConfig());
	Actor actor(151, 0.3, false);
	Pose p = warmUp(h, actor, 40);
	const double omega = 12.0;  // rad/s: the right forearm turns about the vertical through its elbow
	const V3 el = p.m[4];
	const V3 fore = p.m[5] - el;
	auto sweep = [&](int i) {
		Pose q = p;
		const double a = omega * 0.04 * (i + 1);
		q.m[5] = el + V3{fore.x * std::cos(a) + fore.z * std::sin(a), fore.y, -fore.x * std::sin(a) + fore.z * std::cos(a)};
		return q;
	};
	const double hSpeed = omega * std::hypot(fore.x, fore.z);  // mm/s of the true hand
	std::printf("[fast hand] true speed %.0f mm/s\n", hSpeed);
	V3 last, prev;
	for (int i = 0; i < 6; ++i) {
		const dsp::PoseFrame f = h.step(sweep(i));
		ASSERT_EQ(f.markers[5].status, TrackStatus::kMeasured) << i;
		prev = last;
		last = fromQ(f.markers[5].posMmQ16);
	}
	const double speed = norm(last - prev) / 0.04;  // mm/s, the track's last velocity sample
	EXPECT_GT(speed, 0.8 * hSpeed);  // the chord of the arc, a little shorter than the arc
	EXPECT_LT(speed, 1.05 * hSpeed);
	bool pres[6] = {true, true, true, true, true, false};
	const dsp::PoseFrame f1 = h.step(sweep(6), pres, pres);  // 40 ms unseen
	EXPECT_EQ(f1.markers[5].status, TrackStatus::kPredicted);
	// Its M_err is 20 mm + the track's speed (a running mean of the chords) x 40 ms.
	const double err1 = f1.markers[5].errMmQ16 / kQ16;
	EXPECT_GT(err1, 20 + 0.7 * speed * 0.04);
	EXPECT_LT(err1, 20 + 1.05 * speed * 0.04);
	ASSERT_LT(err1, 200.0);
	ASSERT_GT(20 + 2 * (err1 - 20), 220.0);  // at 80 ms the same speed reaches past the gate
	const dsp::PoseFrame f2 = h.step(sweep(7), pres, pres);  // 80 ms unseen
	EXPECT_EQ(f2.markers[5].status, TrackStatus::kMissing);
	EXPECT_EQ(f2.markers[2].status, TrackStatus::kMeasured);
	// A slow hand keeps its prediction the whole predictUs (PredictedThenMissingAfterTimeout).
}

// Both hands out of sight with their elbows until their tracks are lost, then the hands come
// back alone: each is named by its last firm position only, which after a fast crossing is
// as likely the twin's ball. Such a hand is reported with its twin's distance in M_err (not
// ok) until its chain confirms it: its elbow measured and the learned forearm in tolerance;
// its twin, measured elsewhere and confirmed, confirms it in turn.
TEST(Tracker, HandsTakenUpWhileBothWereLostAreNotTrustedUntilTheirChainConfirms)
{
	Harness h(rawConfig());
	Actor actor(161, 0.3, false);
	Pose p = warmUp(h, actor, 60);
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneLFore));
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneRFore));
	bool hidden[6] = {true, false, false, true, false, false};
	for (int i = 0; i < 6; ++i)  // 240 ms > predictUs
		(void)h.step(p, hidden, hidden);
	bool handsOnly[6] = {true, false, true, true, false, true};
	for (int i = 0; i < 3; ++i) {
		const dsp::PoseFrame f = h.step(p, handsOnly, handsOnly);
		for (int m : {2, 5}) {
			ASSERT_EQ(f.markers[m].status, TrackStatus::kMeasured) << i << " " << m;
			EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 5.0) << i << " " << m;
			const double twinDist = norm(p.m[m] - p.m[(m + 3) % 6]);
			EXPECT_GT(f.markers[m].errMmQ16 / kQ16, twinDist) << i << " " << m;
			EXPECT_FALSE(dsp::seenThisFrame(f.markers[m])) << i << " " << m;
		}
	}
	// The left elbow comes back: its hand is confirmed by the forearm, the right hand by its
	// confirmed twin.
	bool leftElbow[6] = {true, true, true, true, false, true};
	const dsp::PoseFrame f = h.step(p, leftElbow, leftElbow);
	for (int m : {1, 2, 5}) {
		EXPECT_TRUE(dsp::seenThisFrame(f.markers[m])) << m;
		EXPECT_LT(f.markers[m].errMmQ16 / kQ16, 40.0) << m;
	}
	// Without the elbows and without a lost twin (only one hand lost) a hand is trusted at once.
	Harness h2(rawConfig());
	p = warmUp(h2, actor, 60);
	bool rightHandHidden[6] = {true, true, true, true, true, false};
	for (int i = 0; i < 6; ++i)
		(void)h2.step(p, rightHandHidden, rightHandHidden);
	const dsp::PoseFrame g = h2.step(p);
	EXPECT_EQ(g.markers[5].status, TrackStatus::kMeasured);
	EXPECT_TRUE(dsp::seenThisFrame(g.markers[5]));
}

TEST(Tracker, ResetForgetsEverything)
{
	Harness h(rawConfig());
	Actor actor(111);
	warmUp(h, actor, 60);
	ASSERT_TRUE(h.tr.boneLearned(dsp::kBoneLFore));
	h.tr.reset();
	EXPECT_FALSE(h.tr.boneLearned(dsp::kBoneLFore));
	const Pose p = actor.at(100 * 0.04);
	const dsp::PoseFrame f = h.step(p);
	EXPECT_EQ(f.frame, 0u);
	for (int m = 0; m < 6; ++m)
		EXPECT_LT(norm(fromQ(f.markers[m].posMmQ16) - p.m[m]), 3.0) << m;
}

TEST(Tracker, MemoryIsAsDocumented)
{
	const Rig rig = makeRig(false);
	dsp::TrackerConfig cfg;
	cfg.cameras[0] = rig.q[0];
	cfg.cameras[1] = rig.q[1];
	const size_t bytes = dsp::trackerBytes(cfg);
	mocapi::test::report("[size] trackerBytes = %zu, sizeof(Tracker) = %zu\n", bytes, sizeof(dsp::Tracker));
	if (sizeof(void *) == 8) {
		EXPECT_EQ(bytes, 8952u);  // tracker.hpp's sum on LP64
	}
	std::vector<uint8_t> mem(bytes + 1);
	dsp::Tracker tr;
	EXPECT_EQ(tr.init(cfg, mem.data(), bytes - 1).errors, dsp::kErrMemory);
	EXPECT_EQ(tr.init(cfg, nullptr, bytes).errors, dsp::kErrMemory);
	dsp::TrackerConfig noCamera = cfg;
	noCamera.cameras[1].width = 0;
	EXPECT_EQ(dsp::trackerBytes(noCamera), 0u);
	EXPECT_EQ(tr.init(noCamera, mem.data(), mem.size()).errors, dsp::kErrConfig);
	dsp::PoseFrame f;
	EXPECT_EQ(tr.update({}, {}, 0, &f).errors, dsp::kErrInput);  // no successful init
	// Any alignment of the caller's memory, and the same result wherever it sits.
	Harness aligned(dsp::TrackerConfig{});
	ASSERT_TRUE(tr.init(cfg, mem.data() + 1, bytes).ok());
	const Actor actor(5);
	for (int k = 0; k < 20; ++k) {
		dsp::DetectResult l, r;
		aligned.observe(actor.at(k * 0.04), kAll, kAll, &l, &r);
		const dsp::PoseFrame a = aligned.stepDet(l, r);
		dsp::PoseFrame b;
		ASSERT_TRUE(tr.update(l, r, a.tUs, &b).clean());
		EXPECT_EQ(std::memcmp(&a.markers, &b.markers, sizeof a.markers), 0) << k;
	}
}

} // namespace
