#include "take/y4m.hpp"

#include "io/input_file.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace mocapi::fw {

namespace {

constexpr size_t kMaxHeaderLine = 4096;
constexpr size_t kMaxFrameLine = 4096;

bool parseInt(const char *b, const char *e, int64_t *out)
{
	if (b == e)
		return false;
	auto r = std::from_chars(b, e, *out);
	return r.ec == std::errc() && r.ptr == e;
}

bool parseRatio(const std::string &v, int *num, int *den)
{
	const size_t colon = v.find(':');
	if (colon == std::string::npos)
		return false;
	int64_t n = 0, d = 0;
	if (!parseInt(v.data(), v.data() + colon, &n) ||
	    !parseInt(v.data() + colon + 1, v.data() + v.size(), &d))
		return false;
	if (n < 0 || d < 0 || n > INT32_MAX || d > INT32_MAX)
		return false;
	*num = int(n);
	*den = int(d);
	return true;
}

bool parseDim(const std::string &v, int *out)
{
	int64_t x = 0;
	if (!parseInt(v.data(), v.data() + v.size(), &x) || x < 1 || x > kMaxFrameDim)
		return false;
	*out = int(x);
	return true;
}

// Reads bytes up to '\n' (consumed, not stored). 1 = line, 0 = clean EOF before any
// byte, -1 = EOF inside the line or line longer than max.
int readLine(std::FILE *f, std::string *line, size_t max)
{
	line->clear();
	for (;;) {
		const int c = std::fgetc(f);
		if (c == EOF)
			return line->empty() ? 0 : -1;
		if (c == '\n')
			return 1;
		if (line->size() >= max)
			return -1;
		line->push_back(char(c));
	}
}

} // namespace

FrameReader::~FrameReader() = default;

int64_t frameBytes(dsp::PixelFormat format, int width, int height)
{
	if (width < 1 || height < 1 || width > kMaxFrameDim || height > kMaxFrameDim ||
	    int64_t(width) * height > kMaxFramePixels)
		return 0;
	const int64_t w = width, h = height;
	const int64_t cw = (w + 1) / 2, ch = (h + 1) / 2;
	switch (format) {
	case dsp::PixelFormat::kYuyv:
	case dsp::PixelFormat::kUyvy:
		return 2 * cw * 2 * h;
	case dsp::PixelFormat::kI422:
		return w * h + 2 * cw * h;
	case dsp::PixelFormat::kI420:
	case dsp::PixelFormat::kNv12:
	case dsp::PixelFormat::kNv21:
		return w * h + 2 * cw * ch;
	}
	return 0;
}

bool parseY4mHeader(const std::string &line, Y4mHeader *out, std::string *err)
{
	Y4mHeader h;
	static constexpr char kMagic[] = "YUV4MPEG2";
	if (line.compare(0, sizeof(kMagic) - 1, kMagic) != 0) {
		*err = "not a Y4M file (no YUV4MPEG2 signature)";
		return false;
	}
	size_t pos = sizeof(kMagic) - 1;
	if (pos < line.size() && line[pos] != ' ') {
		*err = "corrupt header: bad signature";
		return false;
	}
	bool haveW = false, haveH = false;
	while (pos < line.size()) {
		if (line[pos] == ' ') {
			++pos;
			continue;
		}
		size_t end = line.find(' ', pos);
		if (end == std::string::npos)
			end = line.size();
		const char tag = line[pos];
		const std::string v = line.substr(pos + 1, end - pos - 1);
		pos = end;
		switch (tag) {
		case 'W':
			if (!parseDim(v, &h.width)) {
				*err = "bad width W" + v + " (must be 1.." +
				       std::to_string(kMaxFrameDim) + ")";
				return false;
			}
			haveW = true;
			break;
		case 'H':
			if (!parseDim(v, &h.height)) {
				*err = "bad height H" + v + " (must be 1.." +
				       std::to_string(kMaxFrameDim) + ")";
				return false;
			}
			haveH = true;
			break;
		case 'F':
			if (!parseRatio(v, &h.fpsNum, &h.fpsDen) ||
			    (h.fpsNum == 0) != (h.fpsDen == 0)) {
				*err = "bad frame rate F" + v;
				return false;
			}
			break;
		case 'A':
			if (!parseRatio(v, &h.aspectNum, &h.aspectDen)) {
				*err = "bad pixel aspect A" + v;
				return false;
			}
			break;
		case 'I':
			if (v.size() != 1 || std::strchr("ptbm?", v[0]) == nullptr) {
				*err = "bad interlace tag I" + v;
				return false;
			}
			h.interlace = v[0];
			break;
		case 'C':
			if (v == "422") {
				h.format = dsp::PixelFormat::kI422;
			} else if (v == "420jpeg" || v == "420" || v == "420mpeg2" ||
				   v == "420paldv") {
				h.format = dsp::PixelFormat::kI420;
			} else {
				*err = "unsupported chroma C" + v +
				       " (supported: C422, C420jpeg, C420, C420mpeg2, C420paldv)";
				return false;
			}
			h.chroma = v;
			break;
		case 'X':
			h.extensions.push_back(v);
			break;
		default:
			*err = std::string("corrupt header: unknown tag '") + tag + "'";
			return false;
		}
	}
	if (!haveW || !haveH) {
		*err = haveW ? "header has no height (H tag)" : "header has no width (W tag)";
		return false;
	}
	if (int64_t(h.width) * h.height > kMaxFramePixels) {
		*err =
		    "absurd frame size " + std::to_string(h.width) + "x" + std::to_string(h.height);
		return false;
	}
	*out = std::move(h);
	return true;
}

namespace {

// Bytes from the current position to the end of an open regular file (-1 if unknown).
int64_t fileBytesAfter(std::FILE *f)
{
	const long here = std::ftell(f);
	if (here < 0 || std::fseek(f, 0, SEEK_END) != 0)
		return -1;
	const long end = std::ftell(f);
	if (std::fseek(f, here, SEEK_SET) != 0 || end < 0)
		return -1;
	return int64_t(end) - int64_t(here);
}

} // namespace

Y4mReader::~Y4mReader()
{
	if (file_)
		std::fclose(file_);
}

bool Y4mReader::open(const std::string &path, std::string *err)
{
	path_ = path;
	frames_ = 0;
	file_ = openInput(path, err);
	if (!file_)
		return false;
	std::string line;
	if (readLine(file_, &line, kMaxHeaderLine) != 1) {
		*err =
		    path + ": " + (line.empty() ? "empty file" : "corrupt header: no end of line");
		return false;
	}
	std::string why;
	if (!parseY4mHeader(line, &header_, &why)) {
		*err = path + ": " + why;
		return false;
	}
	// The header's word is checked against the file before a frame buffer is sized from
	// it: after the header there must be nothing (no frames) or at least one whole frame.
	const int64_t bytes = frameBytes(header_.format, header_.width, header_.height);
	const int64_t after = fileBytesAfter(file_);
	if (after > 0 && after < bytes + 6) {
		*err = path + ": the header says " + std::to_string(header_.width) + "x" +
		       std::to_string(header_.height) + " (" + std::to_string(bytes + 6) +
		       " bytes a frame) but only " + std::to_string(after) +
		       " bytes follow it: truncated, or the header is wrong";
		return false;
	}
	if (after != 0)
		buf_.resize(size_t(bytes));
	return true;
}

FrameReader::Result Y4mReader::next(dsp::ImageView *view, std::string *err)
{
	// Messages are built only on error: the steady state allocates nothing.
	auto where = [this] { return path_ + ": frame " + std::to_string(frames_) + ": "; };
	const int r = readLine(file_, &frameParams_, kMaxFrameLine);
	if (r == 0)
		return Result::kEnd;
	if (r < 0 || frameParams_.compare(0, 5, "FRAME") != 0 ||
	    (frameParams_.size() > 5 && frameParams_[5] != ' ')) {
		*err = where() +
		       (r < 0 ? "truncated or corrupt FRAME line" : "corrupt data: expected FRAME");
		return Result::kError;
	}
	frameParams_.erase(0, frameParams_.size() > 5 ? 6 : 5);
	if (buf_.empty())
		buf_.resize(size_t(frameBytes(header_.format, header_.width, header_.height)));
	const size_t got = std::fread(buf_.data(), 1, buf_.size(), file_);
	if (got != buf_.size()) {
		*err = where() + "truncated (" + std::to_string(got) + " of " +
		       std::to_string(buf_.size()) + " bytes)";
		return Result::kError;
	}
	const int w = header_.width, h = header_.height, cw = (w + 1) / 2;
	const int ch = header_.format == dsp::PixelFormat::kI420 ? (h + 1) / 2 : h;
	const uint8_t *y = buf_.data();
	const uint8_t *u = y + size_t(w) * size_t(h);
	const uint8_t *v = u + size_t(cw) * size_t(ch);
	*view = dsp::ImageView::planar(header_.format, y, w, u, cw, v, cw, w, h);
	++frames_;
	return Result::kFrame;
}

RawYuyvReader::~RawYuyvReader()
{
	if (file_)
		std::fclose(file_);
}

bool RawYuyvReader::open(const std::string &path, int width, int height, int fpsNum, int fpsDen,
			 std::string *err)
{
	path_ = path;
	frames_ = 0;
	if (frameBytes(dsp::PixelFormat::kYuyv, width, height) == 0 || (width & 1)) {
		*err = path + ": bad raw YUYV size " + std::to_string(width) + "x" +
		       std::to_string(height) + " (width must be even)";
		return false;
	}
	file_ = openInput(path, err);
	if (!file_)
		return false;
	const int64_t bytes = frameBytes(dsp::PixelFormat::kYuyv, width, height);
	const int64_t size = fileBytesAfter(file_);
	if (size > 0 && size < bytes) {
		*err = path + ": " + std::to_string(size) + " bytes, less than one " +
		       std::to_string(width) + "x" + std::to_string(height) + " YUYV frame (" +
		       std::to_string(bytes) + " bytes): truncated, or the wrong --size";
		return false;
	}
	width_ = width;
	height_ = height;
	fpsNum_ = fpsNum;
	fpsDen_ = fpsDen;
	if (size != 0)
		buf_.resize(size_t(bytes));
	return true;
}

FrameReader::Result RawYuyvReader::next(dsp::ImageView *view, std::string *err)
{
	if (buf_.empty())
		buf_.resize(size_t(frameBytes(dsp::PixelFormat::kYuyv, width_, height_)));
	const size_t got = std::fread(buf_.data(), 1, buf_.size(), file_);
	if (got == 0 && std::feof(file_))
		return Result::kEnd;
	if (got != buf_.size()) {
		*err = path_ + ": frame " + std::to_string(frames_) + ": truncated (" +
		       std::to_string(got) + " of " + std::to_string(buf_.size()) + " bytes)";
		return Result::kError;
	}
	*view = dsp::ImageView::packed(dsp::PixelFormat::kYuyv, buf_.data(), 2 * width_, width_,
				       height_);
	++frames_;
	return Result::kFrame;
}

bool parseSize(const std::string &text, int *w, int *h)
{
	const size_t x = text.find_first_of("xX");
	if (x == std::string::npos)
		return false;
	return parseDim(text.substr(0, x), w) && parseDim(text.substr(x + 1), h) &&
	       int64_t(*w) * *h <= kMaxFramePixels;
}

bool parseFps(const std::string &text, int *num, int *den)
{
	if (text.find(':') != std::string::npos)
		return parseRatio(text, num, den) && *num > 0 && *den > 0;
	double v = 0;
	auto r = std::from_chars(text.data(), text.data() + text.size(), v);
	if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !(v > 0) || v > 100000)
		return false;
	if (std::fabs(v - std::round(v)) < 1e-9) {
		*num = int(std::lround(v));
		*den = 1;
	} else {
		*num = int(std::lround(v * 1000)); // e.g. 29.97 -> 29970:1000
		*den = 1000;
	}
	return *num > 0;
}

} // namespace mocapi::fw
