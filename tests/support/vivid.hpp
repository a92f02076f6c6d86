#pragma once
// The vivid test driver as the VM tests use it (tools/vm, label vm): each instance has an HDMI
// capture node (index 0) and an HDMI output node (index 1) that loops back to it. Linux only;
// the nodes exist only inside the test VM.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mocapi::test {

// vivid's own controls (drivers/media/test-drivers/vivid/vivid-ctrls.c).
inline constexpr uint32_t kVividBase = 0x00f00000 | 0xf000;
inline constexpr uint32_t kVividOsdTextMode = kVividBase + 1;   // 2: no text over the picture
inline constexpr uint32_t kVividLoopVideo = kVividBase + 37;
inline constexpr uint32_t kVividDvSignalMode = kVividBase + 62; // 0 current timings, 4 selected timings
inline constexpr uint32_t kVividDvTimings = kVividBase + 63;    // the selected timings (a menu)
inline constexpr uint32_t kVividPercDropped = kVividBase + 64;
inline constexpr uint32_t kVividDisconnect = kVividBase + 65;

// /dev/v4l/by-id/vivid-00<instance>-video-index<index>: index 0 capture, 1 output.
[[nodiscard]] std::string vividNode(int instance, int index);

// A vivid HDMI output fed from memory by mmap streaming, set to its capture input's timings
// and format (the loopback needs them equal).
class VividOutput {
public:
	VividOutput() = default;
	VividOutput(const VividOutput &) = delete;
	VividOutput &operator=(const VividOutput &) = delete;
	~VividOutput();

	// Opens the instance's output with `buffers` mmap buffers (at least 2, at most that many).
	// False with *err on failure.
	[[nodiscard]] bool open(int instance, uint32_t buffers, std::string *err);
	// Takes back the buffers already shown; true when one is free.
	bool ready();
	// Queues one frame on the longest-free buffer (after ready()), starting the stream with
	// the first. False when no buffer is free, or with *err on a driver error.
	bool push(const std::vector<uint8_t> &frame, std::string *err);

private:
	bool fail(const std::string &what, std::string *err);

	int fd_ = -1;
	uint32_t size_ = 0;
	bool streaming_ = false;
	std::vector<std::pair<uint8_t *, size_t>> maps_;
	std::vector<int> free_;  // buffer indices, longest free first
};

// A take's planar 4:2:2 Y4M frames re-laid as YUYV (the same samples), what the output takes.
// Sets *width, *height when given; empty if the file cannot be read or is not 4:2:2.
[[nodiscard]] std::vector<std::vector<uint8_t>> yuyvFrames(const std::string &y4m, int *width = nullptr,
							   int *height = nullptr);

} // namespace mocapi::test
