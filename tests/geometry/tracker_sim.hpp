#pragma once
// The tracker tests' synthetic actor (test_tracker*.cpp): a real-number rig of two cameras,
// an actor moving six markers, and a renderer that draws every marker as a disc of its
// apparent radius into a per-view owner map (nearer markers hide farther ones; touching
// same-colour discs merge into one blob), then measures blobs like the detector does; a
// Harness that feeds them to a dsp::Tracker. Test-only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "calib/calib_model.hpp"
#include "calib/camera_q.hpp"
#include "dsp/quat.hpp"
#include "dsp/tracker.hpp"
#include "sim_rig.hpp"
#include "support/report.hpp"

namespace mocapi::test::tracker_sim {

using dsp::TrackStatus;

inline constexpr double kQ30 = 1073741824.0;

inline constexpr int kW = 640, kH = 480;
inline constexpr double kRadius[3] = {20, 20, 35}; // shoulder, elbow, hand (matches the defaults)

inline SimCam makeCam(const char *name, V3 C, V3 target, double f, double k1)
{
	return test::makeSimCam(name, C, target, f, k1, kW, kH);
}

struct Rig {
	SimCam cam[2];
	dsp::CameraQ q[2];
};

// Default rig: cameras 600 mm apart, 1.8 m in front of the actor, toed in, mild barrel.
inline Rig makeRig(bool parallel = false)
{
	Rig r;
	if (parallel) {
		// Side by side at the markers' height, optical axes parallel: epipolar lines are
		// rows.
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
	V3 m[6]; // l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand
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
		if (!fw::project(c.cal, A, &a) || !fw::project(c.cal, B, &b) ||
		    !fw::project(c.cal, P, &p) || !fw::project(c.cal, Q, &q))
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
							if (xx >= 0 && yy >= 0 && xx < kW &&
							    yy < kH &&
							    owner[size_t(yy) * kW + size_t(xx)] ==
								other)
								touch[dsp::colourOf(m)] = true;
						}
				}
		}
		for (int m = 0; m < 6; ++m)
			if (exact && disc[m].ok && !touch[dsp::colourOf(m)] &&
			    acc[m].n * 100 >= total[m] * 97) {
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
				b.cxQ16 =
				    int32_t(std::lround((a.exact ? a.ex : a.sx / a.n) * kQ16));
				b.cyQ16 =
				    int32_t(std::lround((a.exact ? a.ey : a.sy / a.n) * kQ16));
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
	double upper[2] = {290, 284}; // left, right
	double fore[2] = {268, 262};
	struct Wave {
		double mid, amp, f1, p1, f2, p2;
		double at(double t) const
		{
			return mid + amp * (0.6 * std::sin(2 * M_PI * f1 * t + p1) +
					    0.4 * std::sin(2 * M_PI * f2 * t + p2));
		}
	};
	Wave w[2][4]; // per arm: upper flex, upper abduction, fore flex, fore abduction
	Wave sway[3];
	double side = 1; // leftSign

	explicit Actor(uint32_t seed, double speed = 1.0, bool crossing = true)
	{
		std::mt19937 rng(seed);
		std::uniform_real_distribution<double> U(0, 1);
		auto wave = [&](double lo, double hi) {
			return Wave{(lo + hi) / 2,
				    (hi - lo) / 2,
				    speed * (0.05 + 0.3 * U(rng)),
				    2 * M_PI * U(rng),
				    speed * (0.1 + 0.4 * U(rng)),
				    2 * M_PI * U(rng)};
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
		return unit({sideSign * std::sin(abd), -std::cos(flex) * std::cos(abd),
			     std::sin(flex) * std::cos(abd)});
	}
	Pose at(double t) const
	{
		Pose p;
		const V3 torso = {sway[0].at(t), 450 + 0.5 * sway[1].at(t), sway[2].at(t)};
		for (int a = 0; a < 2; ++a) {
			const double s = (a == 0 ? 1.0 : -1.0) * side; // outward direction along x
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

inline dsp::TrackerConfig rawConfig()
{
	dsp::TrackerConfig c;
	c.oneEuro.enabled = false; // accuracy is judged on raw positions
	return c;
}

struct Stats {
	std::vector<double> err[4]; // by status
	int swaps = 0;
	int frames = 0;
	int plausible = 0; // frames with all six markers measured/single-view within 20 mm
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
		mocapi::test::report(
		    "[%s] frames %d swaps %d plausible (all six within 20 mm) %.2f %%\n", name,
		    frames, swaps, 100.0 * plausible / frames);
		for (int s = 1; s < 4; ++s)
			mocapi::test::report(
			    "  %-9s n=%5d  mean %.2f mm  p50 %.2f  p99 %.2f  max %.2f\n", names[s],
			    int(err[s].size()), mean(err[s]), pct(err[s], 0.5), pct(err[s], 0.99),
			    pct(err[s], 1.0));
		mocapi::test::report("  missing   n=%5d\n", counts[0]);
	}
};

inline constexpr bool kAll[6] = {true, true, true, true, true, true};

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
	void observe(const Pose &p, const bool presL[6], const bool presR[6], dsp::DetectResult *l,
		     dsp::DetectResult *r)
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
		tUs += 40000; // 25 fps
		return f;
	}
};

// Index of the blob in `cls` nearest to the projection of X (or -1).
inline int blobNear(const SimCam &c, const dsp::ClassBlobs &cls, V3 X)
{
	fw::Pixel px;
	const double P[3] = {X.x, X.y, X.z};
	if (!fw::project(c.cal, P, &px))
		return -1;
	int best = -1;
	double bd = 1e30;
	for (int k = 0; k < cls.count; ++k) {
		const double d =
		    std::hypot(cls.blob[k].cxQ16 / kQ16 - px.u, cls.blob[k].cyQ16 / kQ16 - px.v);
		if (d < bd) {
			bd = d;
			best = k;
		}
	}
	return best;
}

// True when marker X (colour c) shows as an unoccluded, unmerged blob in this view.
inline bool cleanIn(const SimCam &cam, const dsp::DetectResult &det, V3 X, int c)
{
	fw::Pixel px;
	const double P[3] = {X.x, X.y, X.z};
	if (!fw::project(cam.cal, P, &px))
		return false;
	const double r = Renderer::apparentRadius(cam, X, kRadius[c]);
	for (int k = 0; k < det.cls[c].count; ++k) {
		const dsp::Blob &b = det.cls[c].blob[k];
		const double a = b.area / (M_PI * r * r);
		if (std::hypot(b.cxQ16 / kQ16 - px.u, b.cyQ16 / kQ16 - px.v) < 0.35 && a > 0.85 &&
		    a < 1.15)
			return true;
	}
	return false;
}

// Warm up on a slow motion, then hold a static pose for the occlusion checks.
inline Pose warmUp(Harness &h, const Actor &actor, int frames)
{
	Pose p;
	for (int i = 0; i < frames; ++i) {
		p = actor.at(i * 0.04);
		(void)h.step(p);
	}
	return p;
}

// Real segmentation gives blobs smaller than pi r^2 (edge pixels lost): the tracker learns
// the scale per colour and judges occlusion relative to it.
inline void shrinkAreas(dsp::DetectResult *d, double k)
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

} // namespace mocapi::test::tracker_sim
