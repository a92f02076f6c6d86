#pragma once
// MJPEG frames decoded with libjpeg-turbo straight to planar 4:2:2 or 4:2:0 (V4L2 backend only).
#include <cstddef>
#include <cstdint>
#include <string>

#include "hal/frame_source.hpp"

namespace mocapi::hal {

class MjpegDecoder {
public:
	MjpegDecoder() = default;
	~MjpegDecoder();
	MjpegDecoder(const MjpegDecoder &) = delete;
	MjpegDecoder &operator=(const MjpegDecoder &) = delete;

	// False when this build has no libjpeg-turbo (*err says so).
	[[nodiscard]] static bool available();
	// out: kI422 or kI420; width and height even.
	[[nodiscard]] bool init(int32_t width, int32_t height, PixelFormat out, std::string *err);
	// Decodes one JPEG into the planes of `dst`, a buffer of planeBytes(): Y (width x height,
	// stride width), then U and V (stride width / 2; height rows for kI422, height / 2 for
	// kI420), each at the offsets planeOffset() gives. 4:2:2, 4:2:0 and greyscale JPEGs are
	// accepted whatever `out` is (chroma rows repeated or averaged); false for anything else:
	// not a JPEG, another size or subsampling, truncated or corrupt data (libjpeg-turbo's
	// warnings included). Never touches memory outside dst.
	[[nodiscard]] bool decode(const uint8_t *jpeg, size_t size, uint8_t *dst);
	// Storage per decoded frame: width x height x 2 (4:2:2 sized for either output).
	[[nodiscard]] size_t planeBytes() const { return size_t(width_) * size_t(height_) * 2; }
	[[nodiscard]] size_t planeOffset(int plane) const;
	// Text of the last failure, for tests and logs (valid until the next call).
	[[nodiscard]] const char *lastError() const { return lastError_; }

private:
	void *handle_ = nullptr;
	int32_t width_ = 0, height_ = 0;
	PixelFormat out_ = PixelFormat::kI422;
	const char *lastError_ = "";
};

} // namespace mocapi::hal
