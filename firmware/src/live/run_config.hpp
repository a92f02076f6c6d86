#pragma once
// The daemon's configuration (`mocapi run --config FILE`): one INI file, every key documented
// in live/run.conf.example. It names the board file (which names the devices and the GPIO
// roles, boards/README.md), the two cameras, their settings, the outputs, and the files the
// pipeline reads: the calibration (calib.txt), the detection settings (a take's mocapi.conf:
// marker colours, background, detect, tracker and filter sections) and the background
// directory (left_bg.y4m, right_bg.y4m, as in a take). `mocapi record` copies those files into
// the take it writes, so replay reads exactly what the daemon used.
//
// Relative paths are relative to the directory of the file that names them.
#include <cstdint>
#include <string>

#include "hal/frame_source.hpp"
#include "hal/gpio.hpp"

namespace mocapi::fw {

enum class SourceKind : uint8_t { kReplay, kV4l2, kLibcamera };

struct CameraConfig {
	SourceKind kind = SourceKind::kReplay;
	std::string device;	// v4l2: device node (by-path / by-id); libcamera: camera id
	int32_t input = -1;	// v4l2: input index (VIDIOC_S_INPUT); -1 = the current one
	std::string file;	// replay: Y4M stream
	std::string timestamps; // replay: .ts sidecar ("" = the frame rate)
	std::string empty;	// replay: the empty scene, played while learning the background
};

// Camera controls; -1 (or kAsIs) leaves the driver's value.
struct CameraControls {
	int32_t exposureUs = -1;    // manual exposure, microseconds (auto exposure off)
	int32_t gain = -1;	    // analogue gain, driver units
	int32_t whiteBalanceK = -1; // manual white balance temperature, kelvin (auto off)
	enum class PowerLine : uint8_t { kAsIs, kOff, k50Hz, k60Hz } powerLine = PowerLine::kAsIs;
	// Further V4L2 controls by ID, applied last (a driver's own controls).
	static constexpr int kMaxExtra = 6;
	struct Extra {
		uint32_t id = 0;
		int32_t value = 0;
	} extra[kMaxExtra];
	int extraCount = 0;
};

struct RunConfig {
	std::string path;      // the file read
	std::string boardPath; // "" = none
	CameraConfig camera[2];
	hal::FrameFormat video; // width, height, fps, format asked for (0: the source's choice)
	bool formatSet = false;
	CameraControls controls;
	// [replay]
	bool realtime = true; // pace = realtime | max (lossless, as fast as the pipeline runs)
	bool loop = false;
	// [pairing]
	uint64_t maxSkewNs = 0; // 0 = half a frame period
	// [output]
	std::string udp, udpBind, serial;
	std::string vmc;	    // HOST:PORT of a VMC receiver ("" = none)
	std::string bvh;	    // the tracked motion as BVH, written at the end ("" = none)
	uint32_t bvhFrames = 18000; // frames kept for the BVH (storage reserved at start-up)
	// [run]
	std::string calibration, detection, backgroundDir;
	bool startTracking = true; // start = tracking | idle
	int backgroundFrames = 30;
	uint64_t statusIntervalNs = 5'000'000'000u;
	// [gpio.status-led], [gpio.button] of the board file (chip "fake" or absent: none)
	bool haveLed = false, haveButton = false;
	hal::GpioLineSpec led, button;

	[[nodiscard]] std::string leftBgPath() const { return backgroundDir + "/left_bg.y4m"; }
	[[nodiscard]] std::string rightBgPath() const { return backgroundDir + "/right_bg.y4m"; }
};

// Parses `text` (the contents of `fileName`); a board file it names is read from disk.
// Errors: "FILE:LINE: [section] key: what is wrong", or "FILE: missing ..." for absent items.
[[nodiscard]] bool parseRunConfig(const std::string &text, const std::string &fileName,
				  RunConfig *out, std::string *err);
[[nodiscard]] bool loadRunConfig(const std::string &path, RunConfig *out, std::string *err);

[[nodiscard]] const char *sourceKindName(SourceKind k);

} // namespace mocapi::fw
