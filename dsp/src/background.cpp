// Background model: accumulate the empty scene, then freeze means and tolerances; per
// frame, the exposure and white-balance gains that current() applies.
#include "dsp/background.hpp"

#include "dsp/classify.hpp"
#include "dsp/gain_samples.hpp"

namespace mocapi::dsp {

namespace {

// Accumulators (see the memory layout in the header): 4 bytes per pixel, then 8 per pair.
struct AccY {
	uint16_t sum;
	uint8_t min, max;
};
struct AccUv {
	uint16_t sumU, sumV;
	uint8_t minU, maxU, minV, maxV;
};
static_assert(sizeof(AccY) == 4 && sizeof(AccUv) == 8 && sizeof(BackgroundPixel) == 4);

// The accumulators start at 8-byte aligned memory (the caller's, or the model's size rounded
// up to 8), so both arrays are aligned (they need 2); via void * to say so to -Wcast-align.
inline AccY *accY(uint8_t *p) { return static_cast<AccY *>(static_cast<void *>(p)); }
inline AccUv *accUv(uint8_t *p, size_t pixels) {
	return static_cast<AccUv *>(static_cast<void *>(p + 4 * pixels));
}

inline void addTo(uint8_t s, uint16_t &sum, uint8_t &mn, uint8_t &mx) {
	sum = static_cast<uint16_t>(sum + s);
	mn = s < mn ? s : mn;
	mx = s > mx ? s : mx;
}

constexpr int32_t kGainBins = gain::kDumpBin;

// Row r of a view as sampleYuv (classify.hpp) reads it: pixel c's Y at y[c * yStep], its
// chroma pair's U, V at u[(c >> 1) * cStep], v[(c >> 1) * cStep].
struct SampleRow {
	const uint8_t *y, *u, *v;
	int32_t yStep, cStep;
};
inline SampleRow sampleRow(const ImageView &s, int32_t r) {
	const uint8_t *p0 = s.plane0 + int64_t{r} * s.stride0;
	switch (s.format) {
	case PixelFormat::kYuyv:
		return {p0, p0 + 1, p0 + 3, 2, 4};
	case PixelFormat::kUyvy:
		return {p0 + 1, p0, p0 + 2, 2, 4};
	case PixelFormat::kNv12:
	case PixelFormat::kNv21: {
		const uint8_t *c = s.plane1 + int64_t{r >> 1} * s.stride1;
		return s.format == PixelFormat::kNv12 ? SampleRow{p0, c, c + 1, 1, 2} : SampleRow{p0, c + 1, c, 1, 2};
	}
	case PixelFormat::kI420:
	case PixelFormat::kI422:
		break;
	}
	const int32_t cr = s.format == PixelFormat::kI420 ? r >> 1 : r;
	return {p0, s.plane1 + int64_t{cr} * s.stride1, s.plane2 + int64_t{cr} * s.stride2, 1, 1};
}

// The gain samples of one row (columns kGainSampleStep / 2 + k kGainSampleStep, even, so
// each starts its chroma pair) into the histograms; returns how many. The steps of the
// row's layout are constants here, so the loads are plain pointer increments.
template <int32_t kYStep, int32_t kCStep>
int32_t sampleRatios(const SampleRow &fr, const uint8_t *by, const uint8_t *buv, int32_t width,
		     int32_t *hist) {
	int32_t n = 0;
	for (int32_t c = kGainSampleStep / 2; c < width; c += kGainSampleStep, ++n) {
		const gain::Rgb s = gain::rgbOf(by[c], buv[c], buv[c + 1]);
		const gain::Rgb f =
			gain::rgbOf(fr.y[int64_t{c} * kYStep], fr.u[int64_t{c >> 1} * kCStep], fr.v[int64_t{c >> 1} * kCStep]);
		gain::addRatio(hist, f.r, s.r);
		gain::addRatio(hist + kGainBinCount, f.g, s.g);
		gain::addRatio(hist + 2 * kGainBinCount, f.b, s.b);
	}
	return n;
}

} // namespace

int32_t gainSamplesPackedPortable(const uint8_t *fy, const uint8_t *fu, const uint8_t *fv, const uint8_t *by,
				  const uint8_t *buv, int32_t width, int32_t *hist) {
	const SampleRow fr{fy, fu, fv, 2, 4};
	return sampleRatios<2, 4>(fr, by, buv, width, hist);
}

GainRowFn gainSamplesKernel(SimdLevel level) {
#if defined(MOCAPI_DSP_X86_SIMD)
	if (level == SimdLevel::kAvx2)
		return gainSamplesPackedAvx2;
#endif
	(void)level;
	return gainSamplesPackedPortable;
}

Status BackgroundModel::init(const BackgroundConfig &config, uint8_t *mem, size_t bytes) {
	*this = BackgroundModel{};
	const int32_t width = config.width, height = config.height;
	if (width <= 0 || height <= 0)
		return Status::error(kErrConfig);
	if (mem == nullptr || (reinterpret_cast<uintptr_t>(mem) & 7u) != 0)
		return Status::error(kErrMemory);
	if (bytes < backgroundModelBytes(width, height))
		return Status::error(kErrMemory);
	if (config.lumaWeightQ8 < 0 || config.lumaWeightQ8 > 256 || config.threshold < 0 ||
	    config.threshold > 255 || config.noiseGainQ4 < 0 || config.noiseGainQ4 > 255 ||
	    config.markerThreshold < 0 || config.markerThreshold > kBackgroundTolMask ||
	    config.markerLumaWeightQ8 < 0 || config.markerLumaWeightQ8 > 256 || config.markerNoiseGainQ4 < 0 ||
	    config.markerNoiseGainQ4 > 255 || config.markerEdgeLuma < 0 || config.markerEdgeLuma > 255)
		return Status::error(kErrConfig);
	const size_t n = size_t(width) * size_t(height);
	y_ = mem;
	tol_ = mem + n;
	uv_ = mem + 2 * n;
	chromaStride_ = 2 * ((width + 1) / 2);
	width_ = width;
	height_ = height;
	config_ = config;
	if (bytes >= backgroundBytes(width, height))
		acc_ = mem + backgroundModelBytes(width, height);
	reset();
	return kStatusOk;
}

void BackgroundModel::clearAccumulators() {
	frames_ = 0;
	if (acc_ == nullptr)
		return;
	const size_t n = size_t(width_) * size_t(height_);
	AccY *ay = accY(acc_);
	for (size_t i = 0; i < n; ++i)
		ay[i] = AccY{0, 255, 0};
	AccUv *auv = accUv(acc_, n);
	const size_t pairs = size_t(chromaStride_ / 2) * size_t(height_);
	for (size_t i = 0; i < pairs; ++i)
		auv[i] = AccUv{0, 0, 255, 0, 255, 0};
}

void BackgroundModel::reset() {
	ready_ = false;
	gainQ8_[0] = gainQ8_[1] = gainQ8_[2] = 256;
	gainD_[0] = gainD_[1] = gainD_[2] = 0;
	unitGains_ = true;
	clearAccumulators();
}

Status BackgroundModel::attachLearning(uint8_t *mem, size_t bytes) {
	if (y_ == nullptr)
		return Status::error(kErrInput);
	if (mem == nullptr || (reinterpret_cast<uintptr_t>(mem) & 7u) != 0 ||
	    bytes < backgroundLearnBytes(width_, height_))
		return Status::error(kErrMemory);
	acc_ = mem;
	clearAccumulators();
	return kStatusOk;
}

// Scaling and overflow: at most kMaxBackgroundFrames (255) samples of <= 255 per
// uint16 sum: 65025 < 65536.
Status BackgroundModel::accumulate(const ImageView &frame) {
	if (acc_ == nullptr || frame.width != width_ || frame.height != height_)
		return Status::error(kErrInput);
	if (frames_ >= kMaxBackgroundFrames)
		return Status::error(kErrFull);
	const size_t n = size_t(width_) * size_t(height_);
	const int32_t pairs = chromaStride_ / 2;
	// Learning runs a handful of times per session: the obvious per-pixel sampler is fine.
	for (int32_t r = 0; r < height_; ++r) {
		AccY *ay = accY(acc_) + int64_t{r} * width_;
		AccUv *auv = accUv(acc_, n) + int64_t{r} * pairs;
		for (int32_t c = 0; c < width_; ++c) {
			const Yuv8 p = sampleYuv(frame, c, r);
			addTo(p.y, ay[c].sum, ay[c].min, ay[c].max);
			if ((c & 1) == 0) {
				AccUv &a = auv[c >> 1];
				addTo(p.u, a.sumU, a.minU, a.maxU);
				addTo(p.v, a.sumV, a.minV, a.maxV);
			}
		}
	}
	++frames_;
	return kStatusOk;
}

// Scaling and overflow: mean = (sum + n/2) / n <= 255. spread uses the distance
// measure, <= 255 * 3; noiseGainQ4 * spread <= 255 * 765 < 2^18; tol saturates at 127
// (kBackgroundTolMask), bit 7 is the marker-coloured flag.
Status BackgroundModel::finish() {
	if (acc_ == nullptr || frames_ == 0)
		return Status::error(kErrInput);
	const size_t n = size_t(width_) * size_t(height_);
	const int32_t pairs = chromaStride_ / 2;
	const uint32_t f = static_cast<uint32_t>(frames_);
	for (int32_t r = 0; r < height_; ++r) {
		const AccY *ay = accY(acc_) + int64_t{r} * width_;
		const AccUv *auv = accUv(acc_, n) + int64_t{r} * pairs;
		uint8_t *yr = y_ + int64_t{r} * width_;
		uint8_t *tr = tol_ + int64_t{r} * width_;
		uint8_t *cr = uv_ + int64_t{r} * chromaStride_;
		for (int32_t k = 0; k < pairs; ++k) {
			cr[2 * k] = static_cast<uint8_t>((auv[k].sumU + f / 2) / f);
			cr[2 * k + 1] = static_cast<uint8_t>((auv[k].sumV + f / 2) / f);
		}
		for (int32_t c = 0; c < width_; ++c) {
			const AccUv &a = auv[c >> 1];
			yr[c] = static_cast<uint8_t>((ay[c].sum + f / 2) / f);
			// The marker test where the learned colour is in a marker class (header comment).
			const bool marker = markerTable_ != nullptr &&
					    classBits(*markerTable_, hsvFromYuv(yr[c], cr[c & ~1], cr[(c & ~1) + 1],
										markerTable_->range)) != 0;
			const int32_t rangeY = ay[c].max - ay[c].min;
			const int32_t plain = ((config_.lumaWeightQ8 * rangeY) >> 8) + (a.maxU - a.minU) + (a.maxV - a.minV);
			const int32_t lumaAlone = (config_.markerLumaWeightQ8 * rangeY) >> 8;
			const int32_t spread = marker && lumaAlone > plain ? lumaAlone : plain;
			int32_t tol = marker ? config_.markerThreshold + ((config_.markerNoiseGainQ4 * spread) >> 4)
					     : config_.threshold + ((config_.noiseGainQ4 * spread) >> 4);
			tol = tol > kBackgroundTolMask ? kBackgroundTolMask : tol;
			tr[c] = static_cast<uint8_t>(marker ? tol | kBackgroundMarkerBit : tol);
		}
	}
	gainQ8_[0] = gainQ8_[1] = gainQ8_[2] = 256;
	gainD_[0] = gainD_[1] = gainD_[2] = 0;
	unitGains_ = true;
	++generation_;
	ready_ = true;
	return kStatusOk;
}

bool BackgroundModel::besideDarker(const ImageView &frame, int32_t col, int32_t rowIndex, int32_t y) const {
	const int32_t below = y - config_.markerEdgeLuma;
	if (below <= 0)
		return false;
	const SampleRow mid = sampleRow(frame, rowIndex);
	if (col >= kMarkerEdgeStep && mid.y[int64_t{col - kMarkerEdgeStep} * mid.yStep] < below)
		return true;
	if (col + kMarkerEdgeStep < width_ && mid.y[int64_t{col + kMarkerEdgeStep} * mid.yStep] < below)
		return true;
	if (rowIndex >= kMarkerEdgeStep && sampleRow(frame, rowIndex - kMarkerEdgeStep).y[int64_t{col} * mid.yStep] < below)
		return true;
	return rowIndex + kMarkerEdgeStep < height_ &&
	       sampleRow(frame, rowIndex + kMarkerEdgeStep).y[int64_t{col} * mid.yStep] < below;
}

// Scaling and overflow: ratios (value << 8) / stored with |value| < 2^10 and stored >= 32
// fit easily; the histogram counts at most 4800 samples per bin of 32-bit counters (a
// 640x480 frame at kGainSampleStep 8; any size fits int32).
bool BackgroundModel::compensate(const ImageView &frame, GainRowFn packedRow) {
	if (!ready_ || !config_.trackGain || frame.width != width_ || frame.height != height_)
		return false;
	// kGainBinCount bins per channel, R', G', B' one after the other; bin kGainBins of each
	// collects the samples outside the gain range.
	int32_t hist[3 * kGainBinCount] = {};
	int32_t samples = 0;
	for (int32_t r = kGainSampleStep / 2; r < height_; r += kGainSampleStep) {
		const SampleRow fr = sampleRow(frame, r);
		const uint8_t *by = y_ + int64_t{r} * width_;
		const uint8_t *buv = uv_ + int64_t{r} * chromaStride_;
		if (fr.yStep == 2)
			samples += (packedRow ? packedRow : gainSamplesPackedPortable)(fr.y, fr.u, fr.v, by, buv, width_, hist);
		else if (fr.cStep == 2)
			samples += sampleRatios<1, 2>(fr, by, buv, width_, hist);
		else
			samples += sampleRatios<1, 1>(fr, by, buv, width_, hist);
	}
	int32_t total[3];
	for (int k = 0; k < 3; ++k)
		total[k] = samples - hist[k * kGainBinCount + kGainBins];
	int32_t g[3];
	for (int k = 0; k < 3; ++k) {
		g[k] = 256;
		if (total[k] < kGainMinSamples)
			continue;
		int32_t acc = 0;
		for (int32_t q = 0; q < kGainBins; ++q) {
			acc += hist[k * kGainBinCount + q];
			if (2 * acc >= total[k]) {
				g[k] = kGainMinQ8 + q;
				break;
			}
		}
	}
	// One step of hysteresis: the median of a noisy frame wanders by a bin; the model
	// follows steps of two bins or more, and a return to 1.0.
	bool changed = false;
	for (int k = 0; k < 3; ++k) {
		const int32_t d = g[k] - gainQ8_[k];
		if (d > 1 || d < -1 || (g[k] == 256 && d != 0)) {
			gainQ8_[k] = g[k];
			changed = true;
		}
	}
	if (changed) {
		for (int k = 0; k < 3; ++k)
			gainD_[k] = gainQ8_[k] - 256;
		unitGains_ = gainD_[0] == 0 && gainD_[1] == 0 && gainD_[2] == 0;
	}
	return changed;
}

} // namespace mocapi::dsp
