// Background model: accumulate the empty scene, then freeze means and tolerances.
#include "dsp/background.hpp"

#include "dsp/classify.hpp"

namespace mocapi::dsp {

namespace {

// Per-pixel accumulator, 12 bytes (see the memory layout in the header).
struct AccPixel {
	uint16_t sumY, sumU, sumV;
	uint8_t minY, maxY, minU, maxU, minV, maxV;
};
static_assert(sizeof(AccPixel) == 12 && sizeof(BackgroundPixel) == 4);

// The accumulators start 4 * w * h bytes into 8-byte aligned memory, so they are
// 4-byte aligned (AccPixel needs 2); via void * to say so to -Wcast-align.
inline AccPixel *accPixels(uint8_t *p) { return static_cast<AccPixel *>(static_cast<void *>(p)); }

void clearAcc(AccPixel *acc, size_t n) {
	for (size_t i = 0; i < n; ++i)
		acc[i] = AccPixel{0, 0, 0, 255, 0, 255, 0, 255, 0};
}

inline void addSample(AccPixel &a, uint8_t y, uint8_t u, uint8_t v) {
	a.sumY = static_cast<uint16_t>(a.sumY + y);
	a.sumU = static_cast<uint16_t>(a.sumU + u);
	a.sumV = static_cast<uint16_t>(a.sumV + v);
	a.minY = y < a.minY ? y : a.minY;
	a.maxY = y > a.maxY ? y : a.maxY;
	a.minU = u < a.minU ? u : a.minU;
	a.maxU = u > a.maxU ? u : a.maxU;
	a.minV = v < a.minV ? v : a.minV;
	a.maxV = v > a.maxV ? v : a.maxV;
}

} // namespace

bool BackgroundModel::init(uint8_t *mem, size_t bytes, int32_t width, int32_t height,
			   const BackgroundConfig &config) {
	*this = BackgroundModel{};
	if (mem == nullptr || width <= 0 || height <= 0 || (reinterpret_cast<uintptr_t>(mem) & 7u) != 0)
		return false;
	if (bytes < backgroundBytes(width, height))
		return false;
	if (config.lumaWeightQ8 < 0 || config.lumaWeightQ8 > 256 || config.threshold < 0 ||
	    config.threshold > 255 || config.noiseGainQ4 < 0 || config.noiseGainQ4 > 255)
		return false;
	const size_t n = size_t(width) * size_t(height);
	model_ = reinterpret_cast<BackgroundPixel *>(mem);
	acc_ = mem + 4 * n;
	width_ = width;
	height_ = height;
	config_ = config;
	reset();
	return true;
}

void BackgroundModel::reset() {
	frames_ = 0;
	ready_ = false;
	if (acc_ != nullptr)
		clearAcc(accPixels(acc_), size_t(width_) * size_t(height_));
}

// Scaling and overflow: at most kMaxBackgroundFrames (255) samples of <= 255 per
// uint16 sum: 65025 < 65536.
bool BackgroundModel::accumulate(const ImageView &frame) {
	if (acc_ == nullptr || frame.width != width_ || frame.height != height_ ||
	    frames_ >= kMaxBackgroundFrames)
		return false;
	AccPixel *acc = accPixels(acc_);
	// Learning runs a handful of times per session: the obvious per-pixel sampler is fine.
	for (int32_t r = 0; r < height_; ++r) {
		AccPixel *a = acc + int64_t{r} * width_;
		for (int32_t c = 0; c < width_; ++c) {
			const Yuv8 p = sampleYuv(frame, c, r);
			addSample(a[c], p.y, p.u, p.v);
		}
	}
	++frames_;
	return true;
}

// Scaling and overflow: mean = (sum + n/2) / n <= 255. spread uses the distance
// measure, <= 255 * 3; noiseGainQ4 * spread <= 255 * 765 < 2^18; tol saturates at 255.
bool BackgroundModel::finish() {
	if (acc_ == nullptr || frames_ == 0)
		return false;
	const AccPixel *acc = accPixels(acc_);
	const size_t n = size_t(width_) * size_t(height_);
	const uint32_t f = static_cast<uint32_t>(frames_);
	for (size_t i = 0; i < n; ++i) {
		const AccPixel &a = acc[i];
		const int32_t spread = ((config_.lumaWeightQ8 * (a.maxY - a.minY)) >> 8) + (a.maxU - a.minU) +
				       (a.maxV - a.minV);
		int32_t tol = config_.threshold + ((config_.noiseGainQ4 * spread) >> 4);
		tol = tol > 255 ? 255 : tol;
		model_[i] = BackgroundPixel{static_cast<uint8_t>((a.sumY + f / 2) / f),
					    static_cast<uint8_t>((a.sumU + f / 2) / f),
					    static_cast<uint8_t>((a.sumV + f / 2) / f), static_cast<uint8_t>(tol)};
	}
	ready_ = true;
	return true;
}

} // namespace mocapi::dsp
