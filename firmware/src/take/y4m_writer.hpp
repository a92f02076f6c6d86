#pragma once
// A minimal YUV4MPEG2 (Y4M) writer for planar 8-bit frames: C422 (I422 planes) or
// C420jpeg (I420 planes). Host-side and tools use (the synthesizer writes takes with it);
// the matching reader is take/y4m.hpp.
//
// File layout written:
//   "YUV4MPEG2 W<w> H<h> F<num>:<den> Ip A1:1 C<422|420jpeg>\n"
//   per frame: "FRAME\n" then Y (w*h), U, V (ceil(w/2) * h for 422, ceil(w/2) * ceil(h/2) for 420).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace mocapi::fw {

enum class Y4mChroma : uint8_t { k422, k420jpeg };

class Y4mWriter {
public:
	Y4mWriter() = default;
	~Y4mWriter();
	Y4mWriter(const Y4mWriter &) = delete;
	Y4mWriter &operator=(const Y4mWriter &) = delete;

	// Creates (truncates) the file and writes the stream header. The file is buffered by one
	// frame (allocated here), so a frame goes out in one or two writes rather than one per
	// few rows: the daemon records while it tracks.
	[[nodiscard]] bool open(const std::string &path, int width, int height, int fpsNum, int fpsDen,
				Y4mChroma chroma);
	// Writes one frame from planes with the given byte strides (>= the plane width).
	[[nodiscard]] bool writeFrame(const uint8_t *y, int strideY, const uint8_t *u, int strideU,
				      const uint8_t *v, int strideV);
	// Flushes and closes; false if any write failed.
	[[nodiscard]] bool close();

	[[nodiscard]] int chromaWidth() const { return (width_ + 1) / 2; }
	[[nodiscard]] int chromaHeight() const { return chroma_ == Y4mChroma::k422 ? height_ : (height_ + 1) / 2; }
	[[nodiscard]] int frames() const { return frames_; }

private:
	std::FILE *file_ = nullptr;
	std::vector<char> buffer_; // the stream's stdio buffer, outliving file_
	int width_ = 0;
	int height_ = 0;
	Y4mChroma chroma_ = Y4mChroma::k422;
	int frames_ = 0;
	bool ok_ = false;
};

// "422" or "420jpeg": the C tag value without the 'C'.
[[nodiscard]] const char *y4mChromaTag(Y4mChroma c);

} // namespace mocapi::fw
