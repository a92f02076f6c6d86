#pragma once
// One pixel's Y, U, V from an ImageView of any layout (dsp/image.hpp): the host-side reader
// that pictures and the colour finder use (per pixel, not for the per-frame path).
#include <cstddef>
#include <cstdint>

#include "dsp/image.hpp"

namespace mocapi::fw {

inline void viewPixelYuv(const dsp::ImageView &v, int x, int y, int *Y, int *U, int *V)
{
	using dsp::PixelFormat;
	const int cx = x >> 1;
	switch (v.format) {
	case PixelFormat::kYuyv:
	case PixelFormat::kUyvy: {
		const uint8_t *p = v.plane0 + ptrdiff_t(y) * v.stride0 + cx * 4;
		const bool yuyv = v.format == PixelFormat::kYuyv;
		*Y = yuyv ? p[(x & 1) * 2] : p[1 + (x & 1) * 2];
		*U = yuyv ? p[1] : p[0];
		*V = yuyv ? p[3] : p[2];
		return;
	}
	case PixelFormat::kNv12:
	case PixelFormat::kNv21: {
		*Y = v.plane0[ptrdiff_t(y) * v.stride0 + x];
		const uint8_t *c = v.plane1 + ptrdiff_t(y >> 1) * v.stride1 + cx * 2;
		*U = v.format == PixelFormat::kNv12 ? c[0] : c[1];
		*V = v.format == PixelFormat::kNv12 ? c[1] : c[0];
		return;
	}
	case PixelFormat::kI420:
	case PixelFormat::kI422: {
		const int cy = v.format == PixelFormat::kI420 ? y >> 1 : y;
		*Y = v.plane0[ptrdiff_t(y) * v.stride0 + x];
		*U = v.plane1[ptrdiff_t(cy) * v.stride1 + cx];
		*V = v.plane2[ptrdiff_t(cy) * v.stride2 + cx];
		return;
	}
	}
	*Y = 0;
	*U = *V = 128;
}

} // namespace mocapi::fw
