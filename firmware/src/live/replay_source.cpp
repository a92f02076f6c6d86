#include "live/replay_source.hpp"

#include <cstring>

#include "hal/clock.hpp"
#include "take/take.hpp"

namespace mocapi::fw {

bool toDspFormat(hal::PixelFormat f, dsp::PixelFormat *out)
{
	switch (f) {
	case hal::PixelFormat::kYuyv:
		*out = dsp::PixelFormat::kYuyv;
		return true;
	case hal::PixelFormat::kUyvy:
		*out = dsp::PixelFormat::kUyvy;
		return true;
	case hal::PixelFormat::kNv12:
		*out = dsp::PixelFormat::kNv12;
		return true;
	case hal::PixelFormat::kNv21:
		*out = dsp::PixelFormat::kNv21;
		return true;
	case hal::PixelFormat::kI420:
		*out = dsp::PixelFormat::kI420;
		return true;
	case hal::PixelFormat::kI422:
		*out = dsp::PixelFormat::kI422;
		return true;
	case hal::PixelFormat::kMjpeg:
	case hal::PixelFormat::kRgb24:
	case hal::PixelFormat::kBgr24:
		return false;
	}
	return false;
}

hal::PixelFormat toHalFormat(dsp::PixelFormat f)
{
	switch (f) {
	case dsp::PixelFormat::kYuyv:
		return hal::PixelFormat::kYuyv;
	case dsp::PixelFormat::kUyvy:
		return hal::PixelFormat::kUyvy;
	case dsp::PixelFormat::kNv12:
		return hal::PixelFormat::kNv12;
	case dsp::PixelFormat::kNv21:
		return hal::PixelFormat::kNv21;
	case dsp::PixelFormat::kI420:
		return hal::PixelFormat::kI420;
	case dsp::PixelFormat::kI422:
		return hal::PixelFormat::kI422;
	}
	return hal::PixelFormat::kI420;
}

dsp::ImageView frameView(const hal::Frame &f)
{
	dsp::PixelFormat d = dsp::PixelFormat::kI420;
	(void)toDspFormat(f.format, &d);
	return dsp::ImageView{d,	  f.plane[0],  f.stride[0], f.plane[1], f.stride[1],
			      f.plane[2], f.stride[2], f.width,	    f.height};
}

ReplayFrameSource::ReplayFrameSource(ReplaySourceOptions opt) : opt_(std::move(opt))
{
}

bool ReplayFrameSource::reopen(std::string *err)
{
	reader_ = std::make_unique<Y4mReader>();
	return reader_->open(opt_.file, err);
}

bool ReplayFrameSource::open(const hal::FrameFormat &want, hal::FrameFormat *got, std::string *err)
{
	if (!reopen(err))
		return false;
	width_ = reader_->width();
	height_ = reader_->height();
	if ((want.width && want.width != width_) || (want.height && want.height != height_)) {
		*err = opt_.file + ": the recording is " + std::to_string(width_) + "x" +
		       std::to_string(height_) + ", the configuration asks for " +
		       std::to_string(want.width) + "x" + std::to_string(want.height);
		return false;
	}
	fpsNum_ = reader_->fpsNum();
	fpsDen_ = reader_->fpsDen();
	if (!opt_.timestamps.empty()) {
		if (!loadTimestamps(opt_.timestamps, &ts_, err))
			return false;
		if (ts_.empty()) {
			*err = opt_.timestamps + ": no timestamps";
			return false;
		}
	} else if (fpsNum_ <= 0 || fpsDen_ <= 0) {
		*err = opt_.file + ": no frame rate (F tag) and no timestamps file";
		return false;
	}
	format_ = toHalFormat(reader_->format());
	bytes_ = frameBytes(reader_->format(), width_, height_);
	mem_.assign(size_t(bytes_) * kSlots, 0);
	got->width = width_;
	got->height = height_;
	got->format = got->wire = format_;
	got->fpsNum = fpsNum_ > 0 ? fpsNum_ : 30;
	got->fpsDen = fpsNum_ > 0 ? fpsDen_ : 1;
	return true;
}

bool ReplayFrameSource::start(std::string *)
{
	if (!started_) {
		epochNs_ = opt_.epochNs && *opt_.epochNs ? *opt_.epochNs : hal::monotonicNs();
		started_ = true;
	}
	return true;
}

void ReplayFrameSource::stop()
{
}

uint64_t ReplayFrameSource::frameUs(int64_t k) const
{
	if (!ts_.empty()) {
		if (size_t(k) < ts_.size())
			return ts_[size_t(k)] - ts_[0];
		// Beyond the sidecar (checked at the end of the pass): keep the last spacing.
		const uint64_t step = ts_.size() > 1 ? ts_.back() - ts_[ts_.size() - 2] : 33333;
		return ts_.back() - ts_[0] + step * uint64_t(k - int64_t(ts_.size()) + 1);
	}
	return frameTimeUs(k, fpsNum_, fpsDen_);
}

hal::SourceEvent ReplayFrameSource::next(int timeoutMs, hal::Frame *frame, std::string *err)
{
	if (!started_) {
		*err = opt_.file + ": next() before start()";
		return hal::SourceEvent::kError;
	}
	if (ended_)
		return hal::SourceEvent::kEnd;
	if (!havePending_) {
		int slot = -1;
		for (int s = 0; s < kSlots; ++s)
			if (!busy_[s]) {
				slot = s;
				break;
			}
		if (slot < 0) {
			// Every buffer is held by the caller: like a camera with no queued buffer.
			++stats_.timeouts;
			return hal::SourceEvent::kTimeout;
		}
		dsp::ImageView v;
		FrameReader::Result r = reader_->next(&v, err);
		if (r == FrameReader::Result::kEnd) {
			if (!ts_.empty() && size_t(index_) != ts_.size()) {
				*err = opt_.timestamps + ": " + std::to_string(ts_.size()) +
				       " timestamps for " + std::to_string(index_) + " frames";
				return hal::SourceEvent::kError;
			}
			if (!opt_.loop || index_ == 0) {
				ended_ = true;
				return hal::SourceEvent::kEnd;
			}
			// The next pass starts one frame period after this pass's last frame.
			loopOffsetUs_ += frameUs(index_);
			index_ = 0;
			if (!reopen(err))
				return hal::SourceEvent::kError;
			r = reader_->next(&v, err);
		}
		if (r != FrameReader::Result::kFrame) {
			if (r == FrameReader::Result::kEnd)
				*err = opt_.file + ": no frames";
			return hal::SourceEvent::kError;
		}
		// Copy the planes into the slot (tight strides, the file's layout).
		uint8_t *dst = mem_.data() + size_t(slot) * size_t(bytes_);
		const int cw = (width_ + 1) / 2;
		const int ch = format_ == hal::PixelFormat::kI420 ? (height_ + 1) / 2 : height_;
		uint8_t *y = dst, *u = y + size_t(width_) * size_t(height_),
			*w = u + size_t(cw) * size_t(ch);
		for (int row = 0; row < height_; ++row)
			std::memcpy(y + size_t(row) * size_t(width_),
				    v.plane0 + ptrdiff_t(row) * v.stride0, size_t(width_));
		for (int row = 0; row < ch; ++row) {
			std::memcpy(u + size_t(row) * size_t(cw),
				    v.plane1 + ptrdiff_t(row) * v.stride1, size_t(cw));
			std::memcpy(w + size_t(row) * size_t(cw),
				    v.plane2 + ptrdiff_t(row) * v.stride2, size_t(cw));
		}
		busy_[slot] = true;
		havePending_ = true;
		pendingSlot_ = slot;
		pendingNs_ = epochNs_ + (loopOffsetUs_ + frameUs(index_)) * 1000u;
	}
	if (opt_.realtime) {
		const uint64_t now = hal::monotonicNs();
		if (pendingNs_ > now) {
			const uint64_t limit =
			    now + uint64_t(timeoutMs > 0 ? timeoutMs : 0) * 1'000'000u;
			if (pendingNs_ > limit) {
				hal::sleepUntilNs(limit);
				++stats_.timeouts;
				return hal::SourceEvent::kTimeout;
			}
			hal::sleepUntilNs(pendingNs_);
		}
	}
	const int slot = pendingSlot_;
	uint8_t *dst = mem_.data() + size_t(slot) * size_t(bytes_);
	const int cw = (width_ + 1) / 2;
	const int ch = format_ == hal::PixelFormat::kI420 ? (height_ + 1) / 2 : height_;
	frame->format = format_;
	frame->width = width_;
	frame->height = height_;
	frame->plane[0] = dst;
	frame->plane[1] = dst + size_t(width_) * size_t(height_);
	frame->plane[2] = frame->plane[1] + size_t(cw) * size_t(ch);
	frame->stride[0] = width_;
	frame->stride[1] = frame->stride[2] = cw;
	frame->captureNs = pendingNs_;
	frame->sequence = sequence_++;
	frame->slot = slot;
	havePending_ = false;
	++index_;
	++stats_.frames;
	return hal::SourceEvent::kFrame;
}

void ReplayFrameSource::release(const hal::Frame &frame)
{
	if (frame.slot >= 0 && frame.slot < kSlots)
		busy_[frame.slot] = false;
}

} // namespace mocapi::fw
