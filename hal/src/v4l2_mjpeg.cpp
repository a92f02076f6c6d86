#include "v4l2_mjpeg.hpp"

#include <cstring>

#ifdef MOCAPI_HAVE_TURBOJPEG
#include <turbojpeg.h>
#endif

namespace mocapi::hal {

size_t MjpegDecoder::planeOffset(int plane) const
{
	const size_t luma = size_t(width_) * size_t(height_);
	return plane == 0 ? 0 : plane == 1 ? luma : luma + luma / 2;
}

#ifdef MOCAPI_HAVE_TURBOJPEG

MjpegDecoder::~MjpegDecoder()
{
	if (handle_)
		tjDestroy(handle_);
}

bool MjpegDecoder::available()
{
	return true;
}

bool MjpegDecoder::init(int32_t width, int32_t height, PixelFormat out, std::string *err)
{
	if (width <= 0 || height <= 0 || (width | height) & 1) {
		*err = "MJPEG: " + std::to_string(width) + "x" + std::to_string(height) +
		       " is not an even size";
		return false;
	}
	if (out != PixelFormat::kI422 && out != PixelFormat::kI420) {
		*err = "MJPEG decodes to I422 or I420 only";
		return false;
	}
	if (!handle_)
		handle_ = tjInitDecompress();
	if (!handle_) {
		*err = std::string("MJPEG: libjpeg-turbo: ") + tjGetErrorStr2(nullptr);
		return false;
	}
	width_ = width;
	height_ = height;
	out_ = out;
	return true;
}

bool MjpegDecoder::decode(const uint8_t *jpeg, size_t size, uint8_t *dst)
{
	if (!handle_) {
		lastError_ = "decoder not initialised";
		return false;
	}
	if (size < 4 || jpeg[0] != 0xff || jpeg[1] != 0xd8) {
		lastError_ = "not a JPEG (no SOI marker)";
		return false;
	}
	int w = 0, h = 0, subsamp = 0, colorspace = 0;
	if (tjDecompressHeader3(handle_, jpeg, (unsigned long)size, &w, &h, &subsamp,
				&colorspace) != 0) {
		lastError_ = tjGetErrorStr2(handle_);
		return false;
	}
	if (w != width_ || h != height_) {
		lastError_ = "JPEG of another size";
		return false;
	}
	const int cw = width_ / 2;
	uint8_t *y = dst + planeOffset(0);
	uint8_t *u = dst + planeOffset(1);
	uint8_t *v = dst + planeOffset(2);
	// 4:2:0 into a 4:2:2 layout: chroma rows land on the even rows (stride doubled) and are
	// repeated below; 4:2:2 into 4:2:0: all rows decoded, pairs averaged in place.
	int chromaStride = cw;
	if (subsamp == TJSAMP_420 && out_ == PixelFormat::kI422)
		chromaStride = 2 * cw;
	else if (subsamp != TJSAMP_422 && subsamp != TJSAMP_420 && subsamp != TJSAMP_GRAY) {
		lastError_ = "JPEG subsampling other than 4:2:2, 4:2:0 or grey";
		return false;
	}
	unsigned char *planes[3] = {y, u, v};
	int strides[3] = {width_, chromaStride, chromaStride};
	const int flags = TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS;
	if (tjDecompressToYUVPlanes(handle_, jpeg, (unsigned long)size, planes, width_, strides,
				    height_, flags) != 0) {
		lastError_ = tjGetErrorStr2(handle_);
		return false;
	}
	const int outRows = out_ == PixelFormat::kI422 ? height_ : height_ / 2;
	if (subsamp == TJSAMP_GRAY) {
		std::memset(u, 128, size_t(cw) * size_t(outRows));
		std::memset(v, 128, size_t(cw) * size_t(outRows));
	} else if (subsamp == TJSAMP_420 && out_ == PixelFormat::kI422) {
		for (uint8_t *p : {u, v})
			for (int r = 0; r < height_; r += 2)
				std::memcpy(p + size_t(r + 1) * size_t(cw), p + size_t(r) * size_t(cw),
					    size_t(cw));
	} else if (subsamp == TJSAMP_422 && out_ == PixelFormat::kI420) {
		// Row r of the output is the rounded mean of rows 2r and 2r+1 (r <= 2r: in place).
		for (uint8_t *p : {u, v})
			for (int r = 0; r < height_ / 2; ++r) {
				const uint8_t *a = p + size_t(2 * r) * size_t(cw);
				const uint8_t *b = a + cw;
				uint8_t *o = p + size_t(r) * size_t(cw);
				for (int x = 0; x < cw; ++x)
					o[x] = uint8_t((a[x] + b[x] + 1) >> 1);
			}
	}
	lastError_ = "";
	return true;
}

#else // no libjpeg-turbo in this build

MjpegDecoder::~MjpegDecoder() = default;

bool MjpegDecoder::available()
{
	return false;
}

bool MjpegDecoder::init(int32_t, int32_t, PixelFormat, std::string *err)
{
	*err = "MJPEG needs libjpeg-turbo, which this build was made without (install "
	       "libturbojpeg0-dev, or add it to the cross sysroot, and rebuild)";
	return false;
}

bool MjpegDecoder::decode(const uint8_t *, size_t, uint8_t *)
{
	lastError_ = "no libjpeg-turbo in this build";
	return false;
}

#endif

} // namespace mocapi::hal
