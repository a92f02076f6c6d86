#pragma once
// Test support: YUV frames described plane by plane and packed into any dsp::PixelFormat
// with padded (or, flipped, negative) strides. Shared by the dsp tests.
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "dsp/image.hpp"

namespace mocapi::dsp::testframes {

// A frame described plane by plane: Y is w x h, U and V are cw x ch (the chroma grid
// of the format). pack() writes it in any PixelFormat with padded strides.
struct Logical {
	int32_t w = 0, h = 0, cw = 0, ch = 0;
	std::vector<uint8_t> y, u, v;
	uint8_t Y(int32_t c, int32_t r) const { return y[size_t(r) * size_t(w) + size_t(c)]; }
	uint8_t U(int32_t c, int32_t r, int ys) const { return u[size_t(r >> ys) * size_t(cw) + size_t(c >> 1)]; }
	uint8_t V(int32_t c, int32_t r, int ys) const { return v[size_t(r >> ys) * size_t(cw) + size_t(c >> 1)]; }
};

inline bool is420(PixelFormat f) { return f == PixelFormat::kNv12 || f == PixelFormat::kNv21 || f == PixelFormat::kI420; }

inline Logical makeLogical(int32_t w, int32_t h, bool v420) {
	Logical l;
	l.w = w;
	l.h = h;
	l.cw = (w + 1) / 2;
	l.ch = v420 ? (h + 1) / 2 : h;
	l.y.assign(size_t(w) * size_t(h), 0);
	l.u.assign(size_t(l.cw) * size_t(l.ch), 128);
	l.v.assign(size_t(l.cw) * size_t(l.ch), 128);
	return l;
}

struct Frame {
	std::vector<uint8_t> b0, b1, b2;
	ImageView view;
};

inline Frame pack(const Logical &l, PixelFormat f, int32_t pad, std::mt19937 &rng) {
	Frame fr;
	auto fill = [&](std::vector<uint8_t> &b, size_t n) {
		b.resize(n);
		for (auto &x : b)
			x = uint8_t(rng());
	};
	const int32_t w = l.w, h = l.h;
	if (f == PixelFormat::kYuyv || f == PixelFormat::kUyvy) {
		const int32_t stride = l.cw * 4 + pad;
		fill(fr.b0, size_t(stride) * size_t(h));
		const int yo = f == PixelFormat::kYuyv ? 0 : 1, co = 1 - yo;
		for (int32_t r = 0; r < h; ++r)
			for (int32_t c = 0; c < w; ++c) {
				uint8_t *p = &fr.b0[size_t(r) * size_t(stride) + size_t(c / 2) * 4];
				p[yo + 2 * (c & 1)] = l.Y(c, r);
				p[co] = l.U(c, r, 0);
				p[co + 2] = l.V(c, r, 0);
			}
		fr.view = ImageView::packed(f, fr.b0.data(), stride, w, h);
		return fr;
	}
	const int32_t strideY = w + pad;
	fill(fr.b0, size_t(strideY) * size_t(h));
	for (int32_t r = 0; r < h; ++r)
		for (int32_t c = 0; c < w; ++c)
			fr.b0[size_t(r) * size_t(strideY) + size_t(c)] = l.Y(c, r);
	if (f == PixelFormat::kNv12 || f == PixelFormat::kNv21) {
		const int32_t stride = l.cw * 2 + pad;
		fill(fr.b1, size_t(stride) * size_t(l.ch));
		const int uo = f == PixelFormat::kNv12 ? 0 : 1;
		for (int32_t r = 0; r < l.ch; ++r)
			for (int32_t c = 0; c < l.cw; ++c) {
				fr.b1[size_t(r) * size_t(stride) + size_t(2 * c + uo)] = l.u[size_t(r) * size_t(l.cw) + size_t(c)];
				fr.b1[size_t(r) * size_t(stride) + size_t(2 * c + 1 - uo)] = l.v[size_t(r) * size_t(l.cw) + size_t(c)];
			}
		fr.view = ImageView::semiPlanar(f, fr.b0.data(), strideY, fr.b1.data(), stride, w, h);
		return fr;
	}
	const int32_t stride = l.cw + pad;
	fill(fr.b1, size_t(stride) * size_t(l.ch));
	fill(fr.b2, size_t(stride) * size_t(l.ch));
	for (int32_t r = 0; r < l.ch; ++r)
		for (int32_t c = 0; c < l.cw; ++c) {
			fr.b1[size_t(r) * size_t(stride) + size_t(c)] = l.u[size_t(r) * size_t(l.cw) + size_t(c)];
			fr.b2[size_t(r) * size_t(stride) + size_t(c)] = l.v[size_t(r) * size_t(l.cw) + size_t(c)];
		}
	fr.view = ImageView::planar(f, fr.b0.data(), strideY, fr.b1.data(), stride, fr.b2.data(), stride, w, h);
	return fr;
}

// Every sample random (rng), chroma included.
inline Logical randomLogical(int32_t w, int32_t h, bool v420, std::mt19937 &rng) {
	Logical l = makeLogical(w, h, v420);
	for (auto *plane : {&l.y, &l.u, &l.v})
		for (auto &x : *plane)
			x = uint8_t(rng());
	return l;
}

inline Logical uniform(int32_t w, int32_t h, bool v420, uint8_t y, uint8_t u, uint8_t v) {
	Logical l = makeLogical(w, h, v420);
	std::fill(l.y.begin(), l.y.end(), y);
	std::fill(l.u.begin(), l.u.end(), u);
	std::fill(l.v.begin(), l.v.end(), v);
	return l;
}

// The same frame stored bottom-up: the buffers are reversed row by row and every
// plane pointer starts at the last stored row with a negative stride, so the view
// shows the same logical frame.
inline Frame flipRows(const Frame &in) {
	Frame out = in;
	const ImageView &v = in.view;
	auto flip = [](std::vector<uint8_t> &b, int32_t stride, int32_t rows) {
		std::vector<uint8_t> t(b.size());
		for (int32_t r = 0; r < rows; ++r)
			std::copy_n(b.begin() + int64_t{r} * stride, stride, t.begin() + int64_t{rows - 1 - r} * stride);
		b.swap(t);
	};
	const bool packed = v.format == PixelFormat::kYuyv || v.format == PixelFormat::kUyvy;
	const int32_t ch = is420(v.format) ? (v.height + 1) / 2 : v.height;
	flip(out.b0, v.stride0, v.height);
	out.view.plane0 = out.b0.data() + int64_t{v.stride0} * (v.height - 1);
	out.view.stride0 = -v.stride0;
	if (!packed) {
		flip(out.b1, v.stride1, ch);
		out.view.plane1 = out.b1.data() + int64_t{v.stride1} * (ch - 1);
		out.view.stride1 = -v.stride1;
	}
	if (!out.b2.empty()) {
		flip(out.b2, v.stride2, ch);
		out.view.plane2 = out.b2.data() + int64_t{v.stride2} * (ch - 1);
		out.view.stride2 = -v.stride2;
	}
	return out;
}

} // namespace mocapi::dsp::testframes
