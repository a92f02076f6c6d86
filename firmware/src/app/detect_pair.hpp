#pragma once
// Both cameras' detection on two threads: a fixed pair of worker threads made once
// (start()), one per camera's Detector, no thread made per frame. Per stereo frame run()
// is the one hand-off: it publishes the two views under a new frame number (one atomic
// store and a wake-up), each worker runs its own Detector::detect on its own view into its
// own DetectResult, and run() waits until both have counted themselves done. The
// detectors share nothing writable (the chroma class map is read-only), so the results are
// exactly those of detecting the two views one after the other on one thread.
// No lock: the frame number and the done count are atomics that the waiting side sleeps on
// (std::atomic wait/notify, a futex on Linux).
#include <atomic>
#include <cstdint>
#include <thread>

#include "dsp/detect.hpp"

namespace mocapi::fw {

class DetectPair {
public:
	DetectPair() = default;
	~DetectPair() { stop(); }
	DetectPair(const DetectPair &) = delete;
	DetectPair &operator=(const DetectPair &) = delete;

	// Starts the two workers for det[0], det[1] writing out[0], out[1] (all must outlive
	// the pair or stop()). False if already running or a thread could not be made.
	[[nodiscard]] bool start(dsp::Detector *det, dsp::DetectResult *out);
	// Joins the workers (idempotent).
	void stop();
	[[nodiscard]] bool running() const { return running_; }
	// Detection of left on worker 0 and right on worker 1; returns when both finished,
	// with the | of their statuses. Only one caller thread at a time.
	dsp::Status run(const dsp::ImageView &left, const dsp::ImageView &right);

private:
	void work(int view);

	dsp::Detector *det_ = nullptr;
	dsp::DetectResult *out_ = nullptr;
	dsp::ImageView view_[2];
	dsp::Status status_[2];
	std::atomic<uint32_t> frame_{0};  // bumped once per run(); the workers wait on it
	std::atomic<uint32_t> done_{0};   // workers finished this frame; run() waits on it
	std::atomic<bool> quit_{false};
	std::thread thread_[2];
	bool running_ = false;
};

} // namespace mocapi::fw
