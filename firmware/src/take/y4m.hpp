#pragma once
// Streaming readers for recorded camera frames: YUV4MPEG2 (Y4M) files and raw
// `v4l2-ctl --stream-to` YUYV dumps. One frame buffer is allocated at open, after the
// header's size is checked against the file's (a file with no frames gets none); next()
// reads into it and hands out a dsp::ImageView, so the steady state allocates nothing.
//
// Y4M: header "YUV4MPEG2" followed by space-separated tags W<int> H<int> F<n>:<d>
// I<p|t|b|m|?> A<n>:<d> C<chroma> X<anything>, then per frame "FRAME" [params] '\n' and
// the planes Y, U, V. Chroma accepted: 422 (-> I422 view), 420jpeg, 420, 420mpeg2,
// 420paldv (-> I420 view; the siting differs, the sample layout does not). No C tag
// means 420jpeg (the format's default).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "dsp/image.hpp"

namespace mocapi::fw {

// Upper bounds that keep every size computation far from overflow and reject
// nonsense headers before allocating anything.
inline constexpr int kMaxFrameDim = 16384;
inline constexpr int64_t kMaxFramePixels = int64_t{1} << 26; // 64 Mpixel

struct Y4mHeader {
	int width = 0;
	int height = 0;
	int fpsNum = 0; // F tag; 0:0 when absent or unknown
	int fpsDen = 0;
	int aspectNum = 0; // A tag; 0:0 when absent or unknown
	int aspectDen = 0;
	char interlace = 'p';		     // I tag
	std::string chroma = "420jpeg";	     // C tag without the 'C'
	std::vector<std::string> extensions; // X tags without the 'X'
	dsp::PixelFormat format = dsp::PixelFormat::kI420;
};

// Parses one header line (without the trailing '\n'). False with *err set on failure.
[[nodiscard]] bool parseY4mHeader(const std::string &line, Y4mHeader *out, std::string *err);

// Bytes of one frame's planes for a format (planar, tight strides). 0 for bad sizes.
[[nodiscard]] int64_t frameBytes(dsp::PixelFormat format, int width, int height);

// Common interface of the two frame readers.
class FrameReader {
public:
	enum class Result { kFrame, kEnd, kError };

	virtual ~FrameReader();
	FrameReader() = default;
	FrameReader(const FrameReader &) = delete;
	FrameReader &operator=(const FrameReader &) = delete;

	[[nodiscard]] virtual Result next(dsp::ImageView *view, std::string *err) = 0;
	[[nodiscard]] virtual int width() const = 0;
	[[nodiscard]] virtual int height() const = 0;
	[[nodiscard]] virtual dsp::PixelFormat format() const = 0;
	// Frame rate as a fraction; 0/0 when unknown.
	[[nodiscard]] virtual int fpsNum() const = 0;
	[[nodiscard]] virtual int fpsDen() const = 0;
	// Frames read so far (the index of the next frame).
	[[nodiscard]] int64_t framesRead() const { return frames_; }
	[[nodiscard]] const std::string &path() const { return path_; }

protected:
	std::string path_;
	int64_t frames_ = 0;
};

class Y4mReader final : public FrameReader {
public:
	~Y4mReader() override;
	[[nodiscard]] bool open(const std::string &path, std::string *err);
	[[nodiscard]] Result next(dsp::ImageView *view, std::string *err) override;
	[[nodiscard]] int width() const override { return header_.width; }
	[[nodiscard]] int height() const override { return header_.height; }
	[[nodiscard]] dsp::PixelFormat format() const override { return header_.format; }
	[[nodiscard]] int fpsNum() const override { return header_.fpsNum; }
	[[nodiscard]] int fpsDen() const override { return header_.fpsDen; }
	[[nodiscard]] const Y4mHeader &header() const { return header_; }
	// Parameters of the last FRAME line (text after "FRAME", without the leading space).
	[[nodiscard]] const std::string &frameParams() const { return frameParams_; }

private:
	std::FILE *file_ = nullptr;
	Y4mHeader header_;
	std::vector<uint8_t> buf_;
	std::string frameParams_;
};

// Raw packed YUYV frames back to back (v4l2-ctl --stream-to); size and rate given by the user.
class RawYuyvReader final : public FrameReader {
public:
	~RawYuyvReader() override;
	[[nodiscard]] bool open(const std::string &path, int width, int height, int fpsNum,
				int fpsDen, std::string *err);
	[[nodiscard]] Result next(dsp::ImageView *view, std::string *err) override;
	[[nodiscard]] int width() const override { return width_; }
	[[nodiscard]] int height() const override { return height_; }
	[[nodiscard]] dsp::PixelFormat format() const override { return dsp::PixelFormat::kYuyv; }
	[[nodiscard]] int fpsNum() const override { return fpsNum_; }
	[[nodiscard]] int fpsDen() const override { return fpsDen_; }

private:
	std::FILE *file_ = nullptr;
	int width_ = 0, height_ = 0, fpsNum_ = 0, fpsDen_ = 0;
	std::vector<uint8_t> buf_;
};

// "640x480" -> 640, 480 (bounded as above). False on bad text.
[[nodiscard]] bool parseSize(const std::string &text, int *w, int *h);
// "30", "30000:1001" or "29.97" -> fraction. False on bad text.
[[nodiscard]] bool parseFps(const std::string &text, int *num, int *den);

} // namespace mocapi::fw
