#pragma once
// What detection hands the tracker: per colour class the kept blobs (Blob, ClassBlobs) and,
// per camera frame, every class with the Status of the call that made them (DetectResult).
// The labeller (label.hpp) fills ClassBlobs, the Detector (detect.hpp) the rims, outlines and
// DetectResult; the tracker (tracker.hpp) reads them and includes only this header.
//
// Memory (every target): sizeof(Blob) = 20 + sizeof(RimCircle) 24 + sizeof(RimOutlineKept) 162
// + 2 padding = 208; sizeof(ClassBlobs) = kBlobsPerClass Blobs + 8 = 424; sizeof(DetectResult)
// = kMaxClasses ClassBlobs + 8 = 3400 (static_assert'ed in detect.cpp).
#include <cstdint>

#include "dsp/rim.hpp"
#include "dsp/status.hpp"

namespace mocapi::dsp {

inline constexpr int kBlobsPerClass = 2;  // the paper's rule: keep the two largest
inline constexpr int kMaxClasses = 8;     // colour classes a Detector handles

// A connected component of one colour class.
struct Blob {
	int32_t cxQ16 = 0;  // centroid x, pixels, q15_16 (pixel centres at integers)
	int32_t cyQ16 = 0;  // centroid y, pixels, q15_16
	uint32_t area = 0;  // pixels
	int16_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // bounding box, inclusive
	RimCircle rim;      // circle fitted to the outline (rim.hpp), by the Detector; r 0 = none
	RimOutlineKept outline;  // a sample of the outline points (rim.hpp), by the Detector
};

struct ClassBlobs {
	Blob blob[kBlobsPerClass];  // largest first; ties broken by lower (y0, x0)
	uint8_t count = 0;          // 0..2 blobs kept
	uint32_t components = 0;    // components found before keeping the largest
};

// One camera frame's detection: classes 0 .. numClasses - 1 and what detect() returned (an
// error: the blobs are empty and must not be used; warnings: partial, usable).
struct DetectResult {
	ClassBlobs cls[kMaxClasses];
	uint8_t numClasses = 0;
	Status status;
};

} // namespace mocapi::dsp
