#pragma once
// One camera's capture thread: it alone calls its hal::FrameSource (next, release), hands each
// frame to the main loop through a FrameHandoff (newest wins, or lossless for recorded sources
// played as fast as possible) and wakes the main loop's poll() through a shared hal::Waker.
// Frames the main loop is done with come back through the hand-off's return ring and are
// released by this thread before its next next().
//
// Made at start-up: open() sizes the source's buffers; start() creates the thread. Nothing on
// the per-frame path allocates or takes a lock.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "hal/events.hpp"
#include "hal/frame_source.hpp"
#include "live/handoff.hpp"

namespace mocapi::fw {

struct CaptureCounters {
	uint64_t frames = 0;	   // frames from the source
	uint64_t busyDrops = 0;	   // replaced in the hand-off before the main loop took them
	uint64_t sequenceGaps = 0; // the source's own counts (hal::SourceStats)
	uint64_t corrupt = 0;
	uint64_t disconnects = 0;
	uint64_t reconnects = 0;
	uint64_t errors = 0;
};

class CameraCapture {
public:
	CameraCapture() = default;
	~CameraCapture();
	CameraCapture(const CameraCapture &) = delete;
	CameraCapture &operator=(const CameraCapture &) = delete;

	// Opens the source (format negotiated into *got).
	[[nodiscard]] bool open(std::unique_ptr<hal::FrameSource> source,
				const hal::FrameFormat &want, hal::FrameFormat *got,
				std::string *err);
	// Starts streaming and the thread. lossless: wait for the main loop instead of replacing.
	[[nodiscard]] bool start(hal::Waker *waker, bool lossless, std::string *err);
	// Ends the thread and streaming; frames the main loop still holds must be given back
	// first or passed to releaseAfterStop().
	void stop();
	void releaseAfterStop(const hal::Frame &f);

	// Main loop: the newest frame, if one arrived.
	[[nodiscard]] bool take(hal::Frame *f) { return handoff_.take(f); }
	// Main loop: a frame it is done with.
	void giveBack(const hal::Frame &f);

	// The source has no more frames (a recording that ended) and the last was taken.
	[[nodiscard]] bool ended() const { return ended_.load(std::memory_order_acquire); }
	// The last error (empty when none); clears the fault flag.
	[[nodiscard]] bool faulted() const { return fault_.load(std::memory_order_acquire); }
	[[nodiscard]] std::string takeError();
	[[nodiscard]] CaptureCounters counters() const;
	[[nodiscard]] const std::string &name() const { return name_; }

private:
	void run();

	std::unique_ptr<hal::FrameSource> source_;
	std::string name_;
	FrameHandoff<hal::Frame> handoff_;
	hal::Waker *waker_ = nullptr;
	bool lossless_ = false;
	std::thread thread_;
	std::atomic<bool> stop_{false}, ended_{false}, fault_{false}, running_{false};
	std::atomic<uint64_t> frames_{0}, busy_{0}, gaps_{0}, corrupt_{0}, disconnects_{0},
	    reconnects_{0}, errors_{0};
	std::mutex errMutex_; // error path only
	std::string error_;
	// Frames handed back while the ring was full (never expected; bounded by the slots).
	hal::Frame overflow_[8];
	int overflowCount_ = 0;
};

} // namespace mocapi::fw
