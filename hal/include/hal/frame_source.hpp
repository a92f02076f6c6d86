#pragma once
// Frame sources: a camera (V4L2, libcamera) or a recorded stream behind one small interface.
//
// Life cycle: open() negotiates a format (what the source really delivers comes back in
// *got, which may differ from what was asked), start() begins streaming, next() hands out
// one frame at a time, each given back with release() before the source may reuse its
// buffer, stop() ends streaming (start() may follow again). All buffers are allocated in
// open(); next()/release() allocate nothing.
//
// Errors are values: every call says what happened; *err gets a sentence naming the device
// only when the call fails (kError, kDisconnected, false).
//
// Timestamps are CLOCK_MONOTONIC nanoseconds of the capture (the driver's buffer timestamp
// where it gives one, else the time the frame was dequeued), the same clock as
// hal::monotonicNs(), so two cameras' frames can be paired by time.
#include <cstdint>
#include <string>

namespace mocapi::hal {

// Pixel layouts, with the same meaning as dsp::PixelFormat (dsp/image.hpp); the firmware
// maps one to the other. kMjpeg never reaches a caller of next(): sources decode it. Nor do
// kRgb24 / kBgr24 (packed 8-bit R,G,B / B,G,R in memory, as some libcamera pipelines give):
// sources convert them to YUYV.
enum class PixelFormat : uint8_t { kYuyv, kUyvy, kNv12, kNv21, kI420, kI422, kMjpeg, kRgb24, kBgr24 };

[[nodiscard]] const char *pixelFormatName(PixelFormat f);

struct FrameFormat {
	int32_t width = 0;
	int32_t height = 0;
	PixelFormat format = PixelFormat::kYuyv; // what next() delivers (after any decoding)
	PixelFormat wire = PixelFormat::kYuyv;   // what the device sends (kMjpeg, or = format)
	int32_t fpsNum = 0;			  // frames per second as fpsNum / fpsDen
	int32_t fpsDen = 1;
	// As the source really set them (0 in a request: not asked): bytes per row of plane 0
	// as next() delivers it, and bytes of one frame as the device sends it (V4L2 sizeimage;
	// for MJPEG the largest compressed frame).
	int32_t stride = 0;
	uint32_t wireBytes = 0;
};

// One frame, valid until release(). Plane 0 is the packed image for kYuyv/kUyvy, else Y;
// plane 1 is UV/VU for kNv12/kNv21, else U; plane 2 is V for planar layouts. Strides in
// bytes.
struct Frame {
	PixelFormat format = PixelFormat::kYuyv;
	int32_t width = 0;
	int32_t height = 0;
	const uint8_t *plane[3] = {nullptr, nullptr, nullptr};
	int32_t stride[3] = {0, 0, 0};
	uint64_t captureNs = 0; // CLOCK_MONOTONIC at capture
	uint64_t arrivalNs = 0; // CLOCK_MONOTONIC when the capture thread received it (0: unknown)
	uint32_t sequence = 0;	// the source's frame counter; a jump means frames were lost
	int32_t slot = -1;	// buffer slot, for release()
};

enum class SourceEvent : uint8_t {
	kFrame,	       // *frame filled; give it back with release()
	kTimeout,      // nothing within the timeout (also while waiting to reconnect)
	kEnd,	       // a recorded stream ended
	kDisconnected, // the device went away; the source reopens it on later next() calls
	kError,	       // anything else; *err says what
};

struct SourceStats {
	uint64_t frames = 0;	     // frames handed out
	uint64_t sequenceGaps = 0;   // frames lost, counted from sequence jumps
	uint64_t corrupt = 0;	     // buffers dropped as short, flagged bad or undecodable
	uint64_t timeouts = 0;	     // next() calls that timed out
	uint64_t disconnects = 0;    // times the device went away
	uint64_t reconnects = 0;     // successful reopens after a disconnect
	uint64_t backwardsTime = 0;  // frames whose timestamp was not after the previous one
};

class FrameSource {
public:
	virtual ~FrameSource() = default;
	FrameSource() = default;
	FrameSource(const FrameSource &) = delete;
	FrameSource &operator=(const FrameSource &) = delete;

	// Opens the source and negotiates the format nearest to `want` (0 fields: the source's
	// choice). False with *err when the source cannot deliver a layout the pipeline reads.
	[[nodiscard]] virtual bool open(const FrameFormat &want, FrameFormat *got,
					std::string *err) = 0;
	[[nodiscard]] virtual bool start(std::string *err) = 0;
	// Waits up to timeoutMs (0: do not wait) for the next frame.
	[[nodiscard]] virtual SourceEvent next(int timeoutMs, Frame *frame, std::string *err) = 0;
	virtual void release(const Frame &frame) = 0;
	virtual void stop() = 0;
	// A descriptor that becomes readable when next() has something to say, for a caller's
	// poll(); -1 when the source has none (recorded streams are always ready).
	[[nodiscard]] virtual int pollFd() const { return -1; }
	[[nodiscard]] virtual const SourceStats &stats() const = 0;
	// A short name for messages and status lines (device path, camera id, file).
	[[nodiscard]] virtual const std::string &name() const = 0;
};

} // namespace mocapi::hal
