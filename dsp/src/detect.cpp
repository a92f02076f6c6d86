// The per-frame detection chain: classify -> open/close -> label, per class.
//
// Scaling and overflow: no arithmetic beyond sizes; byte counts are size_t
// (width, height <= 32767, so one plane is < 2^27 bytes). The stages state
// their own bounds (classify.hpp, morphology.hpp, label.hpp).
#include "dsp/detect.hpp"

#include <cstring>

#include "dsp/classify.hpp"
#include "dsp/gain_samples.hpp"

namespace mocapi::dsp {

namespace {

constexpr int32_t kMaxSide = 32767;  // blob boxes are int16

constexpr size_t alignUp8(size_t n) { return (n + 7) & ~size_t{7}; }

constexpr size_t kRimScratchBytes = sizeof(RimPoint) * kRimMaxPoints;  // multiple of 8


bool configValid(const DetectConfig &c)
{
	return c.width >= 1 && c.height >= 1 && c.width <= kMaxSide && c.height <= kMaxSide &&
	       c.table != nullptr && c.table->count >= 0 && c.table->count <= kMaxClasses &&
	       c.openIterations >= 0 && c.openIterations <= kMaxMorphIterations &&
	       c.closeIterations >= 0 && c.closeIterations <= kMaxMorphIterations &&
	       c.maxLabels >= 1 && c.maxRuns >= 1;
}

LabelConfig labelConfig(const DetectConfig &c)
{
	LabelConfig lc;
	lc.width = c.width;
	lc.height = c.height;
	lc.maxLabels = c.maxLabels;
	lc.maxRuns = c.maxRuns;
	lc.minArea = c.minBlobArea;
	return lc;
}

size_t planeBytes(const DetectConfig &c)
{
	return 8 * size_t(wordsPerRow(c.width)) * size_t(c.height);
}

// The planes a format reads: 1 (packed), 2 (semi-planar) or 3 (planar).
int32_t planesOf(PixelFormat f)
{
	switch (f) {
	case PixelFormat::kYuyv:
	case PixelFormat::kUyvy:
		return 1;
	case PixelFormat::kNv12:
	case PixelFormat::kNv21:
		return 2;
	case PixelFormat::kI420:
	case PixelFormat::kI422:
		return 3;
	}
	return 3;
}

// The background model's configuration: the detector's tolerances at the detector's size.
BackgroundConfig backgroundOf(const DetectConfig &config)
{
	BackgroundConfig b = config.background;
	b.width = config.width;
	b.height = config.height;
	return b;
}

} // namespace

size_t detectorBytes(const DetectConfig &config)
{
	if (!configValid(config))
		return 0;
	const size_t table = alignUp8(sizeof(ClassTableQ));
	const size_t planes = size_t(config.table->count + 1) * planeBytes(config);
	const size_t lab = alignUp8(labellerBytes(labelConfig(config)));
	const size_t bg = !config.useBackground ? 0
			  : config.backgroundLearnInside ? backgroundBytes(config.width, config.height)
							 : backgroundModelBytes(config.width, config.height);
	const size_t map = config.chromaMap != nullptr ? 0 : alignUp8(sizeof(ChromaClassMap));
	return 8 + table + planes + lab + kRimScratchBytes + map + bg;
}

Status Detector::init(const DetectConfig &config, uint8_t *mem, size_t bytes)
{
	ready_ = false;
	background_ = BackgroundModel{};
	const size_t need = detectorBytes(config);
	if (need == 0)
		return Status::error(kErrConfig);
	if (mem == nullptr || bytes < need)
		return Status::error(kErrMemory);
	if (config.chromaMap != nullptr && !chromaMapMatches(*config.table, *config.chromaMap))
		return Status::error(kErrConfig);
	config_ = config;
	numClasses_ = config.table->count;

	// Carve, 8-byte aligned: table, planes, scratch, labeller, rim points, chroma map, background.
	// Addresses are handled as integers so the casts below are to aligned memory.
	uintptr_t p = (reinterpret_cast<uintptr_t>(mem) + 7u) & ~uintptr_t{7};
	std::memcpy(reinterpret_cast<void *>(p), config.table, sizeof(ClassTableQ));
	table_ = reinterpret_cast<const ClassTableQ *>(p);
	config_.table = table_;
	p += alignUp8(sizeof(ClassTableQ));

	const size_t plane = planeBytes(config);
	auto carvePlane = [&](BitPlane &bp) {
		bp.words = reinterpret_cast<uint64_t *>(p);
		bp.strideWords = wordsPerRow(config.width);
		bp.width = config.width;
		bp.height = config.height;
		std::memset(bp.words, 0, plane);
		p += plane;
	};
	for (int32_t c = 0; c < kMaxClasses; c++)
		planes_[c] = BitPlane{};
	for (int32_t c = 0; c < numClasses_; c++)
		carvePlane(planes_[c]);
	carvePlane(scratch_);

	const LabelConfig lc = labelConfig(config);
	const size_t lab = alignUp8(labellerBytes(lc));
	if (const Status s = labeller_.init(lc, reinterpret_cast<uint8_t *>(p), lab); !s.ok())
		return s;
	p += lab;
	rimPoints_ = reinterpret_cast<RimPoint *>(p);
	p += kRimScratchBytes;
	if (config.chromaMap != nullptr) {
		map_ = config.chromaMap;
	} else {
		ChromaClassMap *own = reinterpret_cast<ChromaClassMap *>(p);
		if (const Status s = buildChromaClassMap(*table_, own); !s.ok())
			return s;
		map_ = own;
		config_.chromaMap = own;
		p += alignUp8(sizeof(ChromaClassMap));
	}

	if (config.useBackground) {
		uint8_t *bgMem = reinterpret_cast<uint8_t *>(p);
		const size_t bgBytes = config.backgroundLearnInside
					       ? backgroundBytes(config.width, config.height)
					       : backgroundModelBytes(config.width, config.height);
		if (const Status s = background_.init(backgroundOf(config), bgMem, bgBytes);
		    !s.ok())
			return s;
		background_.setMarkerColours(table_);  // the marker test where the scene has their colour
	}
	ready_ = true;
	return kStatusOk;
}

Status Detector::classifyStage(const ImageView &frame)
{
	const BackgroundModel *bg = nullptr;
	Status status;
	if (config_.useBackground) {
		if (background_.ready())
			bg = &background_;
		else
			status.warnings |= kWarnNoBackground;
	}
	if (numClasses_ > 0)
		classifyRowsFast(frame, bg, *table_, *map_, planes_, 0, frame.height, config_.simd);
	return status;
}

void Detector::morphologyStage(int32_t c)
{
	openClose(planes_[c], scratch_, config_.openIterations, config_.closeIterations);
}

Status Detector::labelStage(int32_t c, ClassBlobs *out)
{
	const Status status = labeller_.label(planes_[c], out);
	// Rims, except for blobs whose box another component's box overlaps (the outline scan of
	// the box could not tell their pixels apart).
	for (int b = 0; b < out->count; ++b) {
		Blob &bl = out->blob[b];
		if (labeller_.otherBoxOverlaps(bl))
			continue;
		const RimBox box{bl.x0, bl.y0, bl.x1, bl.y1};
		const int n = rimOutline(planes_[c], box, rimPoints_, kRimMaxPoints);
		fitRim(rimPoints_, n, &bl.rim);
		keepOutline(rimPoints_, n, box, &bl.outline);
	}
	return status;
}

Status Detector::detect(const ImageView &frame, DetectResult *out)
{
	*out = DetectResult{};
	const int32_t np = planesOf(frame.format);
	if (!ready_ || frame.width != config_.width || frame.height != config_.height ||
	    frame.format != config_.format || frame.plane0 == nullptr ||
	    (np >= 2 && frame.plane1 == nullptr) || (np >= 3 && frame.plane2 == nullptr)) {
		out->status = Status::error(kErrInput);
		return out->status;
	}
	if (background_.ready())
		(void)background_.compensate(frame, gainSamplesKernel(config_.simd));
	Status status = classifyStage(frame);
	for (int32_t c = 0; c < numClasses_; c++) {
		morphologyStage(c);
		status |= labelStage(c, &out->cls[c]);
	}
	if (background_.ready())
		markRimBackground(frame, out);
	out->numClasses = uint8_t(numClasses_);
	out->status = status;
	return status;
}

// Per kept outline point, the pixel 3 px outside its edge (1 px out is often the ball's own
// shaded rim, unclassified but not background, and in 4:2:0 2 px out may share its chroma): background there means the blob really
// ends at this edge, so the point is on the ball's rim rather than on an occluder's edge.
void Detector::markRimBackground(const ImageView &frame, DetectResult *out) const
{
	constexpr int32_t kOut = 3;  // 2 px out still shares a 4:2:0 chroma sample with 1 px out
	for (int32_t c = 0; c < numClasses_; c++) {
		for (int b = 0; b < out->cls[c].count; ++b) {
			RimOutlineKept &ol = out->cls[c].blob[b].outline;
			const Blob &bl = out->cls[c].blob[b];
			for (int i = 0; i < ol.count; ++i) {
				// Back from half pixels to the pixel inside the edge, then kOut beyond it.
				const int32_t xh = 2 * bl.x0 + ol.xHalf[i], yh = 2 * bl.y0 + ol.yHalf[i];
				int32_t x = 0, y = 0;
				switch (ol.flags[i] & kRimSideMask) {
				case kRimLeft: x = (xh + 1) / 2 - kOut; y = yh / 2; break;
				case kRimRight: x = (xh - 1) / 2 + kOut; y = yh / 2; break;
				case kRimTop: x = xh / 2; y = (yh + 1) / 2 - kOut; break;
				default: x = xh / 2; y = (yh - 1) / 2 + kOut; break;
				}
				if (x < 0 || y < 0 || x >= config_.width || y >= config_.height)
					continue;
				const Yuv8 p = sampleYuv(frame, x, y);
				if (!background_.isForeground(x, y, p.y, p.u, p.v, &frame))
					ol.flags[i] = uint8_t(ol.flags[i] | kRimBeyondIsBackground);
			}
		}
	}
}

static_assert(sizeof(Blob) == 208 && sizeof(ClassBlobs) == 424 && sizeof(DetectResult) == 3400,
	      "the result types changed size (blob.hpp states it)");

} // namespace mocapi::dsp
