// Tracker on partly hidden balls, through the real Detector -> Tracker chain.
//
// The tracker locates a ball by the circle fitted to its blob outline (rim), places a ball
// hidden down to a sliver in one view on the other view's rim ray (fragment), and splits a
// merged blob of two touching same-colour balls by their predicted circles. Those paths need
// the Detector's per-blob rim and outline data, so here every frame is rendered: two pinhole
// cameras 1.5 m from the actor, 640x480 planar 4:2:2 (kChromaRows), a plain light wall
// (learned as the background model), marker balls as antialiased discs of their projected
// radius (~7 px balls, ~14 px gloves) in marker colours, and dark grey bars (limbs) drawn over
// them in image space. Detector::detect runs on both views and Tracker::update on the pair
// (firmware defaults via makeDetectConfig / makeTrackerConfig, One Euro off); marker positions
// are compared with the true 3D centres. Every case starts with 24 clean frames (tracks, bones
// and area scales learned).
//
// Cases: (a) a shoulder and an elbow ball half covered in one view stay measured within 6 mm
// (mean < 5) by their rims, where triangulating the centroids errs by 3x as much or more;
// (b) an elbow reduced to a 25-35 % sliver in one view is measured within 10 mm, and a 10 %
// sliver (no usable rim of its own: the fragment path) within 10 mm, mean < 5; (c) the two
// gloves touching (one blob in both views) while they move stay measured, unswapped, within
// 10 mm; (d) slivers without a good other view give
// no kMeasured or single-view ghost farther than 30 mm. Figures are printed per frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/dsp_config.hpp"
#include "calib/calib_model.hpp"
#include "sim_rig.hpp"
#include "calib/camera_q.hpp"
#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "dsp/geometry.hpp"
#include "dsp/tracker.hpp"
#include "take/config.hpp"
#include "support/report.hpp"

namespace {

using namespace mocapi;
using dsp::TrackStatus;

// ---- real-number model (test side only) ----

using namespace mocapi::test;  // the real-number rig: V3, SimCam, toQ/fromQ (sim_rig.hpp)
V3 lerp(V3 a, V3 b, double s) { return a + s * (b - a); }

constexpr int kW = 640, kH = 480;
constexpr double kRadius[3] = {20, 20, 35};  // shoulder, elbow, hand: the tracker defaults
constexpr uint64_t kFrameUs = 50000;         // 20 fps

SimCam makeCam(const char *name, V3 C, V3 target, double f, double k1)
{
	return test::makeSimCam(name, C, target, f, k1, kW, kH);
}

bool project(const SimCam &c, V3 X, double *u, double *v)
{
	fw::Pixel p;
	const double a[3] = {X.x, X.y, X.z};
	if (!fw::project(c.cal, a, &p))
		return false;
	*u = p.u;
	*v = p.v;
	return true;
}

// Apparent radius: half the spread of the projections of X -+ R along the image axes.
double apparentRadius(const SimCam &c, V3 X, double R)
{
	double au, av, bu, bv, pu, pv, qu, qv;
	if (!project(c, X - R * c.ax, &au, &av) || !project(c, X + R * c.ax, &bu, &bv) ||
	    !project(c, X - R * c.ay, &pu, &pv) || !project(c, X + R * c.ay, &qu, &qv))
		return 0;
	return 0.25 * (std::hypot(bu - au, bv - av) + std::hypot(qu - pu, qv - pv));
}

struct Pose {
	V3 m[6];  // l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand
};

// Seated actor, left arm on +x (leftSign +1). Hands are placed; each elbow follows by
// two-link inverse kinematics (bones of constant length, elbow bent down and outward).
constexpr double kUpper[2] = {290, 284}, kFore[2] = {268, 262};

V3 elbowIk(V3 S, V3 H, double U, double F, V3 hint)
{
	const V3 n = unit(H - S);
	const double d = std::min(norm(H - S), U + F - 1);
	const double a = (U * U - F * F + d * d) / (2 * d);
	const double h = std::sqrt(std::max(0.0, U * U - a * a));
	const V3 p = unit(hint - dot(hint, n) * n);
	return S + a * n + h * p;
}

Pose actor(double t, V3 handL, V3 handR)
{
	Pose p;
	const V3 sway = {2 * std::sin(2 * M_PI * 0.3 * t), 1.5 * std::sin(2 * M_PI * 0.2 * t), 0};
	const V3 hands[2] = {handL, handR};
	for (int a = 0; a < 2; ++a) {
		const double s = a == 0 ? 1.0 : -1.0;
		const V3 S = sway + V3{s * 180, 450, 0};
		p.m[dsp::markerOf(a, 0)] = S;
		p.m[dsp::markerOf(a, 2)] = hands[a];
		p.m[dsp::markerOf(a, 1)] = elbowIk(S, hands[a], kUpper[a], kFore[a], {s * 0.8, -1, -0.2});
	}
	return p;
}

// The default slow motion: hands in front of the belly, circling gently.
void baseHands(double t, V3 *l, V3 *r)
{
	const double w = 2 * M_PI * 0.4;
	*l = {150 + 30 * std::sin(w * t), 170 + 20 * std::sin(0.7 * w * t + 1), 250 + 20 * std::cos(w * t)};
	*r = {-150 + 25 * std::sin(w * t + 2), 170 + 20 * std::sin(0.8 * w * t), 250 + 20 * std::cos(w * t + 1)};
}

// ---- rendering ----

struct Rgb {
	double r, g, b;
};
const Rgb kMarkerRgb[3] = {{90, 190, 255}, {255, 90, 190}, {255, 225, 40}};  // light blue, pink, yellow
const Rgb kBarRgb = {55, 55, 60};                                                 // dark sleeve

Rgb wall(int x, int y) { return {172 + 12.0 * x / kW, 176 - 6.0 * y / kH, 170 + 8.0 * y / kH}; }

// BT.601 limited range.
void rgbToYuv(const Rgb &c, double *y, double *u, double *v)
{
	const double ey = (0.299 * c.r + 0.587 * c.g + 0.114 * c.b) / 255.0;
	*y = 16.0 + 219.0 * ey;
	*u = 128.0 + 224.0 * (c.b / 255.0 - ey) / 1.772;
	*v = 128.0 + 224.0 * (c.r / 255.0 - ey) / 1.402;
}
uint8_t q8(double x) { return uint8_t(std::clamp(std::lround(x), 0L, 255L)); }

struct Disc {
	double u, v, r, depth;
	int colour;
};

// An occluder in image space: a band of half-width hw around the segment centre +- hl dir.
struct Bar {
	double u, v, du, dv, hl, hw;  // centre, unit direction, half length, half width
};

// 4x4 supersampled coverage of pixel (x, y) by an inside() test, exact away from the edge.
template<typename In>
double coverage(In inside, double margin)
{
	if (margin >= 0.75)
		return 1.0;
	if (margin <= -0.75)
		return 0.0;
	int n = 0;
	for (int sy = 0; sy < 4; ++sy)
		for (int sx = 0; sx < 4; ++sx)
			n += inside(-0.5 + (sx + 0.5) / 4.0, -0.5 + (sy + 0.5) / 4.0);
	return n / 16.0;
}

double discCov(const Disc &d, int x, int y)
{
	const double dx = x - d.u, dy = y - d.v;
	const double margin = d.r - std::hypot(dx, dy);
	return coverage([&](double ox, double oy) { return (dx + ox) * (dx + ox) + (dy + oy) * (dy + oy) <= d.r * d.r; },
			margin);
}

double barCov(const Bar &b, int x, int y)
{
	const double ex = x - b.u, ey = y - b.v;
	const double along = ex * b.du + ey * b.dv, across = -ex * b.dv + ey * b.du;
	const double margin = std::min(b.hl - std::abs(along), b.hw - std::abs(across));
	return coverage(
		[&](double ox, double oy) {
			const double a = (ex + ox) * b.du + (ey + oy) * b.dv, c = -(ex + ox) * b.dv + (ey + oy) * b.du;
			return std::abs(a) <= b.hl && std::abs(c) <= b.hw;
		},
		margin);
}

#ifndef PARTIAL_CHROMA_ROWS
#define PARTIAL_CHROMA_ROWS 1
#endif
// 1: I422 (4:2:2, the chroma grid of YUYV), 2: I420 (4:2:0). 4:2:2 by default: with 4:2:0 the
// 2x2 chroma blocks quantise a ~7 px ball's segmented edge by up to a pixel vertically too, which
// about doubles the rim-located error of a half-hidden ball (shoulder case: mean 9.2 mm in 4:2:0,
// 4.6 mm in 4:2:2; the centroid is ~17 mm off in both).
constexpr int kChromaRows = PARTIAL_CHROMA_ROWS;
constexpr dsp::PixelFormat kFormat = kChromaRows == 2 ? dsp::PixelFormat::kI420 : dsp::PixelFormat::kI422;
struct Planes {
	std::vector<uint8_t> y = std::vector<uint8_t>(size_t(kW) * kH);
	std::vector<uint8_t> u = std::vector<uint8_t>(size_t(kW / 2) * (kH / kChromaRows));
	std::vector<uint8_t> v = std::vector<uint8_t>(size_t(kW / 2) * (kH / kChromaRows));
	dsp::ImageView view() const
	{
		return dsp::ImageView::planar(kFormat, y.data(), kW, u.data(), kW / 2, v.data(), kW / 2, kW, kH);
	}
};

// Renders the discs (far first) and then the bars over the wall into I420 (chroma = mean of
// the 2x2 block). Only the box around the drawn items is shaded; the rest is the wall.
void render(const std::vector<Disc> &discsIn, const std::vector<Bar> &bars, const Planes &wallPlanes, Planes *out)
{
	*out = wallPlanes;
	std::vector<Disc> discs = discsIn;
	std::sort(discs.begin(), discs.end(), [](const Disc &a, const Disc &b) { return a.depth > b.depth; });
	int bx0 = kW, by0 = kH, bx1 = -1, by1 = -1;
	auto grow = [&](double u0, double v0, double u1, double v1) {
		bx0 = std::min(bx0, int(std::floor(u0)) - 2);
		by0 = std::min(by0, int(std::floor(v0)) - 2);
		bx1 = std::max(bx1, int(std::ceil(u1)) + 2);
		by1 = std::max(by1, int(std::ceil(v1)) + 2);
	};
	for (const Disc &d : discs)
		grow(d.u - d.r, d.v - d.r, d.u + d.r, d.v + d.r);
	for (const Bar &b : bars) {
		const double eu = std::abs(b.du) * b.hl + std::abs(b.dv) * b.hw;
		const double ev = std::abs(b.dv) * b.hl + std::abs(b.du) * b.hw;
		grow(b.u - eu, b.v - ev, b.u + eu, b.v + ev);
	}
	bx0 = std::max(0, bx0) & ~1;
	by0 = std::max(0, by0) & ~1;
	bx1 = std::min(kW - 1, bx1 | 1);
	by1 = std::min(kH - 1, by1 | 1);
	for (int cy = by0 / kChromaRows; cy <= by1 / kChromaRows; ++cy)
		for (int cx = bx0 / 2; cx <= bx1 / 2; ++cx) {
			double su = 0, sv = 0;
			for (int k = 0; k < 2 * kChromaRows; ++k) {
				const int x = 2 * cx + (k & 1), y = kChromaRows * cy + (k >> 1);
				Rgb c = wall(x, y);
				auto blend = [&](const Rgb &o, double a) {
					c = {a * o.r + (1 - a) * c.r, a * o.g + (1 - a) * c.g, a * o.b + (1 - a) * c.b};
				};
				for (const Disc &d : discs) {
					const double a = discCov(d, x, y);
					if (a > 0)
						blend(kMarkerRgb[d.colour], a);
				}
				for (const Bar &b : bars) {
					const double a = barCov(b, x, y);
					if (a > 0)
						blend(kBarRgb, a);
				}
				double yy, uu, vv;
				rgbToYuv(c, &yy, &uu, &vv);
				out->y[size_t(y) * kW + size_t(x)] = q8(yy);
				su += uu;
				sv += vv;
			}
			out->u[size_t(cy) * (kW / 2) + size_t(cx)] = q8(su / (2 * kChromaRows));
			out->v[size_t(cy) * (kW / 2) + size_t(cx)] = q8(sv / (2 * kChromaRows));
		}
}

// ---- the rig: cameras, detectors, tracker ----

struct Occlusion {
	std::vector<Bar> bars[2];
	std::vector<Disc> patches[2];  // marker-coloured backdrop patches, drawn behind the markers
};

struct Step {
	dsp::PoseFrame pf;
	dsp::DetectResult det[2];
	Disc disc[2][6];  // true projections
};

struct Rig {
	SimCam cam[2];
	dsp::CameraQ q[2];
	fw::TakeConfig take;
	dsp::ClassTableQ table;
	dsp::DetectConfig dcfg;
	std::vector<uint8_t> mem[2];
	dsp::Detector det[2];
	std::vector<uint8_t> trackerMem;
	dsp::Tracker tracker;
	Planes wallPlanes, frame;
	uint64_t tUs = 0;
	bool ok = false;

	Rig()
	{
		// Cameras 1.5 m in front of the actor, ~0.8 m apart, toed in, mild barrel.
		cam[0] = makeCam("left", {-400, 700, 1500}, {0, 300, 0}, 550, -0.02);
		cam[1] = makeCam("right", {420, 690, 1480}, {0, 300, 0}, 560, -0.03);
		std::string err;
		for (int i = 0; i < 2; ++i)
			if (!fw::makeCameraQ(cam[i].cal, &q[i], &err)) {
				ADD_FAILURE() << err;
				return;
			}
		// HSV boxes around the marker colours (blue ~204 deg, pink ~324, yellow ~52; sat 65-84 %).
		const fw::HsvRange boxes[3] = {{190, 220, 35, 100, 35, 100}, {310, 340, 35, 100, 35, 100},
					       {40, 65, 45, 100, 35, 100}};
		for (int i = 0; i < 3; ++i) {
			take.marker[i].hsv = boxes[i];
			take.marker[i].radiusMm = kRadius[i];
		}
		take.oneEuro = false;  // accuracy is judged on raw positions
		if (!fw::makeDetectConfig(take, kW, kH, kFormat, &table, &dcfg, &err)) {
			ADD_FAILURE() << err;
			return;
		}
		for (int i = 0; i < 2; ++i) {
			mem[i].resize(dsp::detectorBytes(dcfg));
			if (!det[i].init(dcfg, mem[i].data(), mem[i].size()).ok()) {
				ADD_FAILURE() << "detector init";
				return;
			}
		}
		render({}, {}, wallPlanes, &wallPlanes);  // the empty wall
		for (int i = 0; i < 2; ++i) {
			for (int k = 0; k < 2; ++k)
				if (!det[i].background().accumulate(wallPlanes.view()).ok()) {
					ADD_FAILURE() << "background";
					return;
				}
			if (!det[i].background().finish().ok()) {
				ADD_FAILURE() << "background finish";
				return;
			}
		}
		dsp::TrackerConfig tcfg = fw::makeTrackerConfig(take);
		tcfg.cameras[0] = q[0];
		tcfg.cameras[1] = q[1];
		trackerMem.resize(dsp::trackerBytes(tcfg));
		ok = tracker.init(tcfg, trackerMem.data(), trackerMem.size()).ok();
	}

	void discsOf(int view, const Pose &p, Disc out[6]) const
	{
		for (int m = 0; m < 6; ++m) {
			Disc &d = out[m];
			d = Disc{0, 0, 0, 0, dsp::colourOf(m)};
			if (!project(cam[view], p.m[m], &d.u, &d.v))
				continue;
			d.r = apparentRadius(cam[view], p.m[m], kRadius[dsp::colourOf(m)]);
			d.depth = norm(p.m[m] - cam[view].C);
		}
	}

	Step step(const Pose &p, const Occlusion &occ = {})
	{
		Step s;
		for (int v = 0; v < 2; ++v) {
			discsOf(v, p, s.disc[v]);
			std::vector<Disc> discs(s.disc[v], s.disc[v] + 6);
			discs.insert(discs.end(), occ.patches[v].begin(), occ.patches[v].end());
			render(discs, occ.bars[v], wallPlanes, &frame);
			const dsp::Status st = det[v].detect(frame.view(), &s.det[v]);
			EXPECT_EQ(st, dsp::kStatusOk);
		}
		tUs += kFrameUs;
		EXPECT_TRUE(tracker.update(s.det[0], s.det[1], tUs, &s.pf).clean());
		return s;
	}
};

// The smallest gap (px) between two markers' discs in either view: > 0 means no overlap.
double minGapPx(const Step &s)
{
	double g = 1e9;
	for (int v = 0; v < 2; ++v)
		for (int a = 0; a < 6; ++a)
			for (int b = a + 1; b < 6; ++b) {
				const Disc &p = s.disc[v][a], &q = s.disc[v][b];
				g = std::min(g, std::hypot(p.u - q.u, p.v - q.v) - p.r - q.r);
			}
	return g;
}

double err(const Step &s, const Pose &p, int m) { return norm(fromQ(s.pf.markers[m].posMmQ16) - p.m[m]); }

// The blob of marker m's colour in view v nearest its true centre (distance to the blob's box,
// at most the disc radius: a sliver's box may lie beside the centre), else -1.
int blobOf(const Step &s, int v, int m)
{
	const dsp::ClassBlobs &cb = s.det[v].cls[dsp::colourOf(m)];
	const Disc &d = s.disc[v][m];
	int best = -1;
	double bestD = d.r;
	for (int b = 0; b < cb.count; ++b) {
		const dsp::Blob &bl = cb.blob[b];
		const double du = std::max({bl.x0 - 0.5 - d.u, 0.0, d.u - bl.x1 - 0.5});
		const double dv = std::max({bl.y0 - 0.5 - d.v, 0.0, d.v - bl.y1 - 0.5});
		if (std::hypot(du, dv) <= bestD) {
			bestD = std::hypot(du, dv);
			best = b;
		}
	}
	return best;
}

// The tracker's rim cleanliness test (prepareView, with the default thresholds).
bool rimClean(const dsp::Blob &b)
{
	const dsp::RimCircle &r = b.rim;
	return r.rQ16 > 0 && r.rmsQ16 <= dsp::kTrackRimMaxRmsPxQ16 && r.inliers >= dsp::kRimMinPoints &&
	       3 * r.inliers >= r.points && dsp::rimOctantCount(r.octants) >= dsp::kTrackRimMinOctants;
}

// Triangulation of marker m from its two blobs through their centroids (rim = false) or rim
// centres (rim = true): the error it would have, mm; -1 when a blob is missing.
double pairError(const Rig &rig, const Step &s, const Pose &p, int m, bool rim)
{
	dsp::RayQ ray[2];
	for (int v = 0; v < 2; ++v) {
		const int b = blobOf(s, v, m);
		if (b < 0)
			return -1;
		const dsp::Blob &bl = s.det[v].cls[dsp::colourOf(m)].blob[b];
		if (rim && bl.rim.rQ16 == 0)
			return -1;
		ray[v] = rim ? dsp::pixelRay(rig.q[v], bl.rim.cxQ16, bl.rim.cyQ16) : dsp::pixelRay(rig.q[v], bl.cxQ16, bl.cyQ16);
	}
	const dsp::TriangulationQ t = dsp::triangulate(ray[0], ray[1]);
	if (!t.valid)
		return -1;
	return norm(fromQ(t.pointMmQ16) - p.m[m]);
}

// A bar of half-width r + 4 px along direction angle phi (image radians) whose edge runs at
// signed distance `edge` px from the disc centre along the bar's normal n = (-sin, cos):
// it covers {q : n . (q - c) <= edge} near the disc.
Bar barOver(const Disc &d, double phi, double edge, double halfLen)
{
	const double du = std::cos(phi), dv = std::sin(phi);
	const double nu = -dv, nv = du;
	const double hw = d.r + 4;
	return {d.u + nu * (edge - hw), d.v + nv * (edge - hw), du, dv, halfLen, hw};
}

// Edge distance (in radii) that leaves a segment of area fraction f of the disc uncovered.
double segmentEdge(double f)
{
	double lo = 0, hi = M_PI / 2;  // half angle theta: f = (theta - sin theta cos theta) / pi
	for (int i = 0; i < 60; ++i) {
		const double th = (lo + hi) / 2;
		((th - std::sin(th) * std::cos(th)) / M_PI < f ? lo : hi) = th;
	}
	return std::cos((lo + hi) / 2);
}

const char *statusName(TrackStatus s)
{
	switch (s) {
	case TrackStatus::kMissing: return "missing";
	case TrackStatus::kPredicted: return "predicted";
	case TrackStatus::kSingleView: return "single";
	case TrackStatus::kMeasured: return "measured";
	}
	return "?";
}

// Clean frames until the tracks, bones and area scales are established.
constexpr int kWarmup = 24;
constexpr double kCleanMm = 6.0;  // unoccluded balls of ~7 px radius in I420

// The actor at frame f with the hands where baseHands puts them.
Pose basePose(int f)
{
	const double t = f * kFrameUs * 1e-6;
	V3 l, r;
	baseHands(t, &l, &r);
	return actor(t, l, r);
}

void warmUp(Rig &rig, int frames = kWarmup)
{
	double worst = 0;
	for (int f = 0; f < frames; ++f) {
		const Pose p = basePose(f);
		const Step s = rig.step(p);
		ASSERT_GT(minGapPx(s), 3.0) << "warm-up frame " << f << ": markers overlap in a view";
		if (f >= 4)
			for (int m = 0; m < 6; ++m) {
				ASSERT_EQ(s.pf.markers[m].status, TrackStatus::kMeasured) << "warm-up frame " << f << " marker " << m;
				ASSERT_LT(err(s, p, m), kCleanMm) << "warm-up frame " << f << " marker " << m;
				worst = std::max(worst, err(s, p, m));
			}
	}
	mocapi::test::report("warm-up: %d clean frames, worst marker error from frame 4 on %.2f mm\n", frames, worst);
	ASSERT_TRUE(rig.tracker.debug().bonesLearned);
}

// Every test starts from the warmed-up rig: all six markers measured, bones learned.
class TrackerPartial : public ::testing::Test {
protected:
	void SetUp() override
	{
		ASSERT_TRUE(rig.ok);
		warmUp(rig);
	}
	Rig rig;
};

// (a) Rims: a ball half hidden by a bar in one view is located by its rim centre.
TEST_F(TrackerPartial, HalfHiddenBallLocatedByRim)
{
	struct Phase {
		int marker, view;
		double phi;  // bar direction
		const char *name;
	};
	const Phase phases[2] = {{0, 0, M_PI / 2, "l_shoulder, view 0, vertical bar"},
				 {4, 1, M_PI / 4, "r_elbow, view 1, diagonal bar"}};
	int f = kWarmup;
	for (const Phase &ph : phases) {
		double sumTr = 0, sumCen = 0, maxTr = 0, minCen = 1e9;
		int n = 0;
		for (int k = 0; k < 10; ++k, ++f) {
			const Pose p = basePose(f);
			Disc d[6];
			rig.discsOf(ph.view, p, d);
			Occlusion occ;
			occ.bars[ph.view].push_back(barOver(d[ph.marker], ph.phi, 0.0, 3 * d[ph.marker].r));  // edge through the centre
			const Step s = rig.step(p, occ);
			const int b = blobOf(s, ph.view, ph.marker);
			ASSERT_GE(b, 0) << ph.name << " frame " << f;
			const dsp::Blob &bl = s.det[ph.view].cls[ph.marker % 3].blob[b];
			const double ar = bl.area / (M_PI * d[ph.marker].r * d[ph.marker].r);
			const double eTr = err(s, p, ph.marker);
			const double eCen = pairError(rig, s, p, ph.marker, false);
			const double eRim = pairError(rig, s, p, ph.marker, true);
			mocapi::test::report("[a] %s frame %d: area %.2f of the disc, status %s, tracker %.2f mm, centroids %.2f mm, "
				    "rims %.2f mm\n",
				    ph.name, f, ar, statusName(s.pf.markers[ph.marker].status), eTr, eCen, eRim);
			EXPECT_LT(ar, 0.6) << "the bar should hide about half of the ball";
			EXPECT_EQ(s.pf.markers[ph.marker].status, TrackStatus::kMeasured) << ph.name << " frame " << f;
			EXPECT_TRUE(rig.tracker.debug().partial[ph.marker]) << "located by the rim of a partial blob, frame " << f;
			EXPECT_LT(eTr, 6.0) << ph.name << " frame " << f;
			EXPECT_TRUE(dsp::seenThisFrame(s.pf.markers[ph.marker])) << "reported ok, frame " << f;
			EXPECT_LE(eTr, s.pf.markers[ph.marker].errMmQ16 / kQ16) << "M_err covers the error, frame " << f;
			for (int m = 0; m < 6; ++m)
				if (m != ph.marker) {
					EXPECT_EQ(s.pf.markers[m].status, TrackStatus::kMeasured) << "frame " << f << " marker " << m;
					EXPECT_LT(err(s, p, m), kCleanMm) << "frame " << f << " marker " << m;
				}
			sumTr += eTr;
			sumCen += eCen;
			maxTr = std::max(maxTr, eTr);
			minCen = std::min(minCen, eCen);
			++n;
		}
		mocapi::test::report("[a] %s: tracker mean %.2f max %.2f mm; centroid triangulation mean %.2f min %.2f mm\n", ph.name,
			    sumTr / n, maxTr, sumCen / n, minCen);
		// Without the rim the half blob's centroid, pulled ~0.42 r toward the visible half, errs
		// several times more.
		EXPECT_LT(sumTr / n, 5.0) << ph.name;
		EXPECT_GT(sumCen / n, 2.5 * sumTr / n) << ph.name;
		EXPECT_GT(minCen, 8.0) << ph.name;
	}
}

// (b) Fragments: an elbow hidden down to a sliver in one view, whole in the other.
TEST_F(TrackerPartial, ElbowSliverPlacedAlongTheOtherRay)
{
	constexpr int m = 1;  // l_elbow
	constexpr int view = 0;
	// Frames 0-11: slivers of 25-35 % (their own rims still fit: path (1) locates them);
	// frames 12-23: 10 % slivers, too small for a rim of their own: the fragment path.
	const double fractions[3] = {0.25, 0.30, 0.35};
	double sum = 0, worst = 0, sumFrag = 0, worstFrag = 0;
	int n = 0, rimless = 0, nFrag = 0, rimlessFrag = 0;
	for (int k = 0; k < 24; ++k) {
		const bool fragPhase = k >= 12;
		const int f = kWarmup + k;
		const Pose p = basePose(f);
		Disc d[6];
		rig.discsOf(view, p, d);
		// A forearm across the ball, leaving the segment on its upper outer side.
		const double frac = fragPhase ? 0.10 : fractions[k % 3];
		Occlusion occ;
		occ.bars[view].push_back(barOver(d[m], M_PI / 2 + 0.4, d[m].r * segmentEdge(frac), 4 * d[m].r));
		const Step s = rig.step(p, occ);
		const int b = blobOf(s, view, m);
		ASSERT_GE(b, 0) << "the sliver is detected, frame " << f;
		const dsp::Blob &bl = s.det[view].cls[dsp::colourOf(m)].blob[b];
		const double ar = bl.area / (M_PI * d[m].r * d[m].r);
		// Would the tracker locate the sliver by its own rim? (clean, radius within 25 % of the disc's)
		const bool ownRim = rimClean(bl) && std::abs(bl.rim.rQ16 / kQ16 - d[m].r) <= 0.25 * d[m].r;
		const double e = err(s, p, m);
		mocapi::test::report("[b] frame %d: sliver %.0f %% of the disc (segmented area %.2f), own rim %s (r %.2f of %.2f), "
			    "outline %d pts, status %s, error %.2f mm, centroids %.2f mm\n",
			    f, 100 * frac, ar, ownRim ? "usable" : "unusable", bl.rim.rQ16 / kQ16, d[m].r, bl.outline.count,
			    statusName(s.pf.markers[m].status), e, pairError(rig, s, p, m, false));
		EXPECT_EQ(s.pf.markers[m].status, TrackStatus::kMeasured) << "frame " << f;
		EXPECT_LT(e, 10.0) << "frame " << f;
		EXPECT_LE(e, s.pf.markers[m].errMmQ16 / kQ16) << "M_err covers the error, frame " << f;
		for (int o = 0; o < 6; ++o)
			if (o != m) {
				EXPECT_EQ(s.pf.markers[o].status, TrackStatus::kMeasured) << "frame " << f << " marker " << o;
				EXPECT_LT(err(s, p, o), kCleanMm) << "frame " << f << " marker " << o;
			}
		if (fragPhase) {
			sumFrag += e;
			worstFrag = std::max(worstFrag, e);
			rimlessFrag += !ownRim;
			++nFrag;
		} else {
			sum += e;
			worst = std::max(worst, e);
			rimless += !ownRim;
			++n;
		}
	}
	mocapi::test::report("[b] l_elbow 25-35 %% sliver in view 0: mean %.2f max %.2f mm over %d frames (%d with no usable own rim)\n",
		    sum / n, worst, n, rimless);
	mocapi::test::report("[b] l_elbow 10 %% sliver in view 0: mean %.2f max %.2f mm over %d frames (%d with no usable own rim)\n",
		    sumFrag / nFrag, worstFrag, nFrag, rimlessFrag);
	// The 10 % slivers have no rim of their own: they were placed along the other view's rim ray.
	EXPECT_EQ(rimlessFrag, nFrag);
	EXPECT_LT(sumFrag / nFrag, 5.0);
}

// (c) Merged blobs: the two gloves touching in both views while they move. What it holds the
// tracker to: split observations steer the track's velocity (they are not marked like
// fragments, which would freeze it); the first split pass takes points within a 4 px band of
// the prediction (the joined hands put it 4.3 px off when they change course); and a lost
// glove comes back while the blob stays merged, because one remaining prediction splits a blob
// far too large for one ball.
TEST_F(TrackerPartial, TouchingHandsSplitAndKeptApart)
{
	auto touching = [](double t, V3 *l, V3 *r) {
		const double w = 2 * M_PI * 0.5;
		const V3 mid = {40 * std::sin(w * t), 190 + 20 * std::sin(0.6 * w * t), 270 + 15 * std::cos(w * t)};
		*l = mid + V3{34, 0, 0};  // 68 mm apart: 35 mm gloves pressed together
		*r = mid - V3{34, 0, 0};
	};
	constexpr int kApproach = 24, kTouch = 12, kApart = 10;
	int mergedBoth = 0, predicted[2] = {0, 0}, swaps = 0;
	double sum = 0, worst = 0;
	int n = 0;
	for (int k = 0; k < kApproach + kTouch + kApart; ++k) {
		const int f = kWarmup + k;
		const double t = f * kFrameUs * 1e-6;
		V3 bl, br, tl, tr;
		baseHands(t, &bl, &br);
		touching(t, &tl, &tr);
		// Smooth approach and parting (the hands slow down to meet, as people do).
		auto ease = [](double x) { return x * x * (3 - 2 * x); };
		double w = 1;
		if (k < kApproach) {
			w = ease((k + 1.0) / kApproach);
		} else if (k >= kApproach + kTouch) {
			w = 1 - ease((k - kApproach - kTouch + 1.0) / kApart);
		}
		const Pose p = actor(t, lerp(bl, tl, w), lerp(br, tr, w));
		const Step s = rig.step(p);
		bool merged = true;
		for (int v = 0; v < 2; ++v) {
			const int a = blobOf(s, v, 2), b = blobOf(s, v, 5);
			merged &= a >= 0 && a == b;
		}
		const bool inTouch = k >= kApproach && k < kApproach + kTouch;
		mergedBoth += inTouch && merged;
		mocapi::test::report("[c] frame %d: hands %.0f mm apart, %s; l_hand %s %.2f mm, r_hand %s %.2f mm\n", f,
			    norm(p.m[2] - p.m[5]), merged ? "one blob in both views" : "not merged in both",
			    statusName(s.pf.markers[2].status), err(s, p, 2), statusName(s.pf.markers[5].status),
			    err(s, p, 5));
		if (getenv("PARTIAL_DEBUG")) {
			const dsp::TrackerDebug &dbg = rig.tracker.debug();
			for (int v = 0; v < 2; ++v) {
				const dsp::ClassBlobs &cb = s.det[v].cls[2];
				std::printf("    view %d: %d yellow blobs;", v, cb.count);
				for (int b = 0; b < cb.count; ++b)
					std::printf(" [area %u box %d,%d-%d,%d outline %d rim r %.1f]", cb.blob[b].area, cb.blob[b].x0,
						    cb.blob[b].y0, cb.blob[b].x1, cb.blob[b].y1, cb.blob[b].outline.count,
						    cb.blob[b].rim.rQ16 / kQ16);
				if (cb.count == 1) {
					// ballInMerged replayed with the true centres for predictions.
					const dsp::Blob &mb = cb.blob[0];
					const double rsc = std::sqrt(rig.tracker.areaScaleQ16(2) / kQ16);
					for (int arm = 0; arm < 2; ++arm) {
						const Disc &me = s.disc[v][dsp::markerOf(arm, 2)], &ot = s.disc[v][dsp::markerOf(1 - arm, 2)];
						double cu = me.u, cv = me.v;
						int cnt = 0, quad = 0;
						for (int it = 0; it < 4; ++it) {
							double su = 0, sv = 0;
							cnt = 0;
							quad = 0;
							for (int i = 0; i < mb.outline.count; ++i) {
								const double px = mb.x0 + mb.outline.xHalf[i] / 2.0, py = mb.y0 + mb.outline.yHalf[i] / 2.0;
								const double d = std::hypot(px - cu, py - cv), dO = std::hypot(px - ot.u, py - ot.v);
								if (std::abs(d - me.r * rsc) > 2 || std::abs(d - me.r * rsc) > std::abs(dO - ot.r * rsc))
									continue;
								su += px - (px - cu) * me.r * rsc / d;
								sv += py - (py - cv) * me.r * rsc / d;
								quad |= 1 << ((px - cu >= 0 ? 0 : 2) + (py - cv >= 0 ? 0 : 1));
								++cnt;
							}
							if (cnt == 0)
								break;
							cu = su / cnt;
							cv = sv / cnt;
						}
						std::printf(" {arm %d: %d pts quad %x centre off %.2f px}", arm, cnt, quad, std::hypot(cu - me.u, cv - me.v));
					}
				}
				std::printf(" used by l %d r %d; discs l (%.1f %.1f r %.1f) r (%.1f %.1f r %.1f)\n", dbg.blob[v][2], dbg.blob[v][5],
					    s.disc[v][2].u, s.disc[v][2].v, s.disc[v][2].r, s.disc[v][5].u, s.disc[v][5].v, s.disc[v][5].r);
			}
		}
		for (int arm = 0; arm < 2; ++arm) {
			const int m = dsp::markerOf(arm, 2), twin = dsp::markerOf(1 - arm, 2);
			const TrackStatus st = s.pf.markers[m].status;
			const V3 pos = fromQ(s.pf.markers[m].posMmQ16);
			EXPECT_TRUE(st == TrackStatus::kMeasured || st == TrackStatus::kPredicted)
				<< "frame " << f << " marker " << m << " " << statusName(st);
			predicted[arm] += st == TrackStatus::kPredicted;
			if (st != TrackStatus::kMeasured)
				continue;  // a prediction claims no identity of its own
			const bool swapped = norm(pos - p.m[twin]) < norm(pos - p.m[m]);
			swaps += swapped;
			EXPECT_FALSE(swapped) << "frame " << f << " marker " << m;
			EXPECT_LT(err(s, p, m), 10.0) << "frame " << f << " marker " << m;
			sum += err(s, p, m);
			worst = std::max(worst, err(s, p, m));
			++n;
		}
		for (int m : {0, 1, 3, 4}) {
			EXPECT_EQ(s.pf.markers[m].status, TrackStatus::kMeasured) << "frame " << f << " marker " << m;
			EXPECT_LT(err(s, p, m), kCleanMm) << "frame " << f << " marker " << m;
		}
	}
	mocapi::test::report("[c] touching: %d of %d frames one blob in both views; hands measured mean %.2f max %.2f mm "
		    "(n=%d), predicted frames l %d r %d, swaps %d\n",
		    mergedBoth, kTouch, sum / std::max(n, 1), worst, n, predicted[0], predicted[1], swaps);
	EXPECT_EQ(mergedBoth, kTouch) << "the scene must really merge the gloves";
	EXPECT_LE(predicted[0], 2);
	EXPECT_LE(predicted[1], 2);
}

// (d) No ghost: a sliver with no good view of the same ball elsewhere.
TEST_F(TrackerPartial, SliverWithoutGoodViewMakesNoGhost)
{
	constexpr int m = 1;  // l_elbow
	const double edge30 = segmentEdge(0.30);
	int measured = 0;
	for (int k = 0; k < 16; ++k) {
		const int f = kWarmup + k;
		const Pose p = basePose(f);
		Occlusion occ;
		for (int v = 0; v < 2; ++v) {
			Disc d[6];
			rig.discsOf(v, p, d);
			// Frames 0-7: hidden whole in view 0, a 30 % sliver in view 1; frames 8-15: slivers in both.
			const double edge = (v == 0 && k < 8) ? d[m].r + 3 : d[m].r * edge30;
			occ.bars[v].push_back(barOver(d[m], M_PI / 2 + 0.4, edge, 4 * d[m].r));
		}
		const Step s = rig.step(p, occ);
		const TrackStatus st = s.pf.markers[m].status;
		mocapi::test::report("[d] frame %d (%s): l_elbow %s, %.2f mm from the truth\n", f,
			    k < 8 ? "hidden in view 0, sliver in view 1" : "slivers in both views", statusName(st),
			    st == TrackStatus::kMissing ? 0.0 : err(s, p, m));
		measured += st == TrackStatus::kMeasured;
		for (int o = 0; o < 6; ++o) {
			const TrackStatus so = s.pf.markers[o].status;
			if (so == TrackStatus::kMeasured || so == TrackStatus::kSingleView) {
				EXPECT_LT(err(s, p, o), 30.0) << "a ghost: frame " << f << " marker " << o << " " << statusName(so);
			}
			if (o != m) {
				EXPECT_EQ(so, TrackStatus::kMeasured) << "frame " << f << " marker " << o;
				EXPECT_LT(err(s, p, o), kCleanMm) << "frame " << f << " marker " << o;
			}
		}
	}
	mocapi::test::report("[d] l_elbow measured in %d of 16 frames, never farther than 30 mm\n", measured);
}

// (e) Confidence: a whole ball merged in one view with a marker-coloured backdrop patch
// behind it (a blob too large for the ball, whose rim and centroid no longer agree on the
// ball's centre). Whatever locates it, the marker must not be reported ok = 1 far from the
// truth, and every reported marker's M_err must cover its error.
TEST_F(TrackerPartial, PatchMergedWithWholeBallIsNotReportedAtIt)
{
	constexpr int m = 4;  // r_elbow
	constexpr int view = 1;
	double cleanErr = 0;
	int doubted = 0;
	for (int k = 0; k < 16; ++k) {
		const int f = kWarmup + k;
		const Pose p = basePose(f);
		Disc d[6];
		rig.discsOf(view, p, d);
		Occlusion occ;
		// Frames 0-3 clean; then a patch 1.3 times the ball's radius, overlapping it by a third
		// of its radius, far behind it (drawn first, the ball stays whole in front).
		if (k >= 4)
			occ.patches[view].push_back(Disc{d[m].u + 1.97 * d[m].r, d[m].v - 0.5 * d[m].r, 1.3 * d[m].r,
							  d[m].depth + 1500, dsp::colourOf(m)});
		const Step s = rig.step(p, occ);
		const dsp::MarkerEstimate &me = s.pf.markers[m];
		const double e = me.status == TrackStatus::kMissing ? 0.0 : err(s, p, m);
		const double mErr = me.errMmQ16 / double(kQ16);
		mocapi::test::report("[e] frame %d%s: r_elbow %s, ok %d, error %.2f mm, M_err %.2f mm\n", f,
			    k >= 4 ? " (patch merged in view 1)" : "", statusName(me.status), int(dsp::seenThisFrame(me)),
			    e, mErr);
		if (k < 4)
			cleanErr = std::max(cleanErr, mErr);
		else
			doubted += mErr > 2 * cleanErr;
		for (int o = 0; o < 6; ++o) {
			const dsp::MarkerEstimate &mo = s.pf.markers[o];
			if (!dsp::seenThisFrame(mo))
				continue;
			const double eo = err(s, p, o);
			EXPECT_LT(eo, 50.0) << "confidently wrong: frame " << f << " marker " << o;
			EXPECT_LE(eo, mo.errMmQ16 / double(kQ16)) << "M_err covers the error: frame " << f << " marker " << o;
		}
	}
	// The merged blob's centroid and rim disagree: the estimate says so.
	EXPECT_GT(doubted, 0) << "M_err never rose above twice its clean value";
}

} // namespace
