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
//   tol = min(127, threshold + ((noiseGainQ4 * spread) >> 4)).
// Foreground iff d > tol. A model that is not finished (or not initialised) calls
// every pixel foreground, i.e. drops nothing.
//
// Marker-coloured scene (setMarkerColours(), which Detector does with its class table):
// where a pixel's learned colour itself falls in a marker class, a marker in front of it
// has nearly the scene's chroma and differs mostly by its shading (a ball against a flat
// patch of its colour: luma -50..+10 codes, chroma within a few), which the luma-weighted
// sum hardly sees. There a luma change alone also counts:
//   markerDistance = (markerLumaWeightQ8 * |dY|) >> 8,
// foreground iff d > tol or markerDistance > tol, with
//   tol = min(127, markerThreshold + ((markerNoiseGainQ4 * spread) >> 4)),
//   spread = max(the spread above, (markerLumaWeightQ8 * luma range) >> 8),
// so the luma test stays relative to the pixel's own luma noise. Luma is tested apart from
// chroma, not summed with it: along a limb's edge an MJPEG frame rings in luma and chroma
// at once by 5..15 codes each, a ball's shaded part is 30..50 codes darker in luma alone.
// A limb's edge over the region mixes its dark into luma at full resolution while the
// subsampled, compressed chroma keeps the region's: a stroke of "darker region" pixels,
// often longer than a ball. So a pixel that differs in luma alone counts only when no
// pixel kMarkerEdgeStep away (4-neighbourhood) is darker than it by more than
// markerEdgeLuma (besideDarker()): a ball's own shading changes far less over 2 px, and
// where a ball touches a dark sleeve it loses only that rim.
// With markerLumaWeightQ8 = lumaWeightQ8 this is the plain test with its own tolerance.
// The pixel is flagged by bit 7 of its tolerance byte (kBackgroundMarkerBit; the
// tolerance itself is bits 0..6). A shadow over such a region shades it the same way and
// then passes too: labelling's ball shape test and the tracker's gates (blob size against
// depth) have to reject those.
//
// Chroma is stored once per horizontal pixel pair: every PixelFormat of image.hpp gives
// pixels 2k and 2k + 1 of a row the same chroma sample (4:2:2 and 4:2:0), so their
// learned U, V means and ranges are the same numbers and one copy of each is exact.
//
// Exposure and white balance (compensate(), when BackgroundConfig::trackGain): webcams'
// auto exposure and auto white balance hunt, which scales each of R', G', B' (gamma
// encoded) of every pixel by a common gain; a saturated backdrop then drifts from its
// stored colour by more than the tolerance, and a backdrop region of a marker's colour
// turns into a ghost marker. Per frame, the three gains are the medians, over a sparse
// grid of pixels, of frame R' / stored R' (and G', B'; ratios outside 0.75..1.25 are the
// actor or a shadow and ignored). The model a pixel is tested against is the learned mean
// with those gains applied (current(): the YUV of (gain - 1) * R'G'B' added to it), worked
// out only for the pixels that are tested, never stored; at unit gains it is exactly the
// learned one.
//
// Memory (caller-owned, 8-byte aligned), with P = (w + 1) / 2 chroma pairs per row:
//   backgroundModelBytes(w, h) = 2 * w * h + 2 * P * h, rounded up to a multiple of 8
//     (3 * w * h for even w: 3 bytes a pixel), what tracking keeps and reads:
//     w * h   mean Y per pixel
//     w * h   tolerance per pixel (foreground iff distance > tol; noise-widened, with
//             its own rule where the scene has a marker's colour; bit 7 flags those)
//     2 * P * h  mean U, V per pixel pair (u at byte 2k, v at 2k + 1 of a row)
//   backgroundLearnBytes(w, h) = 4 * w * h + 8 * P * h, rounded up to a multiple of 8
//     (8 bytes a pixel), the accumulators, needed only while frames are being added:
//     {sumY: uint16; minY, maxY: uint8} per pixel and {sumU, sumV: uint16; minU, maxU,
//     minV, maxV: uint8} per pixel pair (at most kMaxBackgroundFrames frames)
//   backgroundBytes(w, h) = the sum of both: a model that can always learn.
// init() with backgroundBytes keeps the accumulators after the model; with
// backgroundModelBytes alone, learning needs attachLearning() (memory the caller may
// release after finish(), detachLearning()).
#include <cstddef>
#include <cstdint>

#include "dsp/image.hpp"
#include "dsp/status.hpp"

namespace mocapi::dsp {

struct ClassTableQ;  // classify.hpp

inline constexpr int32_t kMaxBackgroundFrames = 255;  // 255 * 255 fits the uint16 sums

struct BackgroundConfig {
	int32_t width = 0;   // image size, 1..32767 (a Detector sets both from DetectConfig)
	int32_t height = 0;
	int32_t lumaWeightQ8 = 64;  // weight of |dY|, q0_8 (64 = 0.25); 0..256
	int32_t threshold = 20;     // base tolerance, distance units; 0..255
	// Tolerance per unit of learning spread, q4_4 (32 = 2.0); 0..255. The spread is a
	// range (max - min over the frames), already about 4 sigma of the sensor noise.
	int32_t noiseGainQ4 = 32;
	// Follow the camera's exposure and white balance gains per frame (compensate()).
	bool trackGain = true;
	// Where the stored scene itself has a marker's colour (setMarkerColours(); header
	// comment): base tolerance (0..127), weight of |dY| (q0_8, 0..256) and tolerance per
	// unit of spread (q4_4, 0..255).
	int32_t markerThreshold = 20;
	int32_t markerLumaWeightQ8 = 256;
	int32_t markerNoiseGainQ4 = 32;
	// A pixel there that differs in luma alone stays background when the pixel
	// kMarkerEdgeStep away to its left, right, top or bottom is darker than it by more than
	// this (codes, 0..255; 255 never): it is then the mixed edge of a dark limb or the
	// ringing beside it, not a ball (header comment).
	int32_t markerEdgeLuma = 32;
};

inline constexpr int32_t kMarkerEdgeStep = 2;

// Tolerance byte: bits 0..6 the tolerance, bit 7 set where the scene is marker-coloured.
inline constexpr uint8_t kBackgroundMarkerBit = 0x80;
inline constexpr uint8_t kBackgroundTolMask = 0x7F;

// Grid step (pixels, both axes) of the samples that estimate the gains: 4800 samples at 640x480.
inline constexpr int32_t kGainSampleStep = 8;
// Gains are q8 (256 = 1.0), estimated within kGainMinQ8 .. kGainMaxQ8 (0.75 .. 1.25).
inline constexpr int32_t kGainMinQ8 = 192;
inline constexpr int32_t kGainMaxQ8 = 320;
// A channel's gain needs this many samples in range (with a stored value >= 32), else 1.0.
inline constexpr int32_t kGainMinSamples = 64;

// A kernel that adds one packed 4:2:2 row's gain samples to the histograms of compensate()
// and returns how many it took (gain_samples.hpp).
using GainRowFn = int32_t (*)(const uint8_t *fy, const uint8_t *fu, const uint8_t *fv, const uint8_t *by,
			      const uint8_t *buv, int32_t width, int32_t *hist);

struct BackgroundPixel {
	uint8_t y = 0;
	uint8_t u = 0;
	uint8_t v = 0;
	uint8_t tol = 0;  // tolerance byte: foreground iff distance > (tol & kBackgroundTolMask)
};

[[nodiscard]] constexpr size_t backgroundModelBytes(int32_t width, int32_t height) {
	return width > 0 && height > 0
		       ? (size_t{2} * size_t(width) * size_t(height) + size_t{2} * size_t((width + 1) / 2) * size_t(height) + 7) &
			     ~size_t{7}
		       : 0;
}
[[nodiscard]] constexpr size_t backgroundLearnBytes(int32_t width, int32_t height) {
	return width > 0 && height > 0
		       ? (size_t{4} * size_t(width) * size_t(height) + size_t{8} * size_t((width + 1) / 2) * size_t(height) + 7) &
			     ~size_t{7}
		       : 0;
}
[[nodiscard]] constexpr size_t backgroundBytes(int32_t width, int32_t height) {
	return backgroundModelBytes(width, height) + backgroundLearnBytes(width, height);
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

// The test of one pixel against its model pixel (header comment): kBackgroundSame when
// distance and (where the tolerance byte flags a marker-coloured scene) markerDistance are
// within the tolerance, kBackgroundDiffers when distance exceeds it, kBackgroundLumaAlone
// when only markerDistance does (foreground unless BackgroundModel::besideDarker()).
// Weights 0..256; bounds as backgroundDistance.
inline constexpr int32_t kBackgroundSame = 0;
inline constexpr int32_t kBackgroundDiffers = 1;
inline constexpr int32_t kBackgroundLumaAlone = 2;
[[nodiscard]] constexpr int32_t backgroundVerdict(const BackgroundPixel &bg, int32_t lumaWeightQ8,
						  int32_t markerLumaWeightQ8, int32_t y, int32_t u, int32_t v) {
	const int32_t dy = y > bg.y ? y - bg.y : bg.y - y;
	const int32_t du = u > bg.u ? u - bg.u : bg.u - u;
	const int32_t dv = v > bg.v ? v - bg.v : bg.v - v;
	const int32_t tol = bg.tol & kBackgroundTolMask;
	if (((lumaWeightQ8 * dy) >> 8) + du + dv > tol)
		return kBackgroundDiffers;
	return (bg.tol & kBackgroundMarkerBit) != 0 && ((markerLumaWeightQ8 * dy) >> 8) > tol ? kBackgroundLumaAlone
												: kBackgroundSame;
}

class BackgroundModel {
public:
	// Carves mem (8-byte aligned): at least backgroundModelBytes(width, height) of the
	// config's size for the model; with backgroundBytes(width, height) the accumulators
	// follow it, so the model can learn at once, else learning waits for attachLearning().
	// Clears the accumulators. Errors (status.hpp): kErrConfig (a size < 1, a config value
	// outside its range), kErrMemory (a null, misaligned or short buffer).
	[[nodiscard]] Status init(const BackgroundConfig &config, uint8_t *mem, size_t bytes);
	// Forgets every accumulated frame and the finished model (memory kept).
	void reset();
	// Gives the model accumulators (backgroundLearnBytes(width(), height()) bytes, 8-byte
	// aligned, caller-owned) and starts learning afresh: no frame added yet; the finished
	// model, if any, stays in use until the next finish(). Errors: kErrMemory (a null,
	// misaligned or short buffer), kErrInput (an uninitialised model).
	[[nodiscard]] Status attachLearning(uint8_t *mem, size_t bytes);
	// Drops the accumulators (the caller may free them); accumulate() fails until the
	// next attachLearning(). The finished model stays.
	void detachLearning() { acc_ = nullptr; }
	[[nodiscard]] bool canLearn() const { return acc_ != nullptr; }
	// Adds one frame of the empty scene (any PixelFormat; size must match). Errors:
	// kErrInput (the view does not match, or the model has no accumulators), kErrFull
	// (kMaxBackgroundFrames frames were already added). May be called again after finish()
	// to refine.
	[[nodiscard]] Status accumulate(const ImageView &frame);
	// Computes the means and tolerances from the frames so far. Error kErrInput if none
	// (or no accumulators).
	[[nodiscard]] Status finish();
	// With config().trackGain and a finished model: estimates the R', G', B' gains of
	// frame against the learned model and keeps them for current() (header comment).
	// Returns whether the gains changed. Same size and format rules as accumulate();
	// allocates nothing and touches only the sparse grid of pixels.
	// packedRow samples rows of packed 4:2:2 (gain_samples.hpp; null: the portable kernel).
	bool compensate(const ImageView &frame, GainRowFn packedRow = nullptr);
	// The marker classes whose colour in the learned scene gets the marker test (header
	// comment) from the next finish() on; null (the default) for none. The table must
	// outlive the model's finish() calls.
	void setMarkerColours(const ClassTableQ *table) { markerTable_ = table; }
	// Counts finish() calls: a user of the model sees when it was re-learned.
	[[nodiscard]] uint32_t generation() const { return generation_; }
	// The gains compensate() found last, q8 (256 = 1.0): R', G', B'.
	[[nodiscard]] int32_t gainQ8(int32_t channel) const { return gainQ8_[channel]; }
	// True while every gain is 1.0: current() is then the learned pixel itself.
	[[nodiscard]] bool unitGains() const { return unitGains_; }

	[[nodiscard]] bool ready() const { return ready_; }
	[[nodiscard]] int32_t frames() const { return frames_; }
	[[nodiscard]] int32_t width() const { return width_; }
	[[nodiscard]] int32_t height() const { return height_; }
	[[nodiscard]] const BackgroundConfig &config() const { return config_; }

	// The stored model, row y (valid only when ready()): mean Y and tolerance byte per pixel
	// (width() entries), mean U, V per pixel pair (u of pixel x at chromaRow(y)[x & ~1],
	// v at [(x & ~1) + 1]).
	[[nodiscard]] const uint8_t *meanYRow(int32_t y) const { return y_ + int64_t{y} * width_; }
	[[nodiscard]] const uint8_t *tolRow(int32_t y) const { return tol_ + int64_t{y} * width_; }
	[[nodiscard]] const uint8_t *chromaRow(int32_t y) const { return uv_ + int64_t{y} * chromaStride_; }
	// The learned pixel (col, row) at unit gains; valid only when ready().
	[[nodiscard]] BackgroundPixel learnedAt(int32_t col, int32_t rowIndex) const {
		const int64_t i = int64_t{rowIndex} * width_ + col;
		const uint8_t *c = uv_ + int64_t{rowIndex} * chromaStride_ + (col & ~int32_t{1});
		return BackgroundPixel{y_[i], c[0], c[1], tol_[i]};
	}
	// A learned pixel with the current gains applied (header comment); valid when ready().
	// Scaling and overflow: |R'| < 2^9, |gain - 256| <= 64, so |dR| < 2^15 (q8); the YUV rows'
	// q8 coefficients sum below 2^8 in magnitude, so every sum is < 2^23 before the >> 16.
	[[nodiscard]] BackgroundPixel current(BackgroundPixel b) const {
		if (unitGains_)
			return b;
		const int32_t c = b.y - 16, d = b.u - 128, e = b.v - 128;
		const int32_t dr = ((298 * c + 409 * e + 128) >> 8) * gainD_[0];
		const int32_t dg = ((298 * c - 100 * d - 208 * e + 128) >> 8) * gainD_[1];
		const int32_t db = ((298 * c + 516 * d + 128) >> 8) * gainD_[2];
		const int32_t dy = (66 * dr + 129 * dg + 25 * db + 32768) >> 16;
		const int32_t du = (-38 * dr - 74 * dg + 112 * db + 32768) >> 16;
		const int32_t dv = (112 * dr - 94 * dg - 18 * db + 32768) >> 16;
		return BackgroundPixel{clamp8(b.y + dy), clamp8(b.u + du), clamp8(b.v + dv), b.tol};
	}
	// The model pixel (col, row) tested against (current gains); valid when ready().
	[[nodiscard]] BackgroundPixel at(int32_t col, int32_t rowIndex) const {
		return current(learnedAt(col, rowIndex));
	}
	// True when pixel (col, row) of frame, whose colour is (y, u, v), differs from the
	// background; always true when the model is not ready. Without a frame a pixel that
	// differs in luma alone counts as foreground (no neighbours to look at).
	[[nodiscard]] bool isForeground(int32_t col, int32_t rowIndex, uint8_t y, uint8_t u, uint8_t v,
					const ImageView *frame = nullptr) const {
		if (!ready_)
			return true;
		const int32_t k = backgroundVerdict(at(col, rowIndex), config_.lumaWeightQ8, config_.markerLumaWeightQ8, y, u, v);
		return k == kBackgroundDiffers ||
		       (k == kBackgroundLumaAlone && (frame == nullptr || !besideDarker(*frame, col, rowIndex, y)));
	}
	// True when a pixel kMarkerEdgeStep away from (col, row) of frame (left, right, top or
	// bottom, inside the image) has a luma below y - config().markerEdgeLuma: the test a
	// pixel that differs in luma alone must fail to count as foreground. Reads four pixels.
	[[nodiscard]] bool besideDarker(const ImageView &frame, int32_t col, int32_t rowIndex, int32_t y) const;

private:
	static constexpr uint8_t clamp8(int32_t x) {
		return static_cast<uint8_t>(x < 0 ? 0 : x > 255 ? 255 : x);
	}
	void clearAccumulators();

	uint8_t *y_ = nullptr;    // mean Y per pixel
	uint8_t *tol_ = nullptr;  // tolerance per pixel
	uint8_t *uv_ = nullptr;   // mean U, V per pixel pair
	uint8_t *acc_ = nullptr;  // accumulators (layout above), or none
	const ClassTableQ *markerTable_ = nullptr;  // marker-coloured scene test, or none
	int32_t chromaStride_ = 0;  // 2 * pairs per row
	int32_t gainQ8_[3] = {256, 256, 256};
	int32_t gainD_[3] = {0, 0, 0};  // gainQ8_ - 256
	bool unitGains_ = true;
	uint32_t generation_ = 0;
	int32_t width_ = 0;
	int32_t height_ = 0;
	int32_t frames_ = 0;
	bool ready_ = false;
	BackgroundConfig config_{};
};

} // namespace mocapi::dsp
