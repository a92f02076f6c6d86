#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <png.h>

namespace mocapi::synth {

Rgb linearFromSrgb8(int r, int g, int b)
{
	auto f = [](int c) { return std::pow(c / 255.0, 2.2); };
	return {f(r), f(g), f(b)};
}

namespace {

bool hitSphere(V3 c, double r, V3 o, V3 d, double *t)
{
	const V3 oc = o - c;
	const double b = dot(oc, d);
	const double cc = dot(oc, oc) - r * r;
	const double h = b * b - cc;
	if (h < 0)
		return false;
	const double s = std::sqrt(h);
	double tt = -b - s;
	if (tt <= 1e-6)
		tt = -b + s;
	if (tt <= 1e-6)
		return false;
	*t = tt;
	return true;
}

bool hitCapsule(V3 a, V3 b, double r, V3 o, V3 d, double *t)
{
	const V3 ba = b - a, oa = o - a;
	const double baba = dot(ba, ba), bard = dot(ba, d), baoa = dot(ba, oa);
	const double rdoa = dot(d, oa), oaoa = dot(oa, oa);
	const double A = baba - bard * bard;
	const double B = baba * rdoa - baoa * bard;
	const double C = baba * oaoa - baoa * baoa - r * r * baba;
	double h = B * B - A * C;
	if (h < 0)
		return false;
	if (A > 1e-12) {
		const double tt = (-B - std::sqrt(h)) / A;
		const double y = baoa + tt * bard;
		if (y > 0 && y < baba && tt > 1e-6) {
			*t = tt;
			return true;
		}
	}
	// End caps: the sphere at the end nearer the entry point, else the other one.
	double best = 1e300;
	double tt;
	if (hitSphere(a, r, o, d, &tt))
		best = std::min(best, tt);
	if (hitSphere(b, r, o, d, &tt))
		best = std::min(best, tt);
	if (best == 1e300)
		return false;
	*t = best;
	return true;
}

bool hitEllipsoid(V3 c, V3 s, V3 o, V3 d, double *t)
{
	const V3 oc{(o.x - c.x) / s.x, (o.y - c.y) / s.y, (o.z - c.z) / s.z};
	const V3 dd{d.x / s.x, d.y / s.y, d.z / s.z};
	const double a = dot(dd, dd), b = dot(oc, dd), cc = dot(oc, oc) - 1.0;
	const double h = b * b - a * cc;
	if (h < 0)
		return false;
	const double tt = (-b - std::sqrt(h)) / a;
	if (tt <= 1e-6)
		return false;
	*t = tt;
	return true;
}

// Ellipsoid with semi-axes s along the rows of rot (world -> local), centred at c.
bool hitOrientedEllipsoid(V3 c, V3 s, const M3 &rot, V3 o, V3 d, double *t)
{
	return hitEllipsoid({0, 0, 0}, s, rot * (o - c), rot * d, t);
}

V3 primNormal(const Prim &p, V3 x)
{
	switch (p.kind) {
	case PrimKind::kSphere:
		return normalize(x - p.a);
	case PrimKind::kCapsule: {
		const V3 ba = p.b - p.a;
		const double h = std::clamp(dot(x - p.a, ba) / dot(ba, ba), 0.0, 1.0);
		return normalize(x - (p.a + ba * h));
	}
	case PrimKind::kEllipsoid: {
		const V3 q = x - p.a;
		return normalize(V3{q.x / (p.semi.x * p.semi.x), q.y / (p.semi.y * p.semi.y),
				    q.z / (p.semi.z * p.semi.z)});
	}
	case PrimKind::kOrientedEllipsoid: {
		const V3 q = p.rot * (x - p.a);
		return normalize(transpose(p.rot) * V3{q.x / (p.semi.x * p.semi.x), q.y / (p.semi.y * p.semi.y),
						       q.z / (p.semi.z * p.semi.z)});
	}
	}
	return {0, 0, 1};
}

// Deterministic lattice value noise in [0, 1].
double hash2(int x, int y, int salt)
{
	uint32_t h = static_cast<uint32_t>(x) * 374761393u + static_cast<uint32_t>(y) * 668265263u +
		     static_cast<uint32_t>(salt) * 2246822519u;
	h = (h ^ (h >> 13)) * 1274126177u;
	h ^= h >> 16;
	return (h & 0xffffff) / double(0xffffff);
}

double valueNoise(double x, double y, int salt)
{
	const double fx = std::floor(x), fy = std::floor(y);
	const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
	double u = x - fx, v = y - fy;
	u = u * u * (3 - 2 * u);
	v = v * v * (3 - 2 * v);
	const double a = hash2(ix, iy, salt), b = hash2(ix + 1, iy, salt);
	const double c = hash2(ix, iy + 1, salt), d = hash2(ix + 1, iy + 1, salt);
	return (a + (b - a) * u) * (1 - v) + (c + (d - c) * u) * v;
}

double fbm(double x, double y, int salt)
{
	double s = 0, amp = 0.5;
	for (int o = 0; o < 4; ++o) {
		s += amp * valueNoise(x, y, salt + o);
		x *= 2.03;
		y *= 2.03;
		amp *= 0.5;
	}
	return s / 0.9375;
}

Rgb scale(Rgb c, double k) { return {c.r * k, c.g * k, c.b * k}; }

// Desk: a box behind the actor's left side.
constexpr double kDeskX0 = 380, kDeskX1 = 1300, kDeskY0 = -820, kDeskY1 = -120, kDeskZ0 = -900, kDeskZ1 = -380;

bool hitBox(V3 o, V3 d, double *t, V3 *n)
{
	const double lo[3] = {kDeskX0, kDeskY0, kDeskZ0}, hi[3] = {kDeskX1, kDeskY1, kDeskZ1};
	const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
	double tmin = -1e300, tmax = 1e300;
	int axis = -1;
	double sign = 0;
	for (int i = 0; i < 3; ++i) {
		if (std::fabs(dd[i]) < 1e-12) {
			if (oo[i] < lo[i] || oo[i] > hi[i])
				return false;
			continue;
		}
		double t0 = (lo[i] - oo[i]) / dd[i], t1 = (hi[i] - oo[i]) / dd[i];
		double s = -1;
		if (t0 > t1) {
			std::swap(t0, t1);
			s = 1;
		}
		if (t0 > tmin) {
			tmin = t0;
			axis = i;
			sign = s;
		}
		tmax = std::min(tmax, t1);
	}
	if (tmin > tmax || tmin <= 1e-6 || axis < 0)
		return false;
	*t = tmin;
	*n = V3{axis == 0 ? sign : 0, axis == 1 ? sign : 0, axis == 2 ? sign : 0};
	return true;
}

} // namespace

void primBounds(const Prim &p, V3 *lo, V3 *hi)
{
	switch (p.kind) {
	case PrimKind::kSphere:
		*lo = p.a - V3{p.radius, p.radius, p.radius};
		*hi = p.a + V3{p.radius, p.radius, p.radius};
		return;
	case PrimKind::kCapsule:
		*lo = V3{std::min(p.a.x, p.b.x), std::min(p.a.y, p.b.y), std::min(p.a.z, p.b.z)} -
		      V3{p.radius, p.radius, p.radius};
		*hi = V3{std::max(p.a.x, p.b.x), std::max(p.a.y, p.b.y), std::max(p.a.z, p.b.z)} +
		      V3{p.radius, p.radius, p.radius};
		return;
	case PrimKind::kEllipsoid:
		*lo = p.a - p.semi;
		*hi = p.a + p.semi;
		return;
	case PrimKind::kOrientedEllipsoid: {
		const double r = std::max({p.semi.x, p.semi.y, p.semi.z});
		*lo = p.a - V3{r, r, r};
		*hi = p.a + V3{r, r, r};
		return;
	}
	}
}

bool intersect(const std::vector<Prim> &prims, const int *list, int count, V3 o, V3 d, Hit *hit)
{
	double best = 1e300;
	int bi = -1;
	for (int k = 0; k < count; ++k) {
		const Prim &p = prims[static_cast<size_t>(list[k])];
		double t = 0;
		bool ok = false;
		switch (p.kind) {
		case PrimKind::kSphere:
			ok = hitSphere(p.a, p.radius, o, d, &t);
			break;
		case PrimKind::kCapsule:
			ok = hitCapsule(p.a, p.b, p.radius, o, d, &t);
			break;
		case PrimKind::kEllipsoid:
			ok = hitEllipsoid(p.a, p.semi, o, d, &t);
			break;
		case PrimKind::kOrientedEllipsoid:
			ok = hitOrientedEllipsoid(p.a, p.semi, p.rot, o, d, &t);
			break;
		}
		if (ok && t < best) {
			best = t;
			bi = list[k];
		}
	}
	if (bi < 0)
		return false;
	hit->t = best;
	hit->prim = bi;
	hit->n = primNormal(prims[static_cast<size_t>(bi)], o + d * best);
	return true;
}

void Actor::markers(const ArmsPose &pose, V3 out[kMarkers]) const
{
	for (int s = 0; s < 2; ++s) {
		const ArmDirs &a = s == 0 ? pose.left : pose.right;
		const V3 sh{s == 0 ? shoulderHalfWidth : -shoulderHalfWidth, shoulderY, 0};
		const V3 el = sh + normalize(a.upper) * upperLen;
		out[3 * s + 0] = sh;
		out[3 * s + 1] = el;
		out[3 * s + 2] = el + normalize(a.fore) * foreLen;
	}
}

std::vector<Prim> Actor::build(const ArmsPose &pose) const
{
	const MarkerColours mc;
	const Rgb shirt = linearFromSrgb8(84, 85, 90);
	const Rgb trousers = linearFromSrgb8(62, 62, 66);
	const Rgb skin = linearFromSrgb8(214, 170, 146);
	const Rgb hair = linearFromSrgb8(58, 46, 38);
	std::vector<Prim> p;
	auto sphere = [&](V3 c, double r, Rgb col, int id) {
		Prim q;
		q.kind = PrimKind::kSphere;
		q.a = c;
		q.radius = r;
		q.albedo = col;
		q.id = id;
		p.push_back(q);
	};
	auto capsule = [&](V3 a, V3 b, double r, Rgb col) {
		Prim q;
		q.kind = PrimKind::kCapsule;
		q.a = a;
		q.b = b;
		q.radius = r;
		q.albedo = col;
		p.push_back(q);
	};
	Prim torso;
	torso.kind = PrimKind::kEllipsoid;
	torso.a = {0, -80, -15};
	torso.semi = {150, 245, 105};
	torso.albedo = shirt;
	p.push_back(torso);
	// Shoulder girdle: ends well inside the shoulder balls so they protrude like markers on a real deltoid.
	capsule({-108, shoulderY - 28, -15}, {108, shoulderY - 28, -15}, 42, shirt);
	capsule({0, shoulderY - 10, -15}, {0, shoulderY + 90, -10}, 42, skin);        // neck
	sphere({0, shoulderY + 170, -5}, 95, skin, -1);                                // head
	sphere({0, shoulderY + 190, -28}, 93, hair, -1);                               // hair (back of head)
	for (int s = 0; s < 2; ++s) {
		const double x = s == 0 ? 1 : -1;
		capsule({95 * x, -320, -10}, {105 * x, -335, 420}, 65, trousers);  // thigh
		capsule({105 * x, -335, 420}, {110 * x, -800, 440}, 50, trousers); // shin
	}
	V3 m[kMarkers];
	markers(pose, m);
	const int *col[3] = {mc.shoulder, mc.elbow, mc.hand};
	for (int s = 0; s < 2; ++s) {
		capsule(m[3 * s], m[3 * s + 1], upperArmRadius, shirt);
		capsule(m[3 * s + 1], m[3 * s + 2], foreArmRadius, shirt);
		for (int k = 0; k < 3; ++k) {
			const Rgb c = linearFromSrgb8(col[k][0], col[k][1], col[k][2]);
			if (k == 2 && irregularGlove)
				addGlove(m[3 * s + 1], m[3 * s + 2], c, 3 * s + 2, &p);
			else
				sphere(m[3 * s + k], k == 2 ? gloveRadius : markerRadius, c, 3 * s + k);
		}
		if (sleeveFolds)
			addSleeveFolds(m + 3 * s, s, shirt, &p);
	}
	return p;
}

namespace {

// A unit vector perpendicular to unit u, built from the world axis least aligned with it.
V3 perpendicular(V3 u)
{
	const double ax = std::fabs(u.x), ay = std::fabs(u.y), az = std::fabs(u.z);
	const V3 e = ax <= ay && ax <= az ? V3{1, 0, 0} : (ay <= az ? V3{0, 1, 0} : V3{0, 0, 1});
	return normalize(cross(u, e));
}

} // namespace

void Actor::addGlove(V3 elbow, V3 centre, Rgb albedo, int id, std::vector<Prim> *out) const
{
	// A loose fist in a glove: longest along the forearm, flattest across the palm; the
	// thumb a bump on one side. Both carry the marker id (they are the same yellow glove).
	const V3 a0 = normalize(centre - elbow);
	const V3 a1 = perpendicular(a0);
	const V3 a2 = cross(a0, a1);
	Prim e;
	e.kind = PrimKind::kOrientedEllipsoid;
	e.a = centre;
	e.semi = V3{1.12, 0.94, 0.86} * gloveRadius;
	for (int j = 0; j < 3; ++j) {
		const V3 row = j == 0 ? a0 : (j == 1 ? a1 : a2);
		e.rot.m[j][0] = row.x;
		e.rot.m[j][1] = row.y;
		e.rot.m[j][2] = row.z;
	}
	e.albedo = albedo;
	e.id = id;
	out->push_back(e);
	Prim thumb;
	thumb.kind = PrimKind::kSphere;
	thumb.a = centre + a1 * (0.72 * gloveRadius) - a0 * (0.25 * gloveRadius);
	thumb.radius = 0.36 * gloveRadius;
	thumb.albedo = albedo;
	thumb.id = id;
	out->push_back(thumb);
}

void Actor::addSleeveFolds(const V3 m[3], int side, Rgb cloth, std::vector<Prim> *out) const
{
	// Per attachment (ball centre c, unit direction u into the limb): a bunched fold of cloth,
	// a short capsule along u whose inner end sits inside the ball (half a radius from its centre), pushed sideways off the
	// limb axis by 0.3 radii so that one side of the ball is covered more than the other.
	auto fold = [&](V3 c, V3 u, double ballR, double foldR, double reach, int k) {
		const V3 w0 = perpendicular(u), w1 = cross(u, w0);
		const double ang = 2.1 * k + 1.3 * side;  // a different lopsidedness per ball
		const V3 w = w0 * std::cos(ang) + w1 * std::sin(ang);
		Prim q;
		q.kind = PrimKind::kCapsule;
		q.a = c + u * (0.5 * ballR) + w * (0.3 * ballR);
		q.b = c + u * (reach * ballR) + w * (0.3 * ballR);
		q.radius = foldR;
		q.albedo = cloth;
		out->push_back(q);
	};
	const V3 up = normalize(m[1] - m[0]), fore = normalize(m[2] - m[1]);
	fold(m[0], up, markerRadius, 0.62 * markerRadius, 1.6, 0);
	fold(m[1], fore, markerRadius, 0.62 * markerRadius, 1.6, 1);  // the sleeve bunches in the elbow's crook
	fold(m[2], -fore, gloveRadius, 0.5 * gloveRadius, 1.3, 2);    // the cuff over the glove's wrist
}

bool StaticScene::loadPhoto(const std::string &pngPath, std::string *err)
{
	png_image img{};
	img.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&img, pngPath.c_str())) {
		*err = "cannot read PNG " + pngPath + ": " + img.message;
		return false;
	}
	img.format = PNG_FORMAT_RGB;
	photo.assign(PNG_IMAGE_SIZE(img), 0);
	if (!png_image_finish_read(&img, nullptr, photo.data(), 0, nullptr)) {
		*err = "cannot decode PNG " + pngPath + ": " + img.message;
		png_image_free(&img);
		return false;
	}
	photoW = static_cast<int>(img.width);
	photoH = static_cast<int>(img.height);
	procedural = false;
	return true;
}

void StaticScene::fitPhoto(double x0, double y0, double x1, double y1)
{
	if (photoW <= 0)
		return;
	const double w = x1 - x0, h = y1 - y0;
	const double k = std::max(w / photoW, h / photoH);  // mm per photo pixel, covering
	const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
	photoX0 = cx - 0.5 * k * photoW;
	photoX1 = cx + 0.5 * k * photoW;
	photoY0 = cy - 0.5 * k * photoH;
	photoY1 = cy + 0.5 * k * photoH;
}

Rgb StaticScene::wallRadiance(V3 x, const Light &light) const
{
	const double sh = light.shade({0, 0, 1});
	if (!procedural) {
		if (x.x >= photoX0 && x.x <= photoX1 && x.y >= photoY0 && x.y <= photoY1 && photoW > 0) {
			// Bilinear sample; the photo's top row is at photoY1.
			const double u = (x.x - photoX0) / (photoX1 - photoX0) * photoW - 0.5;
			const double v = (photoY1 - x.y) / (photoY1 - photoY0) * photoH - 0.5;
			const int u0 = std::clamp(static_cast<int>(std::floor(u)), 0, photoW - 1);
			const int v0 = std::clamp(static_cast<int>(std::floor(v)), 0, photoH - 1);
			const int u1 = std::min(u0 + 1, photoW - 1), v1 = std::min(v0 + 1, photoH - 1);
			const double fu = std::clamp(u - u0, 0.0, 1.0), fv = std::clamp(v - v0, 0.0, 1.0);
			double c[3];
			for (int ch = 0; ch < 3; ++ch) {
				auto px = [&](int uu, int vv) {
					return photo[(static_cast<size_t>(vv) * static_cast<size_t>(photoW) +
						      static_cast<size_t>(uu)) * 3 + static_cast<size_t>(ch)] / 255.0;
				};
				const double s = (px(u0, v0) * (1 - fu) + px(u1, v0) * fu) * (1 - fv) +
						 (px(u0, v1) * (1 - fu) + px(u1, v1) * fu) * fv;
				c[ch] = std::pow(s, 2.2);
			}
			// The backdrop is lit evenly (a print under room light), slightly brighter than the wall.
			return {c[0] * 0.95, c[1] * 0.95, c[2] * 0.95};
		}
		return scale(linearFromSrgb8(150, 150, 148), sh);
	}
	// Plaster wall: fbm blotches plus faint wallpaper stripes.
	const double n = fbm(x.x / 160.0, x.y / 160.0, 11);
	const double stripe = 0.5 + 0.5 * std::sin(x.x * (2 * M_PI / 140.0));
	const double k = 0.86 + 0.22 * n + 0.05 * stripe;
	return scale(linearFromSrgb8(196, 188, 172), k * sh);
}

Rgb StaticScene::paintPatches(V3 x, Rgb wall, const Light &light) const
{
	// Each patch: a superellipse (exponent 4, a rounded rectangle) with an edge that fades
	// over about 7 % of its size, its paint mottled +-10 % by value noise, lit like the wall.
	const double sh = light.shade({0, 0, 1});
	Rgb c = wall;
	for (const WallPatch &p : patches) {
		const double dx = std::fabs(x.x - p.x) / p.halfW, dy = std::fabs(x.y - p.y) / p.halfH;
		if (dx > 1.1 || dy > 1.1)
			continue;
		const double q = dx * dx * dx * dx + dy * dy * dy * dy;
		const double alpha = std::clamp((1.15 - q) / 0.3, 0.0, 1.0);
		if (alpha <= 0)
			continue;
		const double k = sh * (0.9 + 0.2 * fbm(x.x / 45.0, x.y / 45.0, 51 + p.salt));
		c = {c.r + (p.albedo.r * k - c.r) * alpha, c.g + (p.albedo.g * k - c.g) * alpha,
		     c.b + (p.albedo.b * k - c.b) * alpha};
	}
	return c;
}

Rgb StaticScene::trace(V3 o, V3 d, const Light &light) const
{
	double best = 1e300;
	int what = -1;  // 0 wall, 1 floor, 2 desk
	V3 deskN;
	if (d.z < -1e-12) {
		best = (wallZ - o.z) / d.z;
		what = 0;
	}
	if (procedural) {
		if (d.y < -1e-12) {
			const double t = (floorY - o.y) / d.y;
			if (t > 0 && t < best) {
				best = t;
				what = 1;
			}
		}
		double t;
		V3 n;
		if (hitBox(o, d, &t, &n) && t < best) {
			best = t;
			what = 2;
			deskN = n;
		}
	}
	if (what < 0)
		return {0.02, 0.02, 0.02};
	const V3 x = o + d * best;
	if (what == 0)
		return patches.empty() ? wallRadiance(x, light) : paintPatches(x, wallRadiance(x, light), light);
	if (what == 1) {
		const double n = fbm(x.x / 40.0, x.z / 40.0, 23);
		return scale(linearFromSrgb8(104, 106, 100), (0.8 + 0.35 * n) * light.shade({0, 1, 0}));
	}
	// Desk: wood grain along x on the top, plain darker sides.
	const double grain = 0.5 + 0.5 * std::sin(x.z * 0.09 + 6.0 * fbm(x.x / 300.0, x.z / 60.0, 37));
	const double k = deskN.y > 0.5 ? 0.85 + 0.25 * grain : 0.7 + 0.1 * grain;
	return scale(linearFromSrgb8(128, 104, 88), k * light.shade(deskN));
}

} // namespace mocapi::synth
