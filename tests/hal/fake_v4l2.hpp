#pragma once
// A fake V4L2 kernel under hal::V4l2Io: one capture device with scripted frames and faults
// (short buffers, error flags, timestamps, EAGAIN storms, unplugging, a format changed by the
// driver), a fake clock, and counters of what the backend asked for.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <linux/videodev2.h>

#include "hal/v4l2_io.hpp"

namespace mocapi::test {

class FakeV4l2 : public hal::V4l2Io {
public:
	struct Mode {
		uint32_t fourcc;
		uint32_t width, height;
		std::vector<uint32_t> fps; // discrete rates, frames per second
	};
	struct Control {
		int32_t minimum = 0, maximum = 255, step = 1, def = 0, value = 0;
		uint32_t type = V4L2_CTRL_TYPE_INTEGER;
		bool readOnly = false;
		bool ignoresWrites = false; // accepts S_CTRL but keeps its value
	};
	// One scripted event, consumed in order by poll()/DQBUF.
	struct Step {
		enum Kind { kFrame, kEagain, kUnplug, kSourceChange } kind = kFrame;
		Step() = default;
		explicit Step(Kind k, std::vector<uint8_t> d = {}) : kind(k), data(std::move(d)) {}
		std::vector<uint8_t> data; // copied into the buffer
		int64_t bytesUsed = -1;	   // -1: data.size()
		uint32_t flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
		uint64_t timestampNs = 0; // 0: the fake clock
		int64_t sequence = -1;	  // -1: the next one
		int count = 1;		  // kEagain: how many DQBUF calls answer EAGAIN
		uint64_t absentNs = 0;	  // kUnplug: how long the node is gone (0: until replug())
	};

	FakeV4l2();

	// Device description (set before the source opens it).
	std::set<std::string> paths{"/dev/video0"};
	uint32_t caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
	std::vector<Mode> modes;
	std::map<uint32_t, Control> controls;
	uint32_t strideExtra = 0; // padding the driver adds to each row
	uint32_t maxBuffers = 4;
	// The UVC rule: a manual exposure is refused (EACCES) while auto exposure is on.
	bool exposureNeedsManual = true;

	std::deque<Step> script;
	void frame(std::vector<uint8_t> data) { script.push_back(Step{Step::kFrame, std::move(data)}); }
	void replug() { present_ = true; }
	// The driver switches to another size by itself (G_FMT then reports it); S_FMT back to
	// the old one is refused when `sticky`.
	void changeFormat(uint32_t w, uint32_t h, bool sticky);

	// Observations.
	int opens = 0, sformats = 0, streamons = 0, reqbufs = 0;
	std::vector<uint64_t> openTimes;
	int openDescriptors() const { return int(openFds_.size()); }
	int mappings() const { return int(maps_.size()); }
	uint32_t fourcc() const { return fmt_.pixelformat; }
	uint32_t width() const { return fmt_.width; }
	uint32_t height() const { return fmt_.height; }
	uint32_t bytesPerLine() const { return fmt_.bytesperline; }
	uint32_t sizeImage() const { return fmt_.sizeimage; }
	uint64_t now = 1'000'000'000;

	// V4l2Io
	int open(const char *path) override;
	void close(int fd) override;
	int ioctl(int fd, unsigned long request, void *arg) override;
	int poll(int fd, short events, int timeoutMs, short *revents) override;
	void *mmap(int fd, size_t length, int64_t offset) override;
	void munmap(void *addr, size_t length) override;
	uint64_t nowNs() override { return now; }
	void sleepNs(uint64_t ns) override { now += ns; }

private:
	struct Buffer {
		std::shared_ptr<std::vector<uint8_t>> mem;
		bool queued = false;
	};
	bool alive(int fd) const;
	void setFormat(v4l2_pix_format *p);
	void resetControls();
	void updatePresence();
	int dqbuf(v4l2_buffer *b);

	bool present_ = true;
	uint64_t replugAt_ = 0;
	int generation_ = 0; // descriptors of an earlier generation are dead (ENODEV)
	std::map<int, int> openFds_; // fd -> generation
	int nextFd_ = 10;
	v4l2_pix_format fmt_{};
	uint32_t fpsNow_ = 0;
	bool changed_ = false, sticky_ = false;
	uint32_t changedW_ = 0, changedH_ = 0;
	bool eventPending_ = false;
	bool streaming_ = false;
	uint32_t sequence_ = 0;
	int eagainLeft_ = 0;
	std::vector<Buffer> buffers_;
	std::deque<int> queue_;
	std::map<void *, std::shared_ptr<std::vector<uint8_t>>> maps_;
};

} // namespace mocapi::test
