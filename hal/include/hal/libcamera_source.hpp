#pragma once
// libcamera cameras (Raspberry Pi camera modules; vimc in the test VM) behind hal::FrameSource.
// An optional part of hal, built when pkg-config finds libcamera (Debian 12's 0.0.3 or the
// Raspberry Pi fork); without it makeLibcameraSource() returns null with "built without
// libcamera".
//
// Buffers and requests are made once in open(): bufferCount buffers (at least 4), one request
// each, reused for the life of the source. libcamera completes requests on its own thread; the
// callback only puts the request's index into a lock-free ring and bumps an eventfd
// (pollFd()), next() does the rest on the caller's thread. A pipeline that gives packed RGB
// (vimc) is converted to YUYV (BT.601, limited range) in next(), into one buffer per request
// (2 * width * height bytes each) allocated in open().
//
// Exposure and white balance: the camera's own AE/AWB run for the first kSettleFrames frames
// (or until its metadata says AE has converged, after at least kMinSettleFrames); then the
// exposure time, analogue gain and colour gains it reached are set as fixed values with AE
// and AWB off, so marker colours stay stable. Cameras without those controls (vimc) are
// left as they are; exposureState() says which happened.
//
// Disconnect: a camera libcamera reports removed (Camera::disconnected, cameraRemoved), whose
// requests cannot be queued or are cancelled while streaming, or which completes none of its
// queued requests for 2 s (a device gone without udev to tell libcamera) is reported once as
// kDisconnected. Later next() calls reopen the same camera id with back-off (0.1 s doubling to
// 5 s; reconnectError() says why an attempt failed), once every frame handed out is released:
// the same configuration, the frame rate and, when the exposure was already locked, the same
// fixed exposure, gain and colour gains. A camera manager no other source shares is made anew
// for each attempt, so the devices are enumerated again; Frame::sequence continues across
// reopens. libcamera learns of removed and added devices from udev only: a camera lost while
// libcamera still counts it as present (no udev, or a device that hung) cannot be stopped
// (libcamera 0.0.3 aborts with requests left queued), so it is left untouched until libcamera
// reports it removed, and kept for the life of the process if it never does; reconnectError()
// says so meanwhile.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/frame_source.hpp"

namespace mocapi::hal {

enum class ExposureState : uint8_t { kSettling, kLocked, kNotAdjustable };

class LibcameraSource : public FrameSource {
public:
	static constexpr int kSettleFrames = 30;
	static constexpr int kMinSettleFrames = 5;
	[[nodiscard]] virtual ExposureState exposureState() const = 0;
	// Why the last reconnection attempt failed (empty once one succeeded).
	[[nodiscard]] virtual const std::string &reconnectError() const = 0;
};

// A source for the camera with libcamera id `cameraId` ("" = the first one). Opening happens in
// open(): "libcamera found no camera" when there is none.
[[nodiscard]] std::unique_ptr<LibcameraSource> makeLibcameraSource(const std::string &cameraId,
								   std::string *err);

// The ids of the cameras libcamera sees (for `mocapi cameras`). False with *err when libcamera
// cannot start or is not built in.
[[nodiscard]] bool listLibcameraCameras(std::vector<std::string> *ids, std::string *err);

// A camera as `mocapi cameras` shows it: its id, model and location (the camera's properties,
// "" when it has none), and per pixel layout of its video stream the sizes it offers.
struct LibcameraCameraInfo {
	struct Size {
		int32_t width = 0;
		int32_t height = 0;
	};
	struct Format {
		std::string name;  // libcamera's name ("YUYV", "RGB888", ...)
		bool read = false; // a layout mocapi reads (packed RGB is converted to YUYV)
		Size min, max;	   // the range of sizes
		std::vector<Size> sizes; // the sizes it lists (may be empty for a range)
	};
	std::string id;
	std::string model;
	std::string location; // "front", "back", "external" or ""
	std::vector<Format> formats;
	std::string error; // why the stream's formats could not be read
};

[[nodiscard]] bool describeLibcameraCameras(std::vector<LibcameraCameraInfo> *cameras,
					    std::string *err);

// "libcamera 0.0.3" (the library's own version) or "none (built without libcamera)".
[[nodiscard]] std::string libcameraBackend();

} // namespace mocapi::hal
