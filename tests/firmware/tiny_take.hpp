#pragma once
// A tiny synthetic take written directly (no synthesizer needed): two pinhole cameras,
// six flat-coloured discs on a textured grey background, Y4M bytes written by hand.
#include <cstdint>
#include <string>
#include <vector>

#include "support/files.hpp" // readFile, writeFile: the helpers of every tiny-take test

namespace mocapi::test {

struct TinyTakeOptions {
	int width = 320;
	int height = 240;
	int frames = 12;
	int bgFrames = 3;
	bool chroma420 = false;	 // C420jpeg instead of C422
	bool timestamps = false; // write left.ts/right.ts (33 ms + jitter)
};

// Creates dir (removing what was there) with every file of the take contract.
void writeTinyTake(const std::string &dir, const TinyTakeOptions &opt = {});

// The frame bytes of the Y4M frames (planes only), as written for view 0/1, frame k.
std::vector<uint8_t> tinyFramePlanes(const TinyTakeOptions &opt, int view, int k, bool background);

// Where the centre of marker m (dsp::Marker order) of frame k is drawn in view 0/1, px.
void tinyMarkerPixel(const TinyTakeOptions &opt, int view, int k, int m, double *u, double *v);

// The mocapi.conf written into tiny takes.
std::string tinyConfig();

// "YUV4MPEG2 W.. H.. F30:1 Ip A1:1 C..\n"
std::string y4mHeader(int w, int h, const char *chroma);

} // namespace mocapi::test
