// The V4L2 backend's MJPEG decoder (hal/src/v4l2_mjpeg.hpp) on arbitrary bytes as one camera
// frame: the first byte chooses the frame size the camera was set to (16x8, 16x16, 32x24,
// 64x48 or 8x8) and the output layout (bit 7: 4:2:0, else 4:2:2); the rest is the JPEG.
// Beyond the sanitizers (libjpeg-turbo itself is not instrumented), the decoder must not
// write outside the buffer it is given: guard bytes on both sides are checked after every
// call, and a refused frame must say why.
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "v4l2_mjpeg.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi::hal;
	if (size < 1 || !MjpegDecoder::available())
		return 0;
	static const int32_t kSizes[5][2] = {{16, 8}, {16, 16}, {32, 24}, {64, 48}, {8, 8}};
	const int32_t *wh = kSizes[(data[0] & 0x7f) % 5];
	const PixelFormat out = (data[0] & 0x80) ? PixelFormat::kI420 : PixelFormat::kI422;
	static MjpegDecoder dec[5][2];
	MjpegDecoder &d = dec[(data[0] & 0x7f) % 5][(data[0] & 0x80) ? 1 : 0];
	std::string err;
	if (d.planeBytes() == 0 && !d.init(wh[0], wh[1], out, &err))
		std::abort(); // even sizes and a planar layout: must be accepted
	constexpr size_t kGuard = 64;
	std::vector<uint8_t> buf(d.planeBytes() + 2 * kGuard, 0xa5);
	// The JPEG in a buffer of its own size, so a read past its end is an ASan report.
	std::vector<uint8_t> jpeg(data + 1, data + size);
	const bool ok = d.decode(jpeg.empty() ? nullptr : jpeg.data(), jpeg.size(), buf.data() + kGuard);
	for (size_t i = 0; i < kGuard; ++i)
		if (buf[i] != 0xa5 || buf[buf.size() - 1 - i] != 0xa5)
			std::abort(); // wrote outside dst
	if (!ok && d.lastError()[0] == '\0')
		std::abort(); // a refusal names its reason
	return 0;
}
