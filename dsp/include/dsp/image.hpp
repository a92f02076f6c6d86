#pragma once
// Non-owning views of camera frames, libyuv style: every plane pointer is followed
// by its stride in bytes (signed, so a bottom-up image is a negative stride).
//
// Coordinates: pixel (col, row) has its centre at (col, row); x grows right, y grows
// down; an image spans [-0.5, width - 0.5] x [-0.5, height - 0.5].
//
// Layouts (all 8-bit):
//   kYuyv  packed 4:2:2, bytes Y0 U Y1 V        (USB UVC webcams)
//   kUyvy  packed 4:2:2, bytes U Y0 V Y1
//   kNv12  Y plane + interleaved UV plane, 4:2:0 (libcamera)
//   kNv21  Y plane + interleaved VU plane, 4:2:0
//   kI420  Y, U, V planes, 4:2:0               (Y4M C420*)
//   kI422  Y, U, V planes, 4:2:2               (Y4M C422)
// For 4:2:x the chroma of pixel (c, r) is sample (c >> 1, r >> yShift), yShift = 1 for 4:2:0.
// Odd widths and heights are allowed; chroma planes then have ceil(w/2) (and ceil(h/2)) samples.
#include <cstdint>

namespace mocapi::dsp {

enum class PixelFormat : uint8_t { kYuyv, kUyvy, kNv12, kNv21, kI420, kI422 };

struct ImageView {
	PixelFormat format = PixelFormat::kI420;
	// Plane 0 is the packed image for kYuyv/kUyvy, else Y. Plane 1 is UV/VU for
	// kNv12/kNv21, else U. Plane 2 is V for kI420/kI422, unused otherwise.
	const uint8_t *plane0 = nullptr;
	int32_t stride0 = 0;
	const uint8_t *plane1 = nullptr;
	int32_t stride1 = 0;
	const uint8_t *plane2 = nullptr;
	int32_t stride2 = 0;
	int32_t width = 0;
	int32_t height = 0;

	[[nodiscard]] static constexpr ImageView packed(PixelFormat f, const uint8_t *p, int32_t stride,
							int32_t w, int32_t h) {
		return ImageView{f, p, stride, nullptr, 0, nullptr, 0, w, h};
	}
	[[nodiscard]] static constexpr ImageView semiPlanar(PixelFormat f, const uint8_t *y, int32_t strideY,
							    const uint8_t *uv, int32_t strideUv,
							    int32_t w, int32_t h) {
		return ImageView{f, y, strideY, uv, strideUv, nullptr, 0, w, h};
	}
	[[nodiscard]] static constexpr ImageView planar(PixelFormat f, const uint8_t *y, int32_t strideY,
							const uint8_t *u, int32_t strideU,
							const uint8_t *v, int32_t strideV,
							int32_t w, int32_t h) {
		return ImageView{f, y, strideY, u, strideU, v, strideV, w, h};
	}
};

} // namespace mocapi::dsp
