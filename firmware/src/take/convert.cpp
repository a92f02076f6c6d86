#include "take/convert.hpp"

#include "dsp/classify.hpp"
#include "take/y4m.hpp"

namespace mocapi::fw {

bool parseLayout(const std::string &name, dsp::PixelFormat *out)
{
	if (name == "yuyv")
		*out = dsp::PixelFormat::kYuyv;
	else if (name == "i422")
		*out = dsp::PixelFormat::kI422;
	else if (name == "nv12")
		*out = dsp::PixelFormat::kNv12;
	else if (name == "i420")
		*out = dsp::PixelFormat::kI420;
	else
		return false;
	return true;
}

dsp::ImageView tightView(dsp::PixelFormat format, const uint8_t *data, int width, int height)
{
	const int cw = (width + 1) / 2, ch = (height + 1) / 2;
	const size_t luma = size_t(width) * size_t(height);
	switch (format) {
	case dsp::PixelFormat::kYuyv:
	case dsp::PixelFormat::kUyvy:
		return dsp::ImageView::packed(format, data, 4 * cw, width, height);
	case dsp::PixelFormat::kNv12:
	case dsp::PixelFormat::kNv21:
		return dsp::ImageView::semiPlanar(format, data, width, data + luma, 2 * cw, width,
						  height);
	case dsp::PixelFormat::kI420:
		return dsp::ImageView::planar(format, data, width, data + luma, cw,
					      data + luma + size_t(cw) * ch, cw, width, height);
	case dsp::PixelFormat::kI422:
		return dsp::ImageView::planar(format, data, width, data + luma, cw,
					      data + luma + size_t(cw) * size_t(height), cw, width,
					      height);
	}
	return {};
}

void convertFrame(const dsp::ImageView &src, dsp::PixelFormat format, std::vector<uint8_t> *buf,
		  dsp::ImageView *out)
{
	const int w = src.width, h = src.height;
	buf->assign(size_t(frameBytes(format, w, h)), 0);
	const dsp::ImageView v = tightView(format, buf->data(), w, h);
	uint8_t *y = const_cast<uint8_t *>(v.plane0);
	uint8_t *p1 = const_cast<uint8_t *>(v.plane1);
	uint8_t *p2 = const_cast<uint8_t *>(v.plane2);
	const bool sub = format == dsp::PixelFormat::kI420 || format == dsp::PixelFormat::kNv12 ||
			 format == dsp::PixelFormat::kNv21;
	for (int r = 0; r < h; ++r) {
		for (int c = 0; c < w; ++c) {
			const dsp::Yuv8 s = dsp::sampleYuv(src, c, r);
			const int cc = c >> 1;
			switch (format) {
			case dsp::PixelFormat::kYuyv:
				y[r * v.stride0 + 2 * c] = s.y;
				y[r * v.stride0 + 4 * cc + 1] = s.u;
				y[r * v.stride0 + 4 * cc + 3] = s.v;
				break;
			case dsp::PixelFormat::kUyvy:
				y[r * v.stride0 + 2 * c + 1] = s.y;
				y[r * v.stride0 + 4 * cc] = s.u;
				y[r * v.stride0 + 4 * cc + 2] = s.v;
				break;
			default:
				y[r * v.stride0 + c] = s.y;
				if ((c & 1) || (sub && (r & 1)))
					break;
				{
					const int cr = sub ? r >> 1 : r;
					if (format == dsp::PixelFormat::kNv12 ||
					    format == dsp::PixelFormat::kNv21) {
						const bool vu = format == dsp::PixelFormat::kNv21;
						p1[cr * v.stride1 + 2 * cc] = vu ? s.v : s.u;
						p1[cr * v.stride1 + 2 * cc + 1] = vu ? s.u : s.v;
					} else {
						p1[cr * v.stride1 + cc] = s.u;
						p2[cr * v.stride2 + cc] = s.v;
					}
				}
				break;
			}
		}
	}
	*out = v;
}

} // namespace mocapi::fw
