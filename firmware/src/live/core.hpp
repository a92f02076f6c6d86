#pragma once
// The daemon's per-frame path, without threads or I/O of its own: frames of the two cameras
// in, pairs out, each pair through the pipeline (tracking), into the background (learning) or
// nowhere (idle), the pose packet encoded and sent. The daemon's main loop feeds it from the
// capture threads; tests feed it from sources directly (tests/alloc, tests/live).
//
// Memory: everything is sized in init() (the frames held: two per camera; the latency
// histogram: kLatencyBuckets counters); offer() allocates nothing while tracking or idle.
#include <cstdint>

#include "app/pipeline.hpp"
#include "hal/frame_source.hpp"
#include "live/pairing.hpp"
#include "wire/outputs.hpp"

namespace mocapi::fw {

enum class LiveState : uint8_t { kIdle, kLearning, kTracking, kFault };
[[nodiscard]] const char *liveStateName(LiveState s);

// Where frames go back to (the capture thread's return ring, or a source in tests).
class FrameReturn {
public:
	virtual ~FrameReturn() = default;
	virtual void giveBack(int view, const hal::Frame &f) = 0;
};

// Observes every pair taken into the pipeline (recording); may allocate (not the daemon's
// steady state).
class PairObserver {
public:
	virtual ~PairObserver() = default;
	// learning: the pair went into the background, else through the pipeline.
	[[nodiscard]] virtual bool onPair(const hal::Frame &left, const hal::Frame &right,
					  bool learning, std::string *err) = 0;
	// The pose of a tracked pair, after its packet went out (a BVH recording); the daemon's
	// implementation allocates nothing.
	virtual void onPose(const dsp::PoseFrame &pose) { (void)pose; }
};

// Capture-to-packet latency, 0.1 ms buckets up to 1 s (the last bucket holds the rest).
class LatencyHistogram {
public:
	static constexpr int kBuckets = 10000;
	static constexpr uint64_t kBucketNs = 100'000;
	void add(uint64_t ns);
	// The p-th percentile (0..100) in ns (the bucket's upper edge); 0 when empty.
	[[nodiscard]] uint64_t percentileNs(int p) const;
	[[nodiscard]] uint64_t count() const { return count_; }
	void reset();

private:
	uint32_t bucket_[kBuckets] = {};
	uint64_t count_ = 0;
};

// Counters over one status interval (reset by the status line) and the whole run.
struct CoreCounters {
	uint64_t pairs = 0;	   // pairs formed
	uint64_t processed = 0;	   // pairs through the pipeline
	uint64_t packets = 0;	   // pose packets handed to the outputs
	uint64_t processNsSum = 0; // Pipeline::process time
	uint64_t processNsMax = 0;
	uint64_t skewNsSum = 0;
	uint64_t skewNsMax = 0;
	uint64_t framesIn[2] = {0, 0};
};

class LiveCore {
public:
	// pipeline: initialised for the sources' size and layout, its background learned or not
	// (hasBackground); outputs: opened (or none). maxSkewNs: the pairing bound.
	void init(Pipeline *pipeline, wire::PoseOutputs *outputs, FrameReturn *ret,
		  uint64_t maxSkewNs, bool hasBackground);
	void setObserver(PairObserver *o) { observer_ = o; }

	// Offers one frame of view 0/1 (the core owns it until it gives it back). nowNs:
	// hal::monotonicNs() when the frame was taken, for the latency. False with *err when
	// learning or an observer failed.
	[[nodiscard]] bool offer(int view, const hal::Frame &f, std::string *err);
	// Gives back the frame waiting for a partner (before stopping the sources).
	void flush();

	// Tracking <-> idle; learning starts a new background of `frames` pairs (the pipeline's
	// detectors must be fresh: Pipeline::init again before calling this).
	void setState(LiveState s) { state_ = s; }
	void startLearning(int frames);
	// Ends learning with the pairs so far (a recording that ended early).
	[[nodiscard]] bool finishLearning(std::string *err);
	[[nodiscard]] int learnedPairs() const { return learnedPairs_; }
	[[nodiscard]] LiveState state() const { return state_; }
	[[nodiscard]] bool hasBackground() const { return hasBackground_; }
	// Set when learning finished in the last offer() (the daemon then saves the background).
	[[nodiscard]] bool takeLearned()
	{
		const bool l = learned_;
		learned_ = false;
		return l;
	}

	[[nodiscard]] const StereoPairer &pairer() const { return pairer_; }
	// StereoPairer::resyncByArrival (the daemon, after the no-pair fault).
	[[nodiscard]] bool resyncByArrival(int *view, int64_t *offsetNs)
	{
		return pairer_.resyncByArrival(view, offsetNs);
	}
	[[nodiscard]] const CoreCounters &interval() const { return interval_; }
	[[nodiscard]] const CoreCounters &total() const { return total_; }
	[[nodiscard]] const LatencyHistogram &latency() const { return latency_; }
	void resetInterval();
	[[nodiscard]] const dsp::PoseFrame &lastPose() const { return pose_; }

private:
	[[nodiscard]] bool onPair(const hal::Frame &l, const hal::Frame &r, uint64_t skewNs,
				  std::string *err);
	int32_t hold(int view, const hal::Frame &f);
	void giveBackToken(int view, int32_t token);

	Pipeline *pipeline_ = nullptr;
	wire::PoseOutputs *outputs_ = nullptr;
	FrameReturn *ret_ = nullptr;
	PairObserver *observer_ = nullptr;
	StereoPairer pairer_;
	static constexpr int kHeld = 2;
	hal::Frame held_[2][kHeld];
	bool heldUsed_[2][kHeld] = {};
	LiveState state_ = LiveState::kIdle;
	bool hasBackground_ = false;
	bool learned_ = false;
	int learnLeft_ = 0;
	int learnedPairs_ = 0;
	dsp::PoseFrame pose_;
	CoreCounters interval_, total_;
	LatencyHistogram latency_;
};

} // namespace mocapi::fw
