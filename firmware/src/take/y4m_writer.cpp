#include "take/y4m_writer.hpp"

namespace mocapi::fw {

const char *y4mChromaTag(Y4mChroma c)
{
	return c == Y4mChroma::k422 ? "422" : "420jpeg";
}

Y4mWriter::~Y4mWriter()
{
	if (file_)
		std::fclose(file_);
}

bool Y4mWriter::open(const std::string &path, int width, int height, int fpsNum, int fpsDen,
		     Y4mChroma chroma)
{
	if (file_ || width <= 0 || height <= 0 || fpsNum <= 0 || fpsDen <= 0)
		return false;
	file_ = std::fopen(path.c_str(), "wb");
	if (!file_)
		return false;
	// One 4:2:2 frame and its "FRAME\n" (4:2:0 frames are smaller), at most 16 MB.
	const size_t frameBytes = size_t(width) * size_t(height) * 2 + 16;
	buffer_.resize(frameBytes < (size_t(16) << 20) ? frameBytes : (size_t(16) << 20));
	(void)std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
	width_ = width;
	height_ = height;
	chroma_ = chroma;
	frames_ = 0;
	ok_ = std::fprintf(file_, "YUV4MPEG2 W%d H%d F%d:%d Ip A1:1 C%s\n", width, height, fpsNum,
			   fpsDen, y4mChromaTag(chroma)) > 0;
	return ok_;
}

static bool writePlane(std::FILE *f, const uint8_t *p, int stride, int w, int h)
{
	for (int r = 0; r < h; ++r) {
		if (std::fwrite(p + static_cast<std::ptrdiff_t>(r) * stride, 1, static_cast<size_t>(w), f) !=
		    static_cast<size_t>(w))
			return false;
	}
	return true;
}

bool Y4mWriter::writeFrame(const uint8_t *y, int strideY, const uint8_t *u, int strideU,
			   const uint8_t *v, int strideV)
{
	if (!file_ || !ok_)
		return false;
	const int cw = chromaWidth(), ch = chromaHeight();
	ok_ = std::fputs("FRAME\n", file_) >= 0 && writePlane(file_, y, strideY, width_, height_) &&
	      writePlane(file_, u, strideU, cw, ch) && writePlane(file_, v, strideV, cw, ch);
	if (ok_)
		++frames_;
	return ok_;
}

bool Y4mWriter::close()
{
	if (!file_)
		return false;
	const bool flushed = std::fclose(file_) == 0;
	file_ = nullptr;
	return ok_ && flushed;
}

} // namespace mocapi::fw
