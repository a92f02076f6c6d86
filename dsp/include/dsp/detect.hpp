#pragma once
// One call per camera frame: YUV -> HSV -> background drop -> colour classes ->
// opening then closing -> 8-connected union-find labelling -> two largest blobs
// per class with sub-pixel centroids.
//
// Memory: the caller owns it. detectorBytes(config) gives the size (formula
// below); init() carves it up once; detect() allocates nothing.
// (The owner of this header documents the exact formula beside detectorBytes.)
#include <cstddef>
#include <cstdint>

#include "dsp/image.hpp"

namespace mocapi::dsp {

inline constexpr int kMaxClasses = 8;
inline constexpr int kBlobsPerClass = 2;  // the paper's rule: keep the two largest

// A connected component of one colour class.
struct Blob {
	int32_t cxQ16 = 0;  // centroid x, pixels, q15_16 (pixel centres at integers)
	int32_t cyQ16 = 0;  // centroid y, pixels, q15_16
	uint32_t area = 0;  // pixels
	int16_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // bounding box, inclusive
};

struct ClassBlobs {
	Blob blob[kBlobsPerClass];  // largest first; ties broken by lower (y0, x0)
	uint8_t count = 0;          // 0..2 blobs kept
	uint32_t components = 0;    // components found before keeping the largest
};

// Frame status, bit flags: kOk (0) means every stage ran within capacity.
enum DetectStatusBits : uint32_t {
	kDetectOk = 0,
	kDetectBadInput = 1u << 0,       // view does not match the configured size/format
	kDetectRunOverflow = 1u << 1,    // more runs than capacity: result is partial
	kDetectLabelOverflow = 1u << 2,  // more provisional labels than capacity: partial
	kDetectNoBackground = 1u << 3,   // background requested but not learned yet
};

struct DetectResult {
	ClassBlobs cls[kMaxClasses];
	uint8_t numClasses = 0;
	uint32_t status = kDetectOk;
};

} // namespace mocapi::dsp
