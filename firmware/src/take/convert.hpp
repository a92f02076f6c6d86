#pragma once
// Re-lays a frame out in another camera layout (bench: the frames as the live camera
// would deliver them). Load-time only; not on the per-frame path.
// Chroma is point-sampled: 4:2:2 -> 4:2:0 keeps the even rows' chroma, 4:2:0 -> 4:2:2
// repeats each chroma row. Luma is copied exactly.
#include <cstdint>
#include <string>
#include <vector>

#include "dsp/image.hpp"

namespace mocapi::fw {

// "yuyv", "i422", "nv12", "i420" -> format. False for other names.
[[nodiscard]] bool parseLayout(const std::string &name, dsp::PixelFormat *out);

// Converts src (any layout) to `format` into *buf (resized; tight strides) and returns the
// view of it in *out. Rebuild the view after *buf moves.
void convertFrame(const dsp::ImageView &src, dsp::PixelFormat format, std::vector<uint8_t> *buf,
		  dsp::ImageView *out);
// The view of a tight-stride frame of `format` stored at data.
[[nodiscard]] dsp::ImageView tightView(dsp::PixelFormat format, const uint8_t *data, int width,
				       int height);

} // namespace mocapi::fw
