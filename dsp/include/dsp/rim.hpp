#pragma once
// The rim of a ball: a circle fitted to the outline of its blob.
//
// Why: a marker ball partly hidden by a limb (an arm pointing at the camera leaves a
// crescent or a ring), or clipped by the image border, has a centroid pulled toward
// what is left of it, by up to half its radius. Every outline point the occluder does not
// reach still lies on the ball's circular rim, and every occluder edge lies inside that
// circle. So: fit a circle to the outline, drop the points well inside it, fit again.
//
// Outline (rimOutline): per row of the blob's bounding box the outer edges of its leftmost
// and rightmost set pixels, per column the top and bottom edges: up to 2 (w + h) points.
// Edges sit half a pixel outside the pixel centre (a set pixel x covers x - 1/2 .. x + 1/2),
// so points are in half pixels: X = 2x - 1 for a left edge, 2x + 1 for a right edge.
// Edges on the image border are not the rim (the ball goes on past it) and are skipped.
//
// Fit (fitRim): Kasa's algebraic circle fit (least squares of x^2 + y^2 + a x + b y + c
// over the points, solved with centred moments as a 2x2 system), then trimming: points
// more than kRimInsideTolQ16 inside the circle are dropped and the fit repeated, up to
// kRimIterations times or until the inlier set stops changing. The radius is the root of
// the inliers' mean squared distance to the centre (Kasa's radius).
//
// Memory: none (the caller passes the point buffer, sizeof(RimPoint) = 12 bytes a point;
// rimPointsMax(box) bounds the count, kRimMaxPoints always suffices).
//
// Scaling and overflow: fits run in half-pixel units relative to the bbox centre, for
// blobs whose bbox is at most kRimMaxSpanPx on each side (|X|, |Y| <= 2^8, X^2 + Y^2 <= 2^17)
// and at most 4 * kRimMaxSpanPx = 1024 points: second moments below 2^26, the 2x2
// determinant below 2^52, moments with z = X^2 + Y^2 below 2^35, Cramer numerators below
// 2^62. The centre is carried in q12 half pixels (squares of differences below 2^43).
#include <cstdint>

#include "dsp/bitplane.hpp"

namespace mocapi::dsp {

inline constexpr int kRimMaxSpanPx = 256;        // larger blobs are not fitted
inline constexpr int kRimMaxPoints = 4 * kRimMaxSpanPx;
inline constexpr int kRimMinPoints = 8;          // fewer: no fit
inline constexpr int kRimIterations = 6;         // fits (the first, then up to 5 trimmed)
inline constexpr int32_t kRimInsideTolQ16 = 49152;  // round(0.75 * 2^16) px: farther inside -> occluder edge

// Which way the outside of the blob lies from an outline point.
enum RimSide : uint8_t { kRimLeft = 0, kRimRight = 1, kRimTop = 2, kRimBottom = 3 };

struct RimPoint {
	int32_t xHalf = 0;  // edge position in half pixels: 2x -+ 1 (left/right edge), 2x (top/bottom)
	int32_t yHalf = 0;
	uint8_t side = kRimLeft;  // RimSide
};

// The fitted circle. rQ16 == 0 means no fit (too few points, blob too large, degenerate).
struct RimCircle {
	int32_t cxQ16 = 0;      // centre, px q15_16 (pixel centres at integers, as Blob)
	int32_t cyQ16 = 0;
	int32_t rQ16 = 0;       // radius to the outer pixel edges, px q15_16
	int32_t rmsQ16 = 0;     // rms radial residual of the inliers, px q15_16
	uint16_t points = 0;    // outline points offered (also when there is no fit)
	uint16_t inliers = 0;   // points kept by the last fit
	uint8_t octants = 0;    // bit k: an inlier lies in octant k around the centre (k = 0 at +x, then
	                        // toward +y: clockwise on screen, image y pointing down)
};

// A blob's bounding box, inclusive (as Blob's x0, y0, x1, y1).
struct RimBox {
	int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Upper bound on rimOutline's output: 2 * (w + h), w and h the box sides.
[[nodiscard]] constexpr int rimPointsMax(const RimBox &b)
{
	return 2 * ((b.x1 - b.x0 + 1) + (b.y1 - b.y0 + 1));
}

// Writes the outline points of the set pixels of `plane` inside `box` to out (room for
// maxPoints; stops when full) and returns how many; 0 when a side of the box exceeds
// kRimMaxSpanPx or the box is not inside the plane. Pixels of other components inside the
// box count as the blob's (the detector skips blobs whose boxes overlap).
[[nodiscard]] int rimOutline(const BitPlane &plane, const RimBox &box, RimPoint *out, int maxPoints);

// Fits the rim to n points (rimOutline's output); sets *out (rQ16 = 0 when there is no fit).
void fitRim(const RimPoint *pts, int n, RimCircle *out);

// A blob's outline kept for later use (the tracker locates small fragments of a ball with
// it): up to kRimOutlineKept of rimOutline's points, evenly strided, in half pixels relative
// to (2 x0, 2 y0) of the blob's box (so int16 holds them: boxes are <= kRimMaxSpanPx), with
// the side the outside lies on. The Detector also marks the points past which (3 px out)
// it sees the learned empty scene: those are the ball's true rim, not an occluder's edge.
inline constexpr int kRimOutlineKept = 32;
inline constexpr uint8_t kRimSideMask = 0x3;        // flags: bits 0-1 the RimSide
inline constexpr uint8_t kRimBeyondIsBackground = 0x4;  // flags: the scene past this edge is the empty background
struct RimOutlineKept {
	uint8_t count = 0;
	int16_t xHalf[kRimOutlineKept] = {};
	int16_t yHalf[kRimOutlineKept] = {};
	uint8_t flags[kRimOutlineKept] = {};
};
void keepOutline(const RimPoint *pts, int n, const RimBox &box, RimOutlineKept *out);

// Number of set bits of RimCircle::octants.
[[nodiscard]] constexpr int rimOctantCount(uint8_t octants)
{
	int n = 0;
	for (; octants; octants &= uint8_t(octants - 1))
		++n;
	return n;
}

} // namespace mocapi::dsp
