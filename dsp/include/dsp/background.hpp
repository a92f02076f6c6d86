#pragma once
// Background model of the empty scene: per-pixel mean Y, U, V over one or more
// frames plus a per-pixel tolerance that widens with the noise seen while learning.
// A pixel of a later frame is background when its colour is within that tolerance
// of the stored mean; classify.hpp drops such pixels from every colour class.
//
// Distance (integer "distance units"), per pixel, against the stored mean:
//   d = ((lumaWeightQ8 * |dY|) >> 8) + |dU| + |dV|
// Luma is down-weighted (default 1/4) because the actor's shadows on the
// background change luma a lot but chroma little (a grey wall stays at U = V = 128
// when shaded), whereas a saturated marker in front of the wall moves chroma by
// 40..100 codes. Shading of a strongly coloured background does shrink its chroma
// toward 128 and may then count as foreground; the colour classes still gate it.
//
// Tolerance, fixed at finish(): spread = the same distance measure applied to the
// per-channel range (max - min) seen over the learning frames, and
//   tol = min(255, threshold + ((noiseGainQ4 * spread) >> 4)).
// Foreground iff d > tol. A model that is not finished (or not initialised) calls
// every pixel foreground, i.e. drops nothing.
//
// Chroma is stored per pixel (the subsampled chroma sample of that pixel), so the
// model works for every PixelFormat of image.hpp.
//
// Exposure and white balance (compensate(), when BackgroundConfig::trackGain): webcams'
// auto exposure and auto white balance hunt, which scales each of R', G', B' (gamma
// encoded) of every pixel by a common gain; a saturated backdrop then drifts from its
// stored colour by more than the tolerance, and a backdrop region of a marker's colour
// turns into a ghost marker. Per frame, the three gains are the medians, over a sparse
// grid of pixels, of frame R' / stored R' (and G', B'; ratios outside 0.75..1.25 are the
// actor or a shadow and ignored), and the stored means are replaced by the learned means
// with those gains applied. At unit gains the model is exactly the learned one.
//
// Memory (caller-owned, 8-byte aligned): backgroundBytes(w, h) = 20 * w * h bytes rounded
// up to a multiple of 8:
//   4 * w * h  the model, BackgroundPixel {y, u, v, tol} per pixel (what the test reads)
//   4 * w * h  the learned model at unit gains, BackgroundPixel per pixel
//   12 * w * h the accumulators, {sumY, sumU, sumV: uint16; minY, maxY, minU, maxU,
//              minV, maxV: uint8} per pixel (at most kMaxBackgroundFrames frames)
#include <cstddef>
#include <cstdint>

#include "dsp/image.hpp"

namespace mocapi::dsp {

inline constexpr int32_t kMaxBackgroundFrames = 255;  // 255 * 255 fits the uint16 sums

struct BackgroundConfig {
	int32_t lumaWeightQ8 = 64;  // weight of |dY|, q0_8 (64 = 0.25); 0..256
	int32_t threshold = 20;     // base tolerance, distance units; 0..255
	// Tolerance per unit of learning spread, q4_4 (16 = 1.0); 0..255. The spread is a
	// range (max - min over the frames), already about 4 sigma of the sensor noise.
	int32_t noiseGainQ4 = 16;
	// Follow the camera's exposure and white balance gains per frame (compensate()).
	bool trackGain = true;
	// Base tolerance where the stored scene itself has a marker's colour (Detector applies
	// it through setTolerance(); 0..255): a ball in front of a backdrop region of nearly its
	// own colour differs from it mostly by its shading, which the luma-weighted distance
	// sees only faintly. Used when below threshold.
	int32_t markerThreshold = 12;
};

// Grid step (pixels, both axes) of the samples that estimate the gains: 4800 samples at 640x480.
inline constexpr int32_t kGainSampleStep = 8;
// Gains are q8 (256 = 1.0), estimated within kGainMinQ8 .. kGainMaxQ8 (0.75 .. 1.25).
inline constexpr int32_t kGainMinQ8 = 192;
inline constexpr int32_t kGainMaxQ8 = 320;
// A channel's gain needs this many samples in range (with a stored value >= 32), else 1.0.
inline constexpr int32_t kGainMinSamples = 64;

struct BackgroundPixel {
	uint8_t y = 0;
	uint8_t u = 0;
	uint8_t v = 0;
	uint8_t tol = 0;  // foreground iff distance > tol
};

[[nodiscard]] constexpr size_t backgroundBytes(int32_t width, int32_t height) {
	return width > 0 && height > 0 ? (size_t{20} * size_t(width) * size_t(height) + 7) & ~size_t{7} : 0;
}

// Scaling and overflow: |dY|, |dU|, |dV| <= 255 and lumaWeightQ8 <= 256, so
// d <= 255 * 3 fits easily in int32.
[[nodiscard]] constexpr int32_t backgroundDistance(const BackgroundPixel &bg, int32_t lumaWeightQ8,
						   int32_t y, int32_t u, int32_t v) {
	const int32_t dy = y > bg.y ? y - bg.y : bg.y - y;
	const int32_t du = u > bg.u ? u - bg.u : bg.u - u;
	const int32_t dv = v > bg.v ? v - bg.v : bg.v - v;
	return ((lumaWeightQ8 * dy) >> 8) + du + dv;
}

class BackgroundModel {
public:
	// Carves mem (backgroundBytes(width, height) bytes, 8-byte aligned) and clears
	// the accumulators. False on a null/misaligned/short buffer, bad size or config.
	[[nodiscard]] bool init(uint8_t *mem, size_t bytes, int32_t width, int32_t height,
				const BackgroundConfig &config = {});
	// Forgets every accumulated frame and the finished model (memory kept).
	void reset();
	// Adds one frame of the empty scene (any PixelFormat; size must match). False if
	// the view does not match, the model is not initialised or kMaxBackgroundFrames
	// frames were already added. May be called again after finish() to refine.
	[[nodiscard]] bool accumulate(const ImageView &frame);
	// Computes the means and tolerances from the frames so far. False if none.
	[[nodiscard]] bool finish();
	// With config().trackGain and a finished model: estimates the R', G', B' gains of
	// frame against the learned model and applies them to the stored means (header
	// comment). Returns whether the model changed. Same size and format rules as
	// accumulate(); allocates nothing.
	bool compensate(const ImageView &frame);
	// Sets pixel (col, row)'s tolerance (learned and current model); valid when ready().
	void setTolerance(int32_t col, int32_t rowIndex, uint8_t tol) {
		const int64_t i = int64_t{rowIndex} * width_ + col;
		base_[i].tol = tol;
		model_[i].tol = tol;
	}
	// The learned model row y at unit gains (width() entries); valid only when ready().
	[[nodiscard]] const BackgroundPixel *learnedRow(int32_t y) const {
		return base_ + int64_t{y} * width_;
	}
	// Counts finish() calls: a user of the model sees when it was re-learned.
	[[nodiscard]] uint32_t generation() const { return generation_; }
	// The gains compensate() applied last, q8 (256 = 1.0): R', G', B'.
	[[nodiscard]] int32_t gainQ8(int32_t channel) const { return gainQ8_[channel]; }

	[[nodiscard]] bool ready() const { return ready_; }
	[[nodiscard]] int32_t frames() const { return frames_; }
	[[nodiscard]] int32_t width() const { return width_; }
	[[nodiscard]] int32_t height() const { return height_; }
	[[nodiscard]] const BackgroundConfig &config() const { return config_; }

	// Model row y (width() entries); valid only when ready().
	[[nodiscard]] const BackgroundPixel *row(int32_t y) const {
		return model_ + int64_t{y} * width_;
	}
	// True when (y, u, v) at pixel (col, row) differs from the background; always
	// true when the model is not ready.
	[[nodiscard]] bool isForeground(int32_t col, int32_t rowIndex, uint8_t y, uint8_t u,
					uint8_t v) const {
		if (!ready_)
			return true;
		const BackgroundPixel &p = row(rowIndex)[col];
		return backgroundDistance(p, config_.lumaWeightQ8, y, u, v) > p.tol;
	}

private:
	void applyGains();

	BackgroundPixel *model_ = nullptr;
	BackgroundPixel *base_ = nullptr;  // learned model at unit gains
	uint8_t *acc_ = nullptr;  // 12 bytes per pixel, layout above
	int32_t gainQ8_[3] = {256, 256, 256};
	uint32_t generation_ = 0;
	int32_t width_ = 0;
	int32_t height_ = 0;
	int32_t frames_ = 0;
	bool ready_ = false;
	BackgroundConfig config_{};
};

} // namespace mocapi::dsp
