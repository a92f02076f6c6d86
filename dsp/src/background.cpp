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

// The accumulators start 8 * w * h bytes into 8-byte aligned memory, so they are
// 8-byte aligned (AccPixel needs 2); via void * to say so to -Wcast-align.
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

// Gamma-encoded R', G', B' of a limited-range BT.601 YUV triple, not clamped (a linear
// map, so that gains on R', G', B' map back to YUV exactly). Scaling: q8 coefficients,
// |298 * 239| + |516 * 127| < 2^18; results within about -230..+500.
struct Rgb16 {
	int32_t r, g, b;
};
inline Rgb16 rgbOf(int32_t y, int32_t u, int32_t v) {
	const int32_t c = y - 16, d = u - 128, e = v - 128;
	return {(298 * c + 409 * e + 128) >> 8, (298 * c - 100 * d - 208 * e + 128) >> 8,
		(298 * c + 516 * d + 128) >> 8};
}

inline uint8_t clamp8(int32_t x) { return static_cast<uint8_t>(x < 0 ? 0 : x > 255 ? 255 : x); }

constexpr int32_t kGainBins = kGainMaxQ8 - kGainMinQ8;

} // namespace

bool BackgroundModel::init(uint8_t *mem, size_t bytes, int32_t width, int32_t height,
			   const BackgroundConfig &config) {
	*this = BackgroundModel{};
	if (mem == nullptr || width <= 0 || height <= 0 || (reinterpret_cast<uintptr_t>(mem) & 7u) != 0)
		return false;
	if (bytes < backgroundBytes(width, height))
		return false;
	if (config.lumaWeightQ8 < 0 || config.lumaWeightQ8 > 256 || config.threshold < 0 ||
	    config.threshold > 255 || config.noiseGainQ4 < 0 || config.noiseGainQ4 > 255 ||
	    config.markerThreshold < 0 || config.markerThreshold > 255)
		return false;
	const size_t n = size_t(width) * size_t(height);
	model_ = reinterpret_cast<BackgroundPixel *>(mem);
	base_ = reinterpret_cast<BackgroundPixel *>(mem + 4 * n);
	acc_ = mem + 8 * n;
	width_ = width;
	height_ = height;
	config_ = config;
	reset();
	return true;
}

void BackgroundModel::reset() {
	frames_ = 0;
	ready_ = false;
	gainQ8_[0] = gainQ8_[1] = gainQ8_[2] = 256;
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
		base_[i] = BackgroundPixel{static_cast<uint8_t>((a.sumY + f / 2) / f),
					   static_cast<uint8_t>((a.sumU + f / 2) / f),
					   static_cast<uint8_t>((a.sumV + f / 2) / f), static_cast<uint8_t>(tol)};
		model_[i] = base_[i];
	}
	gainQ8_[0] = gainQ8_[1] = gainQ8_[2] = 256;
	++generation_;
	ready_ = true;
	return true;
}

// Scaling and overflow: ratios (value << 8) / stored with |value| < 2^10 and stored >= 32
// fit easily; the histogram counts at most 4800 samples per bin of 32-bit counters (a
// 640x480 frame at kGainSampleStep 8; any size fits int32).
bool BackgroundModel::compensate(const ImageView &frame) {
	if (!ready_ || !config_.trackGain || frame.width != width_ || frame.height != height_)
		return false;
	int32_t hist[3][kGainBins] = {};
	int32_t total[3] = {0, 0, 0};
	constexpr int32_t kMinStored = 32;  // darker stored values give coarse ratios
	for (int32_t r = kGainSampleStep / 2; r < height_; r += kGainSampleStep) {
		const BackgroundPixel *b = base_ + int64_t{r} * width_;
		for (int32_t c = kGainSampleStep / 2; c < width_; c += kGainSampleStep) {
			const Yuv8 p = sampleYuv(frame, c, r);
			const Rgb16 s = rgbOf(b[c].y, b[c].u, b[c].v);
			const Rgb16 f = rgbOf(p.y, p.u, p.v);
			const int32_t sv[3] = {s.r, s.g, s.b}, fv[3] = {f.r, f.g, f.b};
			for (int k = 0; k < 3; ++k) {
				if (sv[k] < kMinStored || fv[k] <= 0)
					continue;
				const int32_t q = (fv[k] << 8) / sv[k] - kGainMinQ8;
				if (q >= 0 && q < kGainBins) {
					++hist[k][q];
					++total[k];
				}
			}
		}
	}
	int32_t g[3];
	for (int k = 0; k < 3; ++k) {
		g[k] = 256;
		if (total[k] < kGainMinSamples)
			continue;
		int32_t acc = 0;
		for (int32_t q = 0; q < kGainBins; ++q) {
			acc += hist[k][q];
			if (2 * acc >= total[k]) {
				g[k] = kGainMinQ8 + q;
				break;
			}
		}
	}
	// One step of hysteresis: the median of a noisy frame wanders by a bin; re-deriving
	// the whole model for that gains nothing.
	bool changed = false;
	for (int k = 0; k < 3; ++k) {
		const int32_t d = g[k] - gainQ8_[k];
		if (d > 1 || d < -1 || (g[k] == 256 && d != 0)) {
			gainQ8_[k] = g[k];
			changed = true;
		}
	}
	if (changed)
		applyGains();
	return changed;
}

// model = base + the YUV of (gain - 1) * R'G'B' of base; exactly base at unit gains.
// Scaling and overflow: |R'| < 2^9, |gain - 256| <= 64, so |dR| < 2^15 (q8); the YUV rows'
// q8 coefficients sum below 2^8 in magnitude, so every sum is < 2^23 before the >> 16.
void BackgroundModel::applyGains() {
	const int32_t gr = gainQ8_[0] - 256, gg = gainQ8_[1] - 256, gb = gainQ8_[2] - 256;
	const size_t n = size_t(width_) * size_t(height_);
	for (size_t i = 0; i < n; ++i) {
		const BackgroundPixel &b = base_[i];
		const Rgb16 s = rgbOf(b.y, b.u, b.v);
		const int32_t dr = s.r * gr, dg = s.g * gg, db = s.b * gb;
		const int32_t dy = (66 * dr + 129 * dg + 25 * db + 32768) >> 16;
		const int32_t du = (-38 * dr - 74 * dg + 112 * db + 32768) >> 16;
		const int32_t dv = (112 * dr - 94 * dg - 18 * db + 32768) >> 16;
		model_[i] = BackgroundPixel{clamp8(b.y + dy), clamp8(b.u + du), clamp8(b.v + dv), b.tol};
	}
}

} // namespace mocapi::dsp
