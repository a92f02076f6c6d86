#include "take/take.hpp"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/input_file.hpp"

namespace mocapi::fw {

namespace {

bool endsWith(const std::string &s, const char *suffix)
{
	const std::string x(suffix);
	return s.size() >= x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
}

const char *formatName(dsp::PixelFormat f)
{
	switch (f) {
	case dsp::PixelFormat::kYuyv:
		return "YUYV";
	case dsp::PixelFormat::kUyvy:
		return "UYVY";
	case dsp::PixelFormat::kNv12:
		return "NV12";
	case dsp::PixelFormat::kNv21:
		return "NV21";
	case dsp::PixelFormat::kI420:
		return "4:2:0 planar";
	case dsp::PixelFormat::kI422:
		return "4:2:2 planar";
	}
	return "?";
}

// Frame count of a Y4M file from its size, assuming bare "FRAME\n" lines; -1 if the
// size does not fit that assumption (the streaming read still gives the exact answer).
int64_t guessY4mFrames(const std::string &path, const FrameReader &r)
{
	std::error_code ec;
	const auto size = std::filesystem::file_size(path, ec);
	if (ec)
		return -1;
	std::ifstream f(path, std::ios::binary);
	std::string header;
	std::getline(f, header);
	const int64_t body = int64_t(size) - int64_t(header.size()) - 1;
	const int64_t per = frameBytes(r.format(), r.width(), r.height()) + 6;
	return body >= 0 && body % per == 0 ? body / per : -1;
}

} // namespace

std::unique_ptr<FrameReader> openFrameReader(const std::string &path, int rawWidth, int rawHeight,
					     int fpsNum, int fpsDen, std::string *err)
{
	if (rawWidth > 0 && !endsWith(path, ".y4m")) {
		auto r = std::make_unique<RawYuyvReader>();
		if (!r->open(path, rawWidth, rawHeight, fpsNum, fpsDen, err))
			return nullptr;
		return r;
	}
	auto r = std::make_unique<Y4mReader>();
	if (!r->open(path, err))
		return nullptr;
	return r;
}

bool loadTimestamps(const std::string &path, std::vector<uint64_t> *out, std::string *err)
{
	std::string text;
	if (!readTextFile(path, &text, err))
		return false;
	std::istringstream f(text);
	out->clear();
	std::string line;
	int n = 0;
	while (std::getline(f, line)) {
		++n;
		if (!line.empty() && line.back() == '\r')
			line.pop_back();
		uint64_t v = 0;
		auto r = std::from_chars(line.data(), line.data() + line.size(), v);
		if (line.empty() || r.ec != std::errc() || r.ptr != line.data() + line.size()) {
			*err = path + ":" + std::to_string(n) +
			       ": not a timestamp in microseconds: '" + line + "'";
			return false;
		}
		if (!out->empty() && v <= out->back()) {
			*err = path + ":" + std::to_string(n) + ": timestamp " + line +
			       " does not increase";
			return false;
		}
		out->push_back(v);
	}
	return true;
}

uint64_t frameTimeUs(int64_t k, int fpsNum, int fpsDen)
{
	if (fpsNum <= 0 || fpsDen <= 0)
		return 0;
	// round(k * den * 1e6 / num) in 64 bits: split k * den by num first (exact while
	// k * den < 2^64, i.e. any take shorter than 2^32 frames).
	const uint64_t kd = uint64_t(k) * uint64_t(fpsDen);
	const uint64_t q = kd / uint64_t(fpsNum), r = kd % uint64_t(fpsNum);
	return q * 1000000u + (r * 1000000u + uint64_t(fpsNum) / 2) / uint64_t(fpsNum);
}

bool checkSameGeometry(const FrameReader &a, const FrameReader &b, std::string *err)
{
	if (a.width() != b.width() || a.height() != b.height()) {
		*err = "size mismatch: " + a.path() + " is " + std::to_string(a.width()) + "x" +
		       std::to_string(a.height()) + ", " + b.path() + " is " +
		       std::to_string(b.width()) + "x" + std::to_string(b.height());
		return false;
	}
	if (a.format() != b.format()) {
		*err = std::string("chroma mismatch: ") + a.path() + " is " +
		       formatName(a.format()) + ", " + b.path() + " is " + formatName(b.format());
		return false;
	}
	return true;
}

bool StereoReader::open(const TakeInputs &in, std::string *err)
{
	left_ =
	    openFrameReader(in.leftPath(), in.rawWidth, in.rawHeight, in.fpsNum, in.fpsDen, err);
	if (!left_)
		return false;
	right_ =
	    openFrameReader(in.rightPath(), in.rawWidth, in.rawHeight, in.fpsNum, in.fpsDen, err);
	if (!right_)
		return false;
	if (!checkSameGeometry(*left_, *right_, err))
		return false;
	fpsNum_ = in.fpsNum > 0 ? in.fpsNum : left_->fpsNum();
	fpsDen_ = in.fpsNum > 0 ? in.fpsDen : left_->fpsDen();
	if (in.fpsNum <= 0 &&
	    (left_->fpsNum() != right_->fpsNum() || left_->fpsDen() != right_->fpsDen()) &&
	    left_->fpsNum() > 0 && right_->fpsNum() > 0 &&
	    int64_t(left_->fpsNum()) * right_->fpsDen() !=
		int64_t(right_->fpsNum()) * left_->fpsDen()) {
		*err = "frame rate mismatch: " + left_->path() + " F" +
		       std::to_string(left_->fpsNum()) + ":" + std::to_string(left_->fpsDen()) +
		       ", " + right_->path() + " F" + std::to_string(right_->fpsNum()) + ":" +
		       std::to_string(right_->fpsDen());
		return false;
	}
	leftTsPath_ = in.dir + "/left.ts";
	rightTsPath_ = in.dir + "/right.ts";
	const bool lts = !in.dir.empty() && std::filesystem::exists(leftTsPath_);
	const bool rts = !in.dir.empty() && std::filesystem::exists(rightTsPath_);
	if (lts != rts) {
		*err = (lts ? rightTsPath_ : leftTsPath_) +
		       ": missing (the other view has timestamps)";
		return false;
	}
	haveTs_ = lts;
	if (haveTs_) {
		if (!loadTimestamps(leftTsPath_, &leftTs_, err) ||
		    !loadTimestamps(rightTsPath_, &rightTs_, err))
			return false;
	} else if (fpsNum_ <= 0 || fpsDen_ <= 0) {
		*err = left_->path() + ": no frame rate (F tag or --fps) and no left.ts/right.ts";
		return false;
	}
	if (in.rawWidth > 0) {
		std::error_code ec;
		const auto size = std::filesystem::file_size(in.leftPath(), ec);
		expected_ =
		    ec ? -1
		       : int64_t(size) / frameBytes(dsp::PixelFormat::kYuyv, width(), height());
	} else {
		expected_ = guessY4mFrames(in.leftPath(), *left_);
	}
	return true;
}

StereoReader::Result StereoReader::next(dsp::ImageView *left, dsp::ImageView *right, uint64_t *tUs,
					std::string *err)
{
	const int64_t k = left_->framesRead();
	const FrameReader::Result a = left_->next(left, err);
	if (a == FrameReader::Result::kError)
		return Result::kError;
	const FrameReader::Result b = right_->next(right, err);
	if (b == FrameReader::Result::kError)
		return Result::kError;
	if (a != b) {
		const FrameReader &shorter = a == FrameReader::Result::kEnd ? *left_ : *right_;
		const FrameReader &longer = a == FrameReader::Result::kEnd ? *right_ : *left_;
		*err = "frame count mismatch: " + shorter.path() + " has " + std::to_string(k) +
		       " frames, " + longer.path() + " has more";
		return Result::kError;
	}
	if (a == FrameReader::Result::kEnd) {
		if (haveTs_ && (leftTs_.size() != size_t(k) || rightTs_.size() != size_t(k))) {
			const bool l = leftTs_.size() != size_t(k);
			*err = (l ? leftTsPath_ : rightTsPath_) + ": " +
			       std::to_string(l ? leftTs_.size() : rightTs_.size()) +
			       " timestamps for " + std::to_string(k) + " frames";
			return Result::kError;
		}
		return Result::kEnd;
	}
	if (haveTs_) {
		if (size_t(k) >= leftTs_.size() || size_t(k) >= rightTs_.size()) {
			const bool l = size_t(k) >= leftTs_.size();
			*err = (l ? leftTsPath_ : rightTsPath_) + ": no timestamp for frame " +
			       std::to_string(k);
			return Result::kError;
		}
		*tUs = leftTs_[size_t(k)];
	} else {
		*tUs = frameTimeUs(k, fpsNum_, fpsDen_);
	}
	return Result::kFrame;
}

} // namespace mocapi::fw
