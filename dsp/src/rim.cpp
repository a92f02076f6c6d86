#include "dsp/rim.hpp"

#include "dsp/fixed.hpp"

namespace mocapi::dsp {

namespace {

constexpr int kCentreFrac = 12;  // centre and distances in q12 half pixels

// Leftmost (first = true) or rightmost set pixel of row y within [x0, x1], or -1.
int32_t rowExtreme(const BitPlane &plane, int32_t y, int32_t x0, int32_t x1, bool first)
{
	const uint64_t *row = plane.row(y);
	const int32_t w0 = x0 >> 6, w1 = x1 >> 6;
	const uint64_t loMask = ~uint64_t{0} << (x0 & 63);
	const uint64_t hiMask = ~uint64_t{0} >> (63 - (x1 & 63));
	const int32_t step = first ? 1 : -1;
	for (int32_t w = first ? w0 : w1; w >= w0 && w <= w1; w += step) {
		uint64_t bits = row[w];
		if (w == w0)
			bits &= loMask;
		if (w == w1)
			bits &= hiMask;
		if (bits)
			return (w << 6) + (first ? __builtin_ctzll(bits) : 63 - __builtin_clzll(bits));
	}
	return -1;
}

// num / den in q12, den > 0, |num| < 2^62. den is first reduced below 2^48 (with num) so
// the remainder times 2^12 fits.
int64_t divQ12(int64_t num, int64_t den)
{
	const int s = bitLength(uint64_t(den)) > 48 ? bitLength(uint64_t(den)) - 48 : 0;  // least s: den >> s < 2^48
	if (s) {
		num = roundShift(num, s);
		den = roundShift(den, s);
	}
	const int64_t q = num / den;
	const int64_t rem = num - q * den;
	return q * (int64_t{1} << kCentreFrac) + roundDiv(rem * (int64_t{1} << kCentreFrac), den);
}

struct Fit {
	int64_t cx = 0, cy = 0;  // q12 half pixels, relative to the origin
	int64_t r = 0;           // q12 half pixels
	bool ok = false;
};

// Kasa fit over the points with mask bit set. Coordinates relative to (ox, oy).
Fit kasa(const RimPoint *p, int n, const uint64_t *mask, int32_t ox, int32_t oy)
{
	int64_t cnt = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sz = 0, sxz = 0, syz = 0;
	for (int i = 0; i < n; ++i) {
		if (!((mask[i >> 6] >> (i & 63)) & 1))
			continue;
		const int64_t x = p[i].xHalf - ox, y = p[i].yHalf - oy;
		const int64_t z = x * x + y * y;
		++cnt;
		sx += x;
		sy += y;
		sxx += x * x;
		sxy += x * y;
		syy += y * y;
		sz += z;
		sxz += x * z;
		syz += y * z;
	}
	Fit f;
	if (cnt < kRimMinPoints)
		return f;
	const int64_t cxx = sxx - roundDiv(sx * sx, cnt);
	const int64_t cxy = sxy - roundDiv(sx * sy, cnt);
	const int64_t cyy = syy - roundDiv(sy * sy, cnt);
	const int64_t cxz = sxz - roundDiv(sx * sz, cnt);
	const int64_t cyz = syz - roundDiv(sy * sz, cnt);
	const int64_t det = cxx * cyy - cxy * cxy;
	if (det <= 0)
		return f;
	// a = -(cxz cyy - cyz cxy) / det, b = -(cyz cxx - cxz cxy) / det; centre = (-a/2, -b/2).
	f.cx = divQ12(cxz * cyy - cyz * cxy, 2 * det);
	f.cy = divQ12(cyz * cxx - cxz * cxy, 2 * det);
	// A centre far outside the points' box is a degenerate (nearly straight) outline.
	constexpr int64_t lim = int64_t{4 * kRimMaxSpanPx} << kCentreFrac;
	if (f.cx > lim || f.cx < -lim || f.cy > lim || f.cy < -lim)
		return f;
	f.ok = true;
	return f;
}

// Distance of point i from the centre, q12 half pixels. Differences below 2^23, squares 2^46.
int64_t distQ12(const RimPoint &p, int32_t ox, int32_t oy, const Fit &f)
{
	const int64_t dx = (int64_t{p.xHalf - ox} << kCentreFrac) - f.cx;
	const int64_t dy = (int64_t{p.yHalf - oy} << kCentreFrac) - f.cy;
	return isqrt64(static_cast<uint64_t>(dx * dx + dy * dy));
}

int octantOf(int64_t dx, int64_t dy)
{
	int o = 0;
	if (dy < 0 || (dy == 0 && dx < 0)) {  // rotate by pi
		dx = -dx;
		dy = -dy;
		o = 4;
	}
	if (dx <= 0) {  // rotate by -pi/2
		const int64_t t = dx;
		dx = dy;
		dy = -t;
		o += 2;
	}
	return o + (dy > dx ? 1 : 0);
}

} // namespace

// Scaling and overflow: see rim.hpp; the scan itself only indexes words inside the box.
int rimOutline(const BitPlane &plane, const RimBox &box, RimPoint *out, int maxPoints)
{
	if (box.x0 < 0 || box.y0 < 0 || box.x1 >= plane.width || box.y1 >= plane.height ||
	    box.x1 < box.x0 || box.y1 < box.y0 || box.x1 - box.x0 + 1 > kRimMaxSpanPx ||
	    box.y1 - box.y0 + 1 > kRimMaxSpanPx)
		return 0;
	int n = 0;
	auto add = [&](int32_t xh, int32_t yh, RimSide side) {
		if (n < maxPoints)
			out[n++] = RimPoint{xh, yh, side};
	};
	const int32_t lastX = plane.width - 1, lastY = plane.height - 1;
	for (int32_t y = box.y0; y <= box.y1; ++y) {
		const int32_t l = rowExtreme(plane, y, box.x0, box.x1, true);
		if (l < 0)
			continue;
		const int32_t r = rowExtreme(plane, y, box.x0, box.x1, false);
		if (l > 0)
			add(2 * l - 1, 2 * y, kRimLeft);
		if (r < lastX)
			add(2 * r + 1, 2 * y, kRimRight);
	}
	for (int32_t x = box.x0; x <= box.x1; ++x) {
		int32_t t = box.y0;
		while (t <= box.y1 && !plane.get(x, t))
			++t;
		if (t > box.y1)
			continue;
		int32_t b = box.y1;
		while (!plane.get(x, b))
			--b;
		if (t > 0)
			add(2 * x, 2 * t - 1, kRimTop);
		if (b < lastY)
			add(2 * x, 2 * b + 1, kRimBottom);
	}
	return n;
}

// Scaling and overflow: see rim.hpp (half-pixel coordinates relative to the points' box
// centre, |X|, |Y| <= 2^8 + 1 for accepted inputs; centre q12).
void fitRim(const RimPoint *pts, int n, RimCircle *out)
{
	*out = RimCircle{};
	out->points = static_cast<uint16_t>(n < 0 ? 0 : (n > 65535 ? 65535 : n));
	if (n < kRimMinPoints || n > kRimMaxPoints)
		return;
	int32_t minX = pts[0].xHalf, maxX = minX, minY = pts[0].yHalf, maxY = minY;
	for (int i = 1; i < n; ++i) {
		minX = pts[i].xHalf < minX ? pts[i].xHalf : minX;
		maxX = pts[i].xHalf > maxX ? pts[i].xHalf : maxX;
		minY = pts[i].yHalf < minY ? pts[i].yHalf : minY;
		maxY = pts[i].yHalf > maxY ? pts[i].yHalf : maxY;
	}
	if (maxX - minX > 2 * kRimMaxSpanPx + 2 || maxY - minY > 2 * kRimMaxSpanPx + 2)
		return;
	const int32_t ox = (minX + maxX) / 2, oy = (minY + maxY) / 2;

	constexpr int kWords = kRimMaxPoints / 64;
	uint64_t mask[kWords] = {};
	for (int i = 0; i < n; ++i)
		mask[i >> 6] |= uint64_t{1} << (i & 63);
	constexpr int64_t tol = int64_t{kRimInsideTolQ16} >> (16 - 1 - kCentreFrac);  // px q16 -> half px q12
	Fit f;
	int64_t r = 0;
	// Each point's distance to the current fit's centre, once per iteration (the root is
	// the costly part); the last iteration's also serve the residuals below.
	int64_t dist[kRimMaxPoints];
	for (int it = 0; it < kRimIterations; ++it) {
		f = kasa(pts, n, mask, ox, oy);
		if (!f.ok)
			return;
		int64_t sum = 0, cnt = 0;
		for (int i = 0; i < n; ++i) {
			dist[i] = distQ12(pts[i], ox, oy, f);
			if ((mask[i >> 6] >> (i & 63)) & 1) {
				sum += dist[i] * dist[i];
				++cnt;
			}
		}
		r = isqrt64(static_cast<uint64_t>(roundDiv(sum, cnt)));
		uint64_t next[kWords] = {};
		bool same = true;
		for (int i = 0; i < n; ++i) {
			const bool in = dist[i] >= r - tol;
			next[i >> 6] |= uint64_t{in} << (i & 63);
			same &= in == (((mask[i >> 6] >> (i & 63)) & 1) != 0);
		}
		if (same || it == kRimIterations - 1)
			break;
		for (int w = 0; w < kWords; ++w)
			mask[w] = next[w];
	}
	int64_t ss = 0, cnt = 0;
	uint8_t oct = 0;
	for (int i = 0; i < n; ++i) {
		if (!((mask[i >> 6] >> (i & 63)) & 1))
			continue;
		const int64_t d = dist[i] - r;
		ss += d * d;
		++cnt;
		const int64_t dx = (int64_t{pts[i].xHalf - ox} << kCentreFrac) - f.cx;
		const int64_t dy = (int64_t{pts[i].yHalf - oy} << kCentreFrac) - f.cy;
		oct = static_cast<uint8_t>(oct | (1u << octantOf(dx, dy)));
	}
	// q12 half pixels -> px q16: times 2^16 / (2 * 2^12) = 8.
	out->cxQ16 = static_cast<int32_t>(((int64_t{ox} << kCentreFrac) + f.cx) * 8);
	out->cyQ16 = static_cast<int32_t>(((int64_t{oy} << kCentreFrac) + f.cy) * 8);
	out->rQ16 = static_cast<int32_t>(r * 8);
	out->rmsQ16 = static_cast<int32_t>(isqrt64(static_cast<uint64_t>(roundDiv(ss, cnt))) * 8);
	out->inliers = static_cast<uint16_t>(cnt);
	out->octants = oct;
	if (out->rQ16 <= 0) {
		*out = RimCircle{};
		out->points = static_cast<uint16_t>(n);
	}
}

void keepOutline(const RimPoint *pts, int n, const RimBox &box, RimOutlineKept *out)
{
	*out = RimOutlineKept{};
	if (n <= 0)
		return;
	// Points i = k n / kept for k < kept: evenly spread over rows and columns alike.
	const int kept = n < kRimOutlineKept ? n : kRimOutlineKept;
	for (int k = 0; k < kept; ++k) {
		const RimPoint &p = pts[k * n / kept];
		out->xHalf[k] = static_cast<int16_t>(p.xHalf - 2 * box.x0);
		out->yHalf[k] = static_cast<int16_t>(p.yHalf - 2 * box.y0);
		out->flags[k] = p.side;
	}
	out->count = static_cast<uint8_t>(kept);
}

} // namespace mocapi::dsp
