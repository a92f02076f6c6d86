#pragma once
// A recorded take (see take/README.md for the directory contract) opened as a pair of
// frame streams read in lockstep, with capture timestamps.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsp/image.hpp"
#include "take/y4m.hpp"

namespace mocapi::fw {

// Where the frames come from. Defaults: the files of the take directory.
struct TakeInputs {
	std::string dir;	     // the take directory
	std::string left, right;     // frame files; empty = dir/left.y4m, dir/right.y4m
	std::string leftBg, rightBg; // empty = dir/left_bg.y4m, dir/right_bg.y4m
	// Raw v4l2-ctl YUYV dumps instead of Y4M (for left/right; backgrounds may be either,
	// told apart by the .y4m suffix). rawWidth = 0 means Y4M input.
	int rawWidth = 0, rawHeight = 0;
	int fpsNum = 0, fpsDen = 0; // --fps; overrides the Y4M F tag when set

	[[nodiscard]] std::string leftPath() const
	{
		return left.empty() ? dir + "/left.y4m" : left;
	}
	[[nodiscard]] std::string rightPath() const
	{
		return right.empty() ? dir + "/right.y4m" : right;
	}
	[[nodiscard]] std::string leftBgPath() const
	{
		return leftBg.empty() ? dir + "/left_bg.y4m" : leftBg;
	}
	[[nodiscard]] std::string rightBgPath() const
	{
		return rightBg.empty() ? dir + "/right_bg.y4m" : rightBg;
	}
	[[nodiscard]] std::string configPath() const { return dir + "/mocapi.conf"; }
	[[nodiscard]] std::string calibPath() const { return dir + "/calib.txt"; }
	// Every file of the take a command may read (frames, backgrounds, timestamps, config,
	// calibration, ground truth, calibration points), present or not: the inputs no
	// output may name.
	[[nodiscard]] std::vector<std::string> files() const
	{
		std::vector<std::string> f = {leftPath(), rightPath(), leftBgPath(), rightBgPath()};
		if (!dir.empty())
			for (const char *n : {"left.ts", "right.ts", "mocapi.conf", "calib.txt",
					      "truth.csv", "calib_points.csv"})
				f.push_back(dir + "/" + n);
		return f;
	}
};

// Opens a Y4M file, or a raw YUYV dump when width > 0 and the name does not end in .y4m.
[[nodiscard]] std::unique_ptr<FrameReader> openFrameReader(const std::string &path, int rawWidth,
							   int rawHeight, int fpsNum, int fpsDen,
							   std::string *err);

// Reads a timestamps file: one unsigned integer (microseconds) per line, strictly
// increasing. Blank lines are not allowed.
[[nodiscard]] bool loadTimestamps(const std::string &path, std::vector<uint64_t> *out,
				  std::string *err);

// Frame k's time when there is no .ts file: round(k * 1e6 * den / num).
[[nodiscard]] uint64_t frameTimeUs(int64_t k, int fpsNum, int fpsDen);

class StereoReader {
public:
	enum class Result { kFrame, kEnd, kError };

	// Opens both streams and checks they match (size, layout). Timestamps: dir/left.ts
	// and dir/right.ts when present (the left one is used; both must cover every frame),
	// else the frame rate.
	[[nodiscard]] bool open(const TakeInputs &in, std::string *err);
	// Next pair. kEnd only when both streams end together; a stream that ends first is
	// an error naming both files.
	[[nodiscard]] Result next(dsp::ImageView *left, dsp::ImageView *right, uint64_t *tUs,
				  std::string *err);

	[[nodiscard]] int width() const { return left_->width(); }
	[[nodiscard]] int height() const { return left_->height(); }
	[[nodiscard]] dsp::PixelFormat format() const { return left_->format(); }
	[[nodiscard]] int64_t frame() const { return left_->framesRead(); }
	// Frame count when it can be known up front (Y4M without per-frame parameters,
	// raw dumps); -1 otherwise. Used for the progress bar only.
	[[nodiscard]] int64_t expectedFrames() const { return expected_; }

private:
	std::unique_ptr<FrameReader> left_, right_;
	std::vector<uint64_t> leftTs_, rightTs_;
	bool haveTs_ = false;
	int fpsNum_ = 0, fpsDen_ = 0;
	int64_t expected_ = -1;
	std::string leftTsPath_, rightTsPath_;
};

// Checks that two readers agree on size and layout; err names both files.
[[nodiscard]] bool checkSameGeometry(const FrameReader &a, const FrameReader &b, std::string *err);

} // namespace mocapi::fw
