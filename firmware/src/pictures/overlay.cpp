#include "pictures/overlay.hpp"
#include "pictures/view_pixel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <png.h>

namespace mocapi::fw {

namespace {

struct Canvas {
	int w = 0, h = 0;
	std::vector<uint8_t> rgb;

	void put(int x, int y, const uint8_t c[3])
	{
		if (x < 0 || y < 0 || x >= w || y >= h)
			return;
		uint8_t *p = &rgb[(size_t(y) * size_t(w) + size_t(x)) * 3];
		p[0] = c[0];
		p[1] = c[1];
		p[2] = c[2];
	}
	void rect(int x0, int y0, int x1, int y1, const uint8_t c[3])
	{
		for (int x = x0; x <= x1; ++x) {
			put(x, y0, c);
			put(x, y1, c);
		}
		for (int y = y0; y <= y1; ++y) {
			put(x0, y, c);
			put(x1, y, c);
		}
	}
	void cross(int cx, int cy, int r, const uint8_t c[3])
	{
		for (int d = -r; d <= r; ++d) {
			put(cx + d, cy, c);
			put(cx, cy + d, c);
		}
	}
	void circle(double cx, double cy, double r, const uint8_t c[3])
	{
		const int n = std::max(16, int(r * 8));
		for (int i = 0; i < n; ++i) {
			const double a = 2 * M_PI * i / n;
			put(int(std::lround(cx + r * std::cos(a))), int(std::lround(cy + r * std::sin(a))), c);
		}
	}
	// 5x7 glyphs for the label letters; each row is 5 bits, MSB left.
	void text(int x, int y, const char *s, const uint8_t c[3])
	{
		for (; *s; ++s, x += 6) {
			const uint8_t *g = glyph(*s);
			if (!g)
				continue;
			for (int row = 0; row < 7; ++row)
				for (int col = 0; col < 5; ++col)
					if (g[row] & (0x10 >> col))
						put(x + col, y + row, c);
		}
	}
	static const uint8_t *glyph(char ch)
	{
		static const uint8_t kL[7] = {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1f};
		static const uint8_t kR[7] = {0x1e, 0x11, 0x11, 0x1e, 0x14, 0x12, 0x11};
		static const uint8_t kS[7] = {0x0f, 0x10, 0x10, 0x0e, 0x01, 0x01, 0x1e};
		static const uint8_t kE[7] = {0x1f, 0x10, 0x10, 0x1e, 0x10, 0x10, 0x1f};
		static const uint8_t kH[7] = {0x11, 0x11, 0x11, 0x1f, 0x11, 0x11, 0x11};
		switch (ch) {
		case 'L': return kL;
		case 'R': return kR;
		case 'S': return kS;
		case 'E': return kE;
		case 'H': return kH;
		default: return nullptr;
		}
	}
};

uint8_t clamp8(int v) { return uint8_t(std::clamp(v, 0, 255)); }

void drawView(Canvas &cv, int x0, const OverlayView &ov)
{
	const dsp::ImageView &im = ov.image;
	for (int y = 0; y < im.height; ++y)
		for (int x = 0; x < im.width; ++x) {
			uint8_t rgb[3];
			viewPixelRgb(im, x, y, rgb);
			cv.put(x0 + x, y, rgb);
		}
	// Class colours: shoulder light blue, elbow pink, hand yellow, then generic.
	static const uint8_t kClass[dsp::kMaxClasses][3] = {
		{0, 160, 255}, {255, 0, 160}, {255, 220, 0}, {0, 255, 0},
		{255, 128, 0}, {128, 0, 255}, {0, 255, 255}, {255, 255, 255}};
	if (ov.blobs) {
		for (int c = 0; c < ov.blobs->numClasses; ++c) {
			const dsp::ClassBlobs &cb = ov.blobs->cls[c];
			for (int b = 0; b < cb.count; ++b) {
				const dsp::Blob &bl = cb.blob[b];
				cv.rect(x0 + bl.x0 - 1, bl.y0 - 1, x0 + bl.x1 + 1, bl.y1 + 1, kClass[c]);
				cv.cross(x0 + int(std::lround(bl.cxQ16 / 65536.0)),
					 int(std::lround(bl.cyQ16 / 65536.0)), 3, kClass[c]);
				// The rim fitted to the outline (dsp/rim.hpp), white: where a partly
				// hidden ball really is.
				if (bl.rim.rQ16 > 0) {
					static const uint8_t kRim[3] = {255, 255, 255};
					cv.circle(x0 + bl.rim.cxQ16 / 65536.0, bl.rim.cyQ16 / 65536.0, bl.rim.rQ16 / 65536.0, kRim);
				}
			}
		}
	}
	static const char *kLabel[dsp::kNumMarkers] = {"LS", "LE", "LH", "RS", "RE", "RH"};
	static const uint8_t kStatus[4][3] = {{128, 128, 128}, {255, 140, 0}, {255, 255, 0}, {0, 255, 0}};
	for (int m = 0; m < dsp::kNumMarkers; ++m) {
		const OverlayMarker &mk = ov.markers[m];
		if (mk.status == dsp::TrackStatus::kMissing)
			continue;
		const uint8_t *c = kStatus[int(mk.status)];
		cv.circle(x0 + mk.u, mk.v, 9, c);
		cv.circle(x0 + mk.u, mk.v, 10, c);
		cv.text(x0 + int(mk.u) + 12, int(mk.v) - 3, kLabel[m], c);
	}
}

} // namespace

void viewPixelRgb(const dsp::ImageView &v, int x, int y, unsigned char rgb[3])
{
	int Y = 0, U = 128, V = 128;
	viewPixelYuv(v, x, y, &Y, &U, &V);
	// BT.601 limited range, 8-bit fixed point (host-side pictures only).
	const int c = 298 * (Y - 16), d = U - 128, e = V - 128;
	rgb[0] = clamp8((c + 409 * e + 128) >> 8);
	rgb[1] = clamp8((c - 100 * d - 208 * e + 128) >> 8);
	rgb[2] = clamp8((c + 516 * d + 128) >> 8);
}

bool writeOverlayPng(const std::string &path, const OverlayView &left, const OverlayView &right,
		     std::string *err)
{
	Canvas cv;
	const int gap = 4;
	cv.w = left.image.width + gap + right.image.width;
	cv.h = std::max(left.image.height, right.image.height);
	cv.rgb.assign(size_t(cv.w) * size_t(cv.h) * 3, 0);
	drawView(cv, 0, left);
	drawView(cv, left.image.width + gap, right);

	png_image img{};
	img.version = PNG_IMAGE_VERSION;
	img.width = png_uint_32(cv.w);
	img.height = png_uint_32(cv.h);
	img.format = PNG_FORMAT_RGB;
#ifdef PNG_IMAGE_FLAG_FAST
	img.flags = PNG_IMAGE_FLAG_FAST; // overlays are many; favour speed over size
#endif
	if (!png_image_write_to_file(&img, path.c_str(), 0, cv.rgb.data(), cv.w * 3, nullptr)) {
		*err = path + ": cannot write PNG: " + img.message;
		return false;
	}
	return true;
}

} // namespace mocapi::fw
