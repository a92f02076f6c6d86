#pragma once
// The per-frame path from two camera frames to a pose, exactly as the live board runs
// it (the live command only adds the cameras): two Detectors (memory sized once from
// the frame size at start-up), the background learned from frames of the empty scene,
// the calibrated cameras in fixed point, one Tracker.
//
// Start-up (allocates): init() -> addBackground() per frame of each view -> finishBackground().
// Steady state (no allocation): process() per stereo frame.
// Memory: each detector keeps its background model at 3 bytes a pixel (background.hpp); the
// learning accumulators (8 bytes a pixel and camera) are allocated by the first
// addBackground() of a learning and released by finishBackground(). stateBytes() is what
// tracking keeps (`mocapi bench` prints it).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/detect_pair.hpp"
#include "calib/calib_model.hpp"
#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "dsp/geometry.hpp"
#include "dsp/pose.hpp"
#include "dsp/tracker.hpp"
#include "take/config.hpp"
#include "take/take.hpp"

namespace mocapi::fw {

class Pipeline {
public:
	// Sizes everything for width x height frames of `format`, converts the config and
	// the calibration (makeCameraQ). False with *err set on failure.
	[[nodiscard]] bool init(const TakeConfig &config, const Calibration &calib, int width,
				int height, dsp::PixelFormat format, std::string *err);

	// One frame of the empty scene for view 0 (left) or 1 (right); any layout of the
	// configured size. Then finishBackground() once both views have frames.
	[[nodiscard]] bool addBackground(int view, const dsp::ImageView &frame, std::string *err);
	[[nodiscard]] bool finishBackground(std::string *err);

	// Both views' detection in process() on a fixed pair of worker threads (DetectPair,
	// made here, joined by useTwoThreads(false) or the destructor) instead of one after the
	// other on the calling thread; the output is the same bytes. False with *err if the
	// threads could not be made (the pipeline stays single-threaded).
	[[nodiscard]] bool useTwoThreads(bool on, std::string *err);
	[[nodiscard]] bool twoThreads() const { return pair_.running(); }

	// One stereo frame captured at tUs: detection in both views, then the tracker.
	// Returns the | of both views' detection status and the tracker's; *out is always filled.
	dsp::Status process(const dsp::ImageView &left, const dsp::ImageView &right, uint64_t tUs,
			    dsp::PoseFrame *out);
	// Detection alone on one view (benchmarks); fills detection(view).
	dsp::Status detect(int view, const dsp::ImageView &frame);
	// Forget tracks (e.g. before replaying the same frames again).
	void resetTracking();

	[[nodiscard]] const dsp::DetectResult &detection(int view) const { return result_[view]; }
	[[nodiscard]] const dsp::Tracker &tracker() const { return tracker_; }
	[[nodiscard]] const dsp::CameraQ &camera(int view) const { return cam_[view]; }
	[[nodiscard]] const dsp::Detector &detector(int view) const { return det_[view]; }
	[[nodiscard]] int width() const { return width_; }
	[[nodiscard]] int height() const { return height_; }
	[[nodiscard]] dsp::PixelFormat format() const { return format_; }
	// Bytes of per-frame state kept while tracking: both detectors' memory (background
	// models included), the shared chroma class map, the tracker; learning adds
	// 2 * dsp::backgroundLearnBytes(w, h) until finishBackground().
	[[nodiscard]] size_t stateBytes() const;

private:
	std::unique_ptr<dsp::ChromaClassMap> chromaMap_; // shared by both detectors
	dsp::Detector det_[2];
	std::vector<uint8_t> mem_[2];
	std::vector<uint64_t> learnMem_[2]; // background accumulators while learning, else empty
	dsp::DetectResult result_[2];
	dsp::CameraQ cam_[2];
	dsp::Tracker tracker_;
	std::vector<uint8_t> trackerMem_; // the tracker's state (dsp::trackerBytes)
	int width_ = 0, height_ = 0;
	dsp::PixelFormat format_ = dsp::PixelFormat::kI420;
	uint32_t frame_ = 0;
	DetectPair pair_; // last: joined before the detectors it runs are destroyed
};

// What a per-frame observer sees (overlays, plots, observation collection): valid
// only during the callback.
struct FrameContext {
	uint32_t index = 0;
	uint64_t tUs = 0;
	// hal::monotonicNs() when the pair was ready for the pipeline (read, and paced to its
	// capture time when runTake paces): the replay's capture instant, for the latency.
	uint64_t readyNs = 0;
	dsp::ImageView view[2];
	const dsp::DetectResult *detect[2] = {};
	const dsp::PoseFrame *pose = nullptr;
	const Pipeline *pipeline = nullptr;
};
// Returns false (with *err) to stop the run with an error.
using FrameCallback = std::function<bool(const FrameContext &, std::string *err)>;

// A take opened for processing: config, calibration, frame streams, the pipeline with
// its background learned. `calibOverride` replaces TAKE/calib.txt when non-null;
// `layout` configures the detectors for another frame layout than the files' (bench).
struct TakeSession {
	TakeConfig config;
	Calibration calib;
	StereoReader reader;
	std::unique_ptr<Pipeline> pipeline;
};
[[nodiscard]] bool openTakeSession(const TakeInputs &in, const Calibration *calibOverride,
				   TakeSession *s, std::string *err,
				   const dsp::PixelFormat *layout = nullptr);

// Runs every frame pair of the session through the pipeline, calling each callback per
// frame. False with *err on a read error or a callback's error.
struct RunStats {
	uint64_t frames = 0;
	uint64_t markersMeasured = 0; // marker-frames with status kMeasured
	int64_t reprojSumQ16 = 0;     // over measured markers
	int32_t reprojWorstQ16 = 0;
	uint64_t elapsedNs = 0; // wall time of the loop (reading, processing, callbacks)
	uint64_t processNs = 0; // time inside Pipeline::process only
	dsp::Status status;	// | of every frame's Pipeline::process status
};
// `pace`, when set, runs after a pair is read and before the pipeline (realtime replay
// sleeps there until the pair's capture time, as a camera would deliver it).
using PaceFn = std::function<void(uint32_t index, uint64_t tUs)>;
[[nodiscard]] bool runTake(TakeSession *s, const std::vector<FrameCallback> &callbacks,
			   RunStats *stats, std::string *err, const PaceFn &pace = {});

} // namespace mocapi::fw
