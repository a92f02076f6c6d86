#pragma once
// 8-connected component labelling of a bit plane by union-find over runs,
// keeping the two largest ball-like components (the paper's rule of the two
// largest, blind to thin strokes) with sub-pixel centroids.
//
// Algorithm: one raster pass. The runs (maximal horizontal stretches of set
// pixels) of each row are read straight from the bit words with count-trailing-
// zeros. A run joins every run of the previous row that overlaps it or touches
// it diagonally (prev.x0 <= cur.x1 + 1 and prev.x1 >= cur.x0 - 1); a run with no
// such neighbour gets a fresh provisional label. Labels are merged with
// union-find (path halving, the smaller label becomes the root, so parent[i] <= i
// and one forward pass resolves every label). Area, bounding box and first
// moments are accumulated per provisional label as runs arrive and folded into
// the roots at the end; only two rows of runs are kept.
//
// Output per plane (ClassBlobs below): components with area >= minArea
// are counted in `components`; the two with the largest ball-like area are kept,
// first the larger: min(area, 2.55 t^2) with t = area / (longer bbox side), the mean
// thickness. A disc keeps its area (its bound is twice its area), a thin stroke (the
// mixed pixels along a dark sleeve in front of a marker-coloured backdrop, a coloured
// edge) about 2.55 w^2 for width w whatever its length, so strokes do not push balls
// out. Ties by larger area, then lower (y0, x0), then raster order of the first pixel.
// Centroid: cxQ16 = round(sumX * 2^16 / area), same for y (pixel centres at
// integer coordinates, see image.hpp).
//
// Capacities (start-up constants):
//  - maxLabels: provisional labels per plane per frame. When a run needs a fresh
//    label and none is left, that run is dropped (not counted anywhere) and
//    the warning kWarnLabelOverflow is returned (status.hpp). Components already labelled stay exact
//    unless a dropped run was part of them; nothing is written out of bounds.
//  - maxRuns: runs per plane per frame, a bound on work for pathological (noise)
//    frames. Labelling stops after the row in which the running count exceeds
//    it (that row is still labelled, the rows below are ignored) and
//    the warning kWarnRunOverflow is returned. Run storage itself is sized from the width
//    (a row holds at most ceil(width / 2) runs), so it can never overflow.
//
// Memory (caller-owned, any alignment):
//   labellerBytes = 36 * maxLabels                  (parent u32 + 32-byte stats)
//                 + 24 * ((width + 1) / 2)          (two rows of 12-byte runs)
//                 + 8                               (alignment slack)
//
// Scaling and overflow: area <= width * height < 2^31 for width, height <= 32767;
// sumX, sumY < area * 32767 < 2^46 in uint64; sumX * 2^16 < 2^62 fits int64 for
// the rounding division.
#include <cstddef>
#include <cstdint>

#include "dsp/bitplane.hpp"
#include "dsp/blob.hpp"
#include "dsp/status.hpp"

namespace mocapi::dsp {

// The per-plane result (ClassBlobs, Blob) is defined in blob.hpp.

// The product's speck bound (DetectConfig::minBlobArea, mocapi.conf [detect] min_area).
inline constexpr uint32_t kMinBlobArea = 12;

struct LabelConfig {
	int32_t width = 0;
	int32_t height = 0;
	int32_t maxLabels = 4096;
	int32_t maxRuns = 65536;
	uint32_t minArea = kMinBlobArea;  // components smaller than this are specks, ignored
};

[[nodiscard]] constexpr size_t labellerBytes(const LabelConfig &c)
{
	return 36 * size_t(c.maxLabels) + 24 * size_t((c.width + 1) / 2) + 8;
}

// Per provisional label; folded into the root at the end of the frame.
struct LabelStats {
	uint64_t sumX;
	uint64_t sumY;
	uint32_t area;
	int16_t x0, y0, x1, y1;
};

class Labeller {
public:
	// Carves `mem`. Errors: kErrConfig (sizes <= 0 or > 32767, maxLabels < 1,
	// maxRuns < 1), kErrMemory (mem null or bytes < labellerBytes(config)).
	[[nodiscard]] Status init(const LabelConfig &config, uint8_t *mem, size_t bytes);

	// Labels `plane` (width and height as configured) into *out. Error kErrInput if the
	// plane size differs or init failed (*out empty); warnings kWarnRunOverflow,
	// kWarnLabelOverflow (capacities above: *out partial).
	[[nodiscard]] Status label(const BitPlane &plane, ClassBlobs *out);

	[[nodiscard]] const LabelConfig &config() const { return config_; }

	// After label(): calls f(const LabelStats &) for every component with
	// area >= minArea, in raster order of each component's first pixel.
	// For tests and diagnostics.
	template<typename F>
	void forEachComponent(F &&f) const
	{
		for (uint32_t i = 0; i < numLabels_; i++)
			if (parent_[i] == i && stats_[i].area >= config_.minArea)
				f(stats_[i]);
	}

	// After label(): true when a component other than `blob` (any area, specks included)
	// has a bounding box overlapping blob's box. Outline scans of the box (rim.hpp) would
	// mix its pixels in.
	[[nodiscard]] bool otherBoxOverlaps(const Blob &blob) const;

private:
	struct Run {
		int32_t x0;
		int32_t x1;
		uint32_t label;  // kNoLabel if dropped
	};

	uint32_t find(uint32_t a);
	void unite(uint32_t a, uint32_t b);

	LabelConfig config_{};
	LabelStats *stats_ = nullptr;
	uint32_t *parent_ = nullptr;
	Run *runsA_ = nullptr;
	Run *runsB_ = nullptr;
	uint32_t numLabels_ = 0;
	bool ready_ = false;
};

} // namespace mocapi::dsp
