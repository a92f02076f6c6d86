#pragma once
// V4L2 capture (USB UVC webcams, HDMI receivers) as a hal::FrameSource.
//
// open(): keeps the caller's link, else the node's stable name (/dev/v4l/by-path, by-id), for
// reopening; checks VIDIOC_QUERYCAP (single-planar capture + streaming); selects the input
// (HDMI inputs: the DV timings matching the wanted size and rate); negotiates YUYV, UYVY,
// NV12 or NV21, or MJPEG when asked for or when it is the only way to the wanted size and
// rate; reads back what the driver really set (size, stride, image size, frame rate from
// VIDIOC_G_PARM) into *got; applies the camera settings by control ID, each read back and
// reported in controls(); allocates the mmap buffers.
//
// next(): polls with the timeout, dequeues; drops (and counts as corrupt) buffers flagged
// V4L2_BUF_FLAG_ERROR, shorter than one image, or MJPEG that does not decode; counts sequence
// jumps and timestamps that do not advance. Timestamps are the driver's when it says they are
// CLOCK_MONOTONIC, else the dequeue time. An unplugged device (ENODEV, POLLERR/POLLHUP) is
// reported once as kDisconnected; later next() calls reopen it by its stable path with back-off
// (0.1 s doubling to 5 s), restoring the format and every control. A format the driver changed
// by itself (V4L2_EVENT_SOURCE_CHANGE) is reported once as kError and then handled the same way.
// Frame::sequence continues across reopens.
//
// Memory: the driver's mmap buffers (buffers() x image size, kernel memory, mapped in open());
// for MJPEG also buffers() x width x height x 2 bytes of decoded planes (4:2:2 sized, also for
// 4:2:0) and one TurboJPEG handle, allocated in open(). next()/release() allocate nothing.
//
// Frames still held when the device goes away stay readable until released; the source
// reopens only once all of them are released. A caller holding every buffer starves the
// driver: next() then times out (and the driver counts the frames it could not deliver).
// pollFd() is -1 while the device is away: poll with a timeout and call next() meanwhile.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hal/frame_source.hpp"
#include "hal/v4l2_io.hpp"

namespace mocapi::hal {

// Camera settings applied by control ID so marker colours stay stable. -1 (0 for the
// power-line frequency): leave the camera's value.
struct CameraSettings {
	// Auto exposure (V4L2_CID_EXPOSURE_AUTO = manual), exposure auto-priority, auto gain,
	// auto white balance and auto focus off.
	bool manual = true;
	int32_t exposure = -1;	    // V4L2_CID_EXPOSURE_ABSOLUTE, in 100 us units
	int32_t gain = -1;	    // V4L2_CID_GAIN
	int32_t whiteBalanceK = -1; // V4L2_CID_WHITE_BALANCE_TEMPERATURE, kelvin
	int32_t powerLineHz = 0;    // V4L2_CID_POWER_LINE_FREQUENCY: 50 or 60
	// Further controls by ID (brightness, contrast, ...), applied last.
	struct Extra {
		uint32_t id = 0;
		int32_t value = 0;
	};
	static constexpr int kMaxExtra = 8;
	std::array<Extra, kMaxExtra> extra{};
	int32_t extraCount = 0;
};

enum class ControlStatus : uint8_t {
	kSet,	   // set and read back equal
	kAdjusted, // set, but the camera holds another value (range, step, or its own choice)
	kMissing,  // the camera has no such control (a warning: the rest still applies)
	kRefused,  // read-only, or the driver refused the value (*error says why)
};

[[nodiscard]] const char *controlStatusName(ControlStatus s);

struct ControlResult {
	uint32_t id = 0;
	const char *name = ""; // a constant string: "exposure", "gain", ... or "control"
	int32_t want = 0;
	int32_t got = 0; // read back
	ControlStatus status = ControlStatus::kMissing;
	int error = 0; // errno of a refused VIDIOC_S_CTRL/G_CTRL
};

struct V4l2Options {
	std::string path;   // /dev/videoN, a /dev/v4l/by-path|by-id link or another link to the node
	int32_t input = -1; // VIDIOC_S_INPUT index; -1: the current input
	bool allowMjpeg = true;
	int32_t buffers = 4; // mmap buffers asked for (the driver gives 2..kMaxBuffers)
	CameraSettings settings;
	V4l2Io *io = nullptr;		 // nullptr: the real kernel
	std::string v4lDir = "/dev/v4l"; // where the stable links live
};

class MjpegDecoder;

class V4l2Source final : public FrameSource {
public:
	static constexpr int kMaxBuffers = 8;
	static constexpr int kMaxControls = 9 + CameraSettings::kMaxExtra;

	explicit V4l2Source(V4l2Options options);
	~V4l2Source() override;

	[[nodiscard]] bool open(const FrameFormat &want, FrameFormat *got,
				std::string *err) override;
	[[nodiscard]] bool start(std::string *err) override;
	[[nodiscard]] SourceEvent next(int timeoutMs, Frame *frame, std::string *err) override;
	void release(const Frame &frame) override;
	void stop() override;
	[[nodiscard]] int pollFd() const override { return fd_; } // -1 while reconnecting
	[[nodiscard]] const SourceStats &stats() const override { return stats_; }
	[[nodiscard]] const std::string &name() const override { return name_; }

	// What each control did at the last (re)open.
	[[nodiscard]] std::span<const ControlResult> controls() const
	{
		return {controls_.data(), size_t(controlCount_)};
	}
	[[nodiscard]] const std::string &stablePath() const { return stablePath_; }
	[[nodiscard]] const std::string &card() const { return card_; }
	[[nodiscard]] int buffers() const { return bufferCount_; }
	// Why the last reconnection attempt failed (empty once one succeeded).
	[[nodiscard]] const std::string &reconnectError() const { return reconnectError_; }

private:
	struct Slot {
		uint8_t *map = nullptr;
		size_t length = 0;
		bool queued = false;
		bool held = false;  // handed out, not yet released
		bool stale = false; // mapping of a device that went away, unmapped on release
	};
	struct Geometry {
		uint32_t fourcc = 0;
		int32_t width = 0, height = 0;
		uint32_t stride = 0, sizeImage = 0;
		uint32_t fpsNum = 0, fpsDen = 1;
	};

	bool openDevice(bool reopen, std::string *err);
	void closeDevice();
	bool selectInput(std::string *err);
	bool chooseDvTimings(const FrameFormat &want, std::string *err);
	bool negotiate(const FrameFormat &want, std::string *err);
	bool trySetFormat(uint32_t fourcc, int32_t w, int32_t h, Geometry *g, std::string *err);
	void setFrameRate(const FrameFormat &want, Geometry *g);
	void applyControls();
	void applyControl(uint32_t id, const char *name, int32_t value);
	bool mapBuffers(std::string *err);
	bool queueAll(std::string *err);
	bool streamOn(std::string *err);
	SourceEvent lost(bool disconnect, const std::string &why, std::string *err);
	SourceEvent reconnect(int timeoutMs, uint64_t deadline);
	bool formatStillOurs(std::string *why);
	bool fill(int index, uint32_t bytesUsed, Frame *frame);
	void requeue(int index);
	[[nodiscard]] bool anyStale() const;
	[[nodiscard]] bool decodes() const;

	V4l2Options opt_;
	V4l2Io *io_;
	std::string name_, stablePath_, card_, reconnectError_;
	int fd_ = -1;
	bool opened_ = false;	 // open() succeeded (the source exists, possibly reconnecting)
	bool streaming_ = false; // between start() and stop()
	bool gone_ = false;	 // device lost; reopening on next()
	bool dv_ = false;	 // the input uses DV timings
	uint32_t dvWidth_ = 0, dvHeight_ = 0;
	uint64_t dvPixelClock_ = 0;
	FrameFormat got_;
	Geometry geo_;
	int bufferCount_ = 0;
	std::array<Slot, kMaxBuffers> slots_{};
	std::vector<uint8_t> decoded_; // MJPEG output, bufferCount_ x planeBytes_
	size_t planeBytes_ = 0;
	MjpegDecoder *mjpeg_ = nullptr;
	std::array<ControlResult, kMaxControls> controls_{};
	int controlCount_ = 0;
	SourceStats stats_;
	bool haveLast_ = false;
	uint32_t lastDriverSeq_ = 0;
	uint32_t lastSeq_ = 0;
	uint32_t seqOffset_ = 0;
	bool rebase_ = false; // the next frame after a reopen re-bases the sequence
	uint64_t lastNs_ = 0;
	uint64_t backoffNs_ = 0, nextAttemptNs_ = 0;
};

// `mocapi cameras`: what the V4L2 capture devices offer.
struct CameraFrameSize {
	int32_t width = 0, height = 0;
	// Frame rates as fpsNum/fpsDen, fastest first; empty when the driver lists none.
	std::vector<std::array<uint32_t, 2>> fps;
	bool stepwise = false; // a range: width/height are the maximum
	int32_t minWidth = 0, minHeight = 0;
};
struct CameraPixelFormat {
	uint32_t fourcc = 0;
	std::string description;
	bool compressed = false;
	std::vector<CameraFrameSize> sizes;
};
struct CameraControlInfo {
	uint32_t id = 0;
	const char *name = "";
	bool present = false;
	int32_t minimum = 0, maximum = 0, step = 0, defaultValue = 0, value = 0;
	bool readOnly = false, inactive = false;
	std::vector<std::string> menu; // menu items "index: name" for menu controls
};
struct CameraInputInfo {
	int32_t index = 0;
	std::string name;
	bool dvTimings = false;
};
struct CameraInfo {
	std::string node;		      // /dev/videoN
	std::vector<std::string> stableNames; // /dev/v4l/by-path/..., /dev/v4l/by-id/...
	std::string driver, card, bus;
	std::string error; // why it could not be queried (empty: fine)
	std::vector<CameraInputInfo> inputs;
	std::vector<CameraPixelFormat> formats; // of the current input
	std::vector<CameraControlInfo> controls; // the ones mocapi sets
};

// Video capture devices under devDir (video* nodes; output-only and metadata nodes left out),
// in node order. Not for the per-frame path: allocates freely.
[[nodiscard]] std::vector<CameraInfo> listCameras(V4l2Io &io, const std::string &devDir = "/dev");

// The stable names (by-path first, then by-id) linking to `node` under v4lDir.
[[nodiscard]] std::vector<std::string> stableNames(const std::string &node,
						   const std::string &v4lDir);

// "YUYV", "MJPG", ... for a V4L2 fourcc.
[[nodiscard]] std::string fourccName(uint32_t fourcc);

} // namespace mocapi::hal
