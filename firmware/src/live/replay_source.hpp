#pragma once
// A recorded camera: one Y4M stream of a take behind hal::FrameSource, so a take stands in
// for a live camera (the tests' path, and debugging a recorded session through the daemon).
//
// Timestamps: frame k is captured at epochNs + (t_k - t_0) * 1000, t_k from the .ts sidecar
// (microseconds, take/README.md) or from the frame rate; the two cameras of one take share
// epochNs, so their frames pair exactly as the take pairs them. Realtime: next() waits until
// a frame's capture time (as a camera would); otherwise frames are ready at once. Loop: the
// stream starts again after its last frame, its times continuing one frame period later.
//
// Memory: kSlots frame buffers of frameBytes(format, W, H) each, allocated in open();
// next()/release() allocate nothing.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/frame_source.hpp"
#include "take/y4m.hpp"

namespace mocapi::fw {

struct ReplaySourceOptions {
	std::string file;	// Y4M
	std::string timestamps; // .ts sidecar; "" = the frame rate
	bool realtime = true;
	bool loop = false;
	// Capture time of the first frame, read at start(): shared by the cameras of one take
	// (null or 0: the time of start()).
	const uint64_t *epochNs = nullptr;
};

class ReplayFrameSource final : public hal::FrameSource {
public:
	static constexpr int kSlots = 6;

	explicit ReplayFrameSource(ReplaySourceOptions opt);
	// Opens the file; `want` must match its size where given (a recorded stream cannot be
	// scaled) and its rate is reported as the file's.
	[[nodiscard]] bool open(const hal::FrameFormat &want, hal::FrameFormat *got,
				std::string *err) override;
	[[nodiscard]] bool start(std::string *err) override;
	[[nodiscard]] hal::SourceEvent next(int timeoutMs, hal::Frame *frame,
					    std::string *err) override;
	void release(const hal::Frame &frame) override;
	void stop() override;
	[[nodiscard]] const hal::SourceStats &stats() const override { return stats_; }
	[[nodiscard]] const std::string &name() const override { return opt_.file; }

private:
	[[nodiscard]] bool reopen(std::string *err);
	[[nodiscard]] uint64_t frameUs(int64_t k) const;

	ReplaySourceOptions opt_;
	std::unique_ptr<Y4mReader> reader_;
	std::vector<uint64_t> ts_;
	int fpsNum_ = 0, fpsDen_ = 0;
	hal::PixelFormat format_ = hal::PixelFormat::kI422;
	int width_ = 0, height_ = 0;
	int64_t bytes_ = 0;
	std::vector<uint8_t> mem_;
	bool busy_[kSlots] = {};
	bool started_ = false, ended_ = false;
	uint64_t epochNs_ = 0;
	uint64_t loopOffsetUs_ = 0; // added to the times of the current pass
	int64_t index_ = 0;	    // frames handed out in this pass
	uint32_t sequence_ = 0;
	bool havePending_ = false; // a frame read but not yet due (realtime)
	int32_t pendingSlot_ = -1;
	uint64_t pendingNs_ = 0;
	hal::SourceStats stats_;
};

// hal <-> dsp layouts (the same meaning). False for kMjpeg, which never reaches the pipeline.
[[nodiscard]] bool toDspFormat(hal::PixelFormat f, dsp::PixelFormat *out);
[[nodiscard]] hal::PixelFormat toHalFormat(dsp::PixelFormat f);
// The dsp view of a frame.
[[nodiscard]] dsp::ImageView frameView(const hal::Frame &f);

} // namespace mocapi::fw
