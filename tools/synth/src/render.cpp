#include "render.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace mocapi::synth {

namespace {

constexpr int kTile = 16;

// Acklam's rational approximation of the standard normal quantile (|rel err| < 1.2e-9).
double normalQuantile(double p)
{
	static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
				   1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
	static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
				   6.680131188771972e+01, -1.328068155288572e+01};
	static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
				   -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
	static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
				   3.754408661907416e+00};
	const double lo = 0.02425;
	if (p < lo) {
		const double q = std::sqrt(-2 * std::log(p));
		return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
		       ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
	}
	if (p > 1 - lo)
		return -normalQuantile(1 - p);
	const double q = p - 0.5, r = q * q;
	return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
	       (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// 2^16 equiprobable Gaussian quantiles: a table lookup per noise sample.
const std::vector<double> &gaussTable()
{
	static const std::vector<double> t = [] {
		std::vector<double> v(65536);
		for (size_t i = 0; i < v.size(); ++i)
			v[i] = normalQuantile((static_cast<double>(i) + 0.5) / 65536.0);
		return v;
	}();
	return t;
}

constexpr int kGammaSteps = 65536;
const std::vector<double> &gammaTable()
{
	static const std::vector<double> t = [] {
		std::vector<double> v(kGammaSteps + 1);
		for (int i = 0; i <= kGammaSteps; ++i)
			v[static_cast<size_t>(i)] = 255.0 * std::pow(i / double(kGammaSteps), 1.0 / 2.2);
		return v;
	}();
	return t;
}

uint64_t splitmix(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

} // namespace

Renderer::Renderer(const SynthCamera &cam, const StaticScene &scene, const Light &light, int supersample)
	: cam_(cam), scene_(scene), light_(light), ss_(std::max(1, supersample))
{
	const int w = cam_.width, h = cam_.height;
	camToWorld_ = transpose(cam_.rot);
	centreDir_.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
	undist_.resize(centreDir_.size());
	background_.resize(centreDir_.size());
	for (int r = 0; r < h; ++r)
		for (int c = 0; c < w; ++c) {
			const size_t i = static_cast<size_t>(r) * static_cast<size_t>(w) + static_cast<size_t>(c);
			undist_[i] = fw::undistort(cam_.calib, {double(c), double(r)});
			centreDir_[i] = cam_.rayDir(c, r);
		}
	for (int r = 0; r < h; ++r)
		for (int c = 0; c < w; ++c) {
			const size_t i = static_cast<size_t>(r) * static_cast<size_t>(w) + static_cast<size_t>(c);
			Rgb acc;
			for (int sy = 0; sy < 2; ++sy)
				for (int sx = 0; sx < 2; ++sx) {
					const V3 d = subRay(c - 0.25 + 0.5 * sx, r - 0.25 + 0.5 * sy);
					const Rgb x = scene_.trace(cam_.centre, d, light_);
					acc.r += x.r;
					acc.g += x.g;
					acc.b += x.b;
				}
			background_[i] = {acc.r / 4, acc.g / 4, acc.b / 4};
		}
	tiles_.resize(static_cast<size_t>((w + kTile - 1) / kTile) * static_cast<size_t>((h + kTile - 1) / kTile));
}

V3 Renderer::subRay(double u, double v) const
{
	const int w = cam_.width, h = cam_.height;
	const int c0 = std::clamp(static_cast<int>(std::floor(u)), 0, w - 2);
	const int r0 = std::clamp(static_cast<int>(std::floor(v)), 0, h - 2);
	const double fu = u - c0, fv = v - r0;  // may leave [0,1] by half a pixel at the border: extrapolates
	const size_t i = static_cast<size_t>(r0) * static_cast<size_t>(w) + static_cast<size_t>(c0);
	const size_t sw = static_cast<size_t>(w);
	const fw::Pixel &a = undist_[i], &b = undist_[i + 1], &c = undist_[i + sw], &d = undist_[i + sw + 1];
	const double pu = (a.u * (1 - fu) + b.u * fu) * (1 - fv) + (c.u * (1 - fu) + d.u * fu) * fv;
	const double pv = (a.v * (1 - fu) + b.v * fu) * (1 - fv) + (c.v * (1 - fu) + d.v * fu) * fv;
	return normalize(camToWorld_ * V3{(pu - cam_.cx) / cam_.focal, (pv - cam_.cy) / cam_.focal, 1.0});
}

Rgb Renderer::shadeHit(const std::vector<Prim> &prims, const Hit &h, V3 d) const
{
	const Prim &p = prims[static_cast<size_t>(h.prim)];
	const double k = light_.shade(h.n);
	if (light_.specular > 0 && p.id >= 0) {
		// Glossy marker: the highlight is the light's own (white) colour on top of the Lambert term.
		const double s = light_.highlight(h.n, d);
		return {p.albedo.r * k + s, p.albedo.g * k + s, p.albedo.b * k + s};
	}
	return {p.albedo.r * k, p.albedo.g * k, p.albedo.b * k};
}

void Renderer::render(const std::vector<Prim> *prims, std::vector<Rgb> *rad, std::vector<int> *ids)
{
	const int w = cam_.width, h = cam_.height;
	*rad = background_;
	ids->assign(background_.size(), -1);
	edgePixels_ = 0;
	if (!prims || prims->empty())
		return;
	const int tw = (w + kTile - 1) / kTile, th = (h + kTile - 1) / kTile;
	for (auto &t : tiles_)
		t.clear();
	for (size_t i = 0; i < prims->size(); ++i) {
		V3 lo, hi;
		primBounds((*prims)[i], &lo, &hi);
		double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
		bool whole = false;
		for (int k = 0; k < 8; ++k) {
			const double X[3] = {k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z};
			fw::Pixel p;
			if (!fw::project(cam_.calib, X, &p)) {
				whole = true;
				break;
			}
			u0 = std::min(u0, p.u);
			u1 = std::max(u1, p.u);
			v0 = std::min(v0, p.v);
			v1 = std::max(v1, p.v);
		}
		// Margin for the bowing of straight edges under distortion and for supersamples.
		int c0 = 0, c1 = w - 1, r0 = 0, r1 = h - 1;
		if (!whole) {
			const double mu = 2.0 + 0.03 * (u1 - u0), mv = 2.0 + 0.03 * (v1 - v0);
			if (u1 + mu < 0 || v1 + mv < 0 || u0 - mu > w - 1 || v0 - mv > h - 1)
				continue;
			c0 = std::max(0, static_cast<int>(std::floor(u0 - mu)));
			c1 = std::min(w - 1, static_cast<int>(std::ceil(u1 + mu)));
			r0 = std::max(0, static_cast<int>(std::floor(v0 - mv)));
			r1 = std::min(h - 1, static_cast<int>(std::ceil(v1 + mv)));
		}
		for (int ty = r0 / kTile; ty <= r1 / kTile; ++ty)
			for (int tx = c0 / kTile; tx <= c1 / kTile; ++tx)
				tiles_[static_cast<size_t>(ty * tw + tx)].push_back(static_cast<int>(i));
	}
	const V3 o = cam_.centre;
	// Pass 1: centre rays.
	for (int ty = 0; ty < th; ++ty)
		for (int tx = 0; tx < tw; ++tx) {
			const std::vector<int> &list = tiles_[static_cast<size_t>(ty * tw + tx)];
			if (list.empty())
				continue;
			for (int r = ty * kTile; r < std::min(h, (ty + 1) * kTile); ++r)
				for (int c = tx * kTile; c < std::min(w, (tx + 1) * kTile); ++c) {
					const size_t i = static_cast<size_t>(r) * static_cast<size_t>(w) + static_cast<size_t>(c);
					Hit hit;
					if (intersect(*prims, list.data(), static_cast<int>(list.size()), o, centreDir_[i], &hit)) {
						(*ids)[i] = hit.prim;
						(*rad)[i] = shadeHit(*prims, hit, centreDir_[i]);
					}
				}
		}
	// Pass 2: supersample pixels on a primary-hit boundary.
	const double inv = 1.0 / ss_;
	for (int ty = 0; ty < th; ++ty)
		for (int tx = 0; tx < tw; ++tx) {
			const std::vector<int> &list = tiles_[static_cast<size_t>(ty * tw + tx)];
			if (list.empty())
				continue;
			for (int r = ty * kTile; r < std::min(h, (ty + 1) * kTile); ++r)
				for (int c = tx * kTile; c < std::min(w, (tx + 1) * kTile); ++c) {
					const size_t i = static_cast<size_t>(r) * static_cast<size_t>(w) + static_cast<size_t>(c);
					const int id = (*ids)[i];
					bool edge = false;
					for (int dy = -1; dy <= 1 && !edge; ++dy)
						for (int dx = -1; dx <= 1; ++dx) {
							const int rr = r + dy, cc = c + dx;
							if (rr < 0 || cc < 0 || rr >= h || cc >= w)
								continue;
							if ((*ids)[static_cast<size_t>(rr) * static_cast<size_t>(w) + static_cast<size_t>(cc)] != id) {
								edge = true;
								break;
							}
						}
					if (!edge)
						continue;
					++edgePixels_;
					Rgb acc;
					for (int sy = 0; sy < ss_; ++sy)
						for (int sx = 0; sx < ss_; ++sx) {
							const V3 d = subRay(c + (sx + 0.5) * inv - 0.5, r + (sy + 0.5) * inv - 0.5);
							Hit hit;
							const Rgb x = intersect(*prims, list.data(), static_cast<int>(list.size()), o, d, &hit)
									      ? shadeHit(*prims, hit, d)
									      : scene_.trace(o, d, light_);
							acc.r += x.r;
							acc.g += x.g;
							acc.b += x.b;
						}
					const double n = ss_ * ss_;
					(*rad)[i] = {acc.r / n, acc.g / n, acc.b / n};
				}
		}
}

void develop(const std::vector<Rgb> &rad, int width, int height, double gain, Rgb wb, double sigma,
	     uint64_t seed, fw::Y4mChroma chroma, YuvFrame *out)
{
	const std::vector<double> &gt = gammaTable();
	const std::vector<double> &nt = gaussTable();
	out->width = width;
	out->height = height;
	out->chroma = chroma;
	const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
	out->y.resize(n);
	static std::vector<double> uu, vv;
	uu.resize(n);
	vv.resize(n);
	uint64_t state = seed * 0x2545f4914f6cdd1dull + 0x632be59bd9b4e5ull;
	uint64_t bits = 0;
	int left = 0;
	auto gauss = [&]() {
		if (left == 0) {
			bits = splitmix(&state);
			left = 4;
		}
		const double g = nt[bits & 0xffff];
		bits >>= 16;
		--left;
		return g;
	};
	const double kr = gain * wb.r, kg = gain * wb.g, kb = gain * wb.b;
	auto code = [&](double x) {
		const double s = std::clamp(x, 0.0, 1.0) * kGammaSteps;
		const int i = static_cast<int>(s);
		const double f = s - i;
		const double g = i >= kGammaSteps ? gt[kGammaSteps] : gt[static_cast<size_t>(i)] * (1 - f) + gt[static_cast<size_t>(i) + 1] * f;
		return std::clamp(g + sigma * gauss(), 0.0, 255.0);
	};
	for (size_t i = 0; i < n; ++i) {
		const double R = code(rad[i].r * kr), G = code(rad[i].g * kg), B = code(rad[i].b * kb);
		const double Y = 16.0 + (65.481 * R + 128.553 * G + 24.966 * B) / 255.0;
		out->y[i] = static_cast<uint8_t>(std::clamp(static_cast<int>(Y + 0.5), 0, 255));  // Y >= 16
		uu[i] = 128.0 + (-37.797 * R - 74.203 * G + 112.0 * B) / 255.0;
		vv[i] = 128.0 + (112.0 * R - 93.786 * G - 18.214 * B) / 255.0;
	}
	const int cw = out->chromaWidth(), ch = out->chromaHeight();
	const int ys = chroma == fw::Y4mChroma::k422 ? 1 : 2;
	out->u.resize(static_cast<size_t>(cw) * static_cast<size_t>(ch));
	out->v.resize(out->u.size());
	for (int r = 0; r < ch; ++r)
		for (int c = 0; c < cw; ++c) {
			double su = 0, sv = 0;
			int cnt = 0;
			for (int dy = 0; dy < ys; ++dy)
				for (int dx = 0; dx < 2; ++dx) {
					const int rr = r * ys + dy, cc = c * 2 + dx;
					if (rr >= height || cc >= width)
						continue;
					const size_t i = static_cast<size_t>(rr) * static_cast<size_t>(width) + static_cast<size_t>(cc);
					su += uu[i];
					sv += vv[i];
					++cnt;
				}
			const size_t o = static_cast<size_t>(r) * static_cast<size_t>(cw) + static_cast<size_t>(c);
			// Round half up; U and V stay within [16, 240] for RGB in [0, 255].
			out->u[o] = static_cast<uint8_t>(std::clamp(static_cast<int>(su / cnt + 0.5), 0, 255));
			out->v[o] = static_cast<uint8_t>(std::clamp(static_cast<int>(sv / cnt + 0.5), 0, 255));
		}
}

void rgbToHsv(double r, double g, double b, double *h, double *s, double *val)
{
	const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
	*val = mx / 255.0 * 100.0;
	*s = mx > 0 ? (mx - mn) / mx * 100.0 : 0.0;
	double hh = 0;
	if (mx > mn) {
		if (mx == r)
			hh = 60.0 * (g - b) / (mx - mn);
		else if (mx == g)
			hh = 120.0 + 60.0 * (b - r) / (mx - mn);
		else
			hh = 240.0 + 60.0 * (r - g) / (mx - mn);
	}
	if (hh < 0)
		hh += 360.0;
	if (hh >= 360.0)
		hh -= 360.0;
	*h = hh;
}

void yuvToHsv(int y, int u, int v, double *h, double *s, double *val)
{
	const double c = 1.164383 * (y - 16), d = u - 128, e = v - 128;
	const double r = std::clamp(c + 1.596027 * e, 0.0, 255.0);
	const double g = std::clamp(c - 0.391762 * d - 0.812968 * e, 0.0, 255.0);
	const double b = std::clamp(c + 2.017232 * d, 0.0, 255.0);
	rgbToHsv(r, g, b, h, s, val);
}

} // namespace mocapi::synth
