#pragma once
// One call per camera frame: YUV -> HSV -> background drop -> colour classes ->
// opening then closing -> 8-connected union-find labelling -> two largest blobs
// per class with sub-pixel centroids and a circle fitted to each one's outline (rim.hpp).
//
// Memory: the caller owns it. detectorBytes(config) gives the size (formula
// beside it, below); init() carves it up once; detect() allocates nothing and
// copies no frame (strided views are read in place).
//
// The result types (DetectResult, ClassBlobs, Blob) are in blob.hpp, which the tracker reads
// alone; every call reports a Status (status.hpp).
#include <cstddef>
#include <cstdint>

#include "dsp/background.hpp"
#include "dsp/bitplane.hpp"
#include "dsp/blob.hpp"
#include "dsp/classify.hpp"
#include "dsp/image.hpp"
#include "dsp/label.hpp"
#include "dsp/morphology.hpp"
#include "dsp/status.hpp"

namespace mocapi::dsp {

inline constexpr int32_t kMaxMorphIterations = 16;

// Everything fixed at start-up. Plain data.
struct DetectConfig {
	int32_t width = 0;   // 1..32767
	int32_t height = 0;  // 1..32767
	PixelFormat format = PixelFormat::kI420;
	// Classes 0 .. table->count - 1 (makeClassTable in classify.hpp). Copied into
	// the detector's memory by init(); need not outlive it.
	const ClassTableQ *table = nullptr;
	// The chroma class map of *table (buildChromaClassMap), read by classification every
	// frame; not copied, must outlive the detector; one map may serve several detectors.
	// nullptr: init() builds one into the detector's memory (about 0.2 s, see classify.hpp).
	const ChromaClassMap *chromaMap = nullptr;
	// Kernel of classification's first pass (classify.hpp), picked by the caller for the
	// CPU at hand; every level gives the same bits.
	SimdLevel simd = SimdLevel::kPortable;
	bool useBackground = false;      // drop pixels matching the learned empty scene
	BackgroundConfig background{};   // its tolerances (background.hpp)
	// The background's learning accumulators inside the detector's memory (true), or
	// supplied by the caller only while it learns (false: background().attachLearning(),
	// then detachLearning() after finish(), so tracking keeps 3 bytes a pixel; background.hpp).
	bool backgroundLearnInside = true;
	// Morphology, 0..kMaxMorphIterations each. No opening by default: it erases the thin
	// ring a forearm pointing at a camera leaves of an elbow ball; specks fall to
	// minBlobArea and the background model instead.
	int32_t openIterations = 0;
	int32_t closeIterations = 1;
	uint32_t minBlobArea = kMinBlobArea;  // pixels; smaller components are specks, ignored
	int32_t maxLabels = 4096;        // provisional labels per class plane (label.hpp)
	int32_t maxRuns = 65536;         // runs per class plane, a work bound (label.hpp)
};

// Memory (caller-owned, any alignment), with
//   N = table->count, P = 8 * wordsPerRow(width) * height   (one bit plane),
//   L = labellerBytes({width, height, maxLabels, maxRuns})  (label.hpp),
//   T = sizeof(ClassTableQ) rounded up to a multiple of 8:
//   detectorBytes = 8                                        alignment slack
//                 + T                                        copy of the class table
//                 + (N + 1) * P                              class planes + morphology scratch
//                 + L rounded up to a multiple of 8          labeller (shared by the classes)
//                 + 12 * kRimMaxPoints                       rim outline points (12288, rim.hpp)
//                 + (chromaMap ? 0 : M)                      M = sizeof(ChromaClassMap) rounded up to 8
//                 + (useBackground ? B : 0)               the background model, B =
//                     backgroundBytes(width, height) with backgroundLearnInside (11 * w * h
//                     for even w), else backgroundModelBytes(width, height) (3 * w * h)
// e.g. 640x480, 3 classes, background on without its accumulators, default capacities, a
// shared map: 8 + T + 4 * 38400 + 155144 + 12288 + 921600 = 1242640 + T bytes (T is about
// 10.3 KB), 1.19 MiB.
// Returns 0 for an invalid config (see Detector::init).
[[nodiscard]] size_t detectorBytes(const DetectConfig &config);

// The per-camera detector. Usage:
//   Detector d;
//   if (!d.init(cfg, mem, detectorBytes(cfg)).ok()) ...;
//   // with cfg.useBackground: a few frames of the empty scene, then finish()
//   (void)d.background().accumulate(frame); ...; (void)d.background().finish();
//   Status status = d.detect(frame, &result);   // once per frame, no allocation
// Not thread-safe; one Detector per camera (detectors share nothing).
class Detector {
public:
	// Validates the config and carves `mem`. Errors (status.hpp): kErrConfig (size
	// outside 1..32767, table null or its count outside 0..kMaxClasses, iterations outside
	// 0..kMaxMorphIterations, capacities < 1, a chromaMap not built from *table, a
	// background config outside its ranges), kErrMemory (a null or short buffer). May be
	// called again to reconfigure.
	[[nodiscard]] Status init(const DetectConfig &config, uint8_t *mem, size_t bytes);

	// The background model (initialised by init() when useBackground, with the class
	// table as its marker colours; otherwise an uninitialised model whose accumulate()
	// returns an error).
	[[nodiscard]] BackgroundModel &background() { return background_; }
	[[nodiscard]] const BackgroundModel &background() const { return background_; }

	// Runs classify -> open/close -> label for every class into *out and returns
	// its status (also stored in out->status):
	//   error kErrInput     view size/format differs from the config, a needed plane
	//                       pointer is null, or init() did not succeed: *out is empty,
	//                       nothing else ran.
	//   warning kWarnNoBackground  useBackground but the model is not finished: the
	//                       frame is classified without background drop.
	//   warnings kWarnRunOverflow, kWarnLabelOverflow   some class hit a labeller
	//                       capacity; that class's blobs are partial (label.hpp).
	[[nodiscard]] Status detect(const ImageView &frame, DetectResult *out);

	// The stages of detect(), for benchmarks and debugging overlays; detect() is
	// exactly classifyStage(), then morphologyStage(c) and labelStage(c) per class.
	// They assume a frame that detect() would accept (no checks).
	[[nodiscard]] Status classifyStage(const ImageView &frame);
	void morphologyStage(int32_t c);
	[[nodiscard]] Status labelStage(int32_t c, ClassBlobs *out);

	// Class plane c (after the last stage that ran on it).
	[[nodiscard]] const BitPlane &plane(int32_t c) const { return planes_[c]; }
	[[nodiscard]] int32_t numClasses() const { return numClasses_; }
	[[nodiscard]] const DetectConfig &config() const { return config_; }

private:
	void markRimBackground(const ImageView &frame, DetectResult *out) const;

	DetectConfig config_{};
	const ClassTableQ *table_ = nullptr;  // the copy inside the caller's memory
	const ChromaClassMap *map_ = nullptr;  // the caller's, or built inside the caller's memory
	int32_t numClasses_ = 0;
	BitPlane planes_[kMaxClasses]{};
	BitPlane scratch_{};
	Labeller labeller_{};
	RimPoint *rimPoints_ = nullptr;  // outline scratch, kRimMaxPoints
	BackgroundModel background_{};
	bool ready_ = false;
};

} // namespace mocapi::dsp
