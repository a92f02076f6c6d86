#include "live/capture.hpp"

#include "hal/clock.hpp"

namespace mocapi::fw {

CameraCapture::~CameraCapture()
{
	stop();
}

bool CameraCapture::open(std::unique_ptr<hal::FrameSource> source, const hal::FrameFormat &want,
			 hal::FrameFormat *got, std::string *err)
{
	source_ = std::move(source);
	name_ = source_->name();
	return source_->open(want, got, err);
}

bool CameraCapture::start(hal::Waker *waker, bool lossless, std::string *err)
{
	waker_ = waker;
	lossless_ = lossless;
	if (!source_->start(err))
		return false;
	running_ = true;
	thread_ = std::thread([this] { run(); });
	return true;
}

void CameraCapture::run()
{
	std::string err;
	hal::Frame f, d;
	while (!stop_.load(std::memory_order_acquire)) {
		while (handoff_.takeReturned(&d))
			source_->release(d);
		const hal::SourceEvent ev = source_->next(100, &f, &err);
		const hal::SourceStats &s = source_->stats();
		gaps_.store(s.sequenceGaps, std::memory_order_relaxed);
		corrupt_.store(s.corrupt, std::memory_order_relaxed);
		disconnects_.store(s.disconnects, std::memory_order_relaxed);
		reconnects_.store(s.reconnects, std::memory_order_relaxed);
		switch (ev) {
		case hal::SourceEvent::kFrame:
			frames_.fetch_add(1, std::memory_order_relaxed);
			f.arrivalNs = hal::monotonicNs();
			if (lossless_ && !handoff_.waitTaken()) {
				source_->release(f);
				break;
			}
			if (handoff_.publish(f, &d)) {
				source_->release(d);
				busy_.fetch_add(1, std::memory_order_relaxed);
			}
			waker_->wake();
			break;
		case hal::SourceEvent::kTimeout:
			break;
		case hal::SourceEvent::kEnd:
			// The main loop learns of the end once it has taken the last frame.
			if (lossless_)
				(void)handoff_.waitTaken();
			ended_.store(true, std::memory_order_release);
			waker_->wake();
			return;
		case hal::SourceEvent::kDisconnected:
		case hal::SourceEvent::kError: {
			errors_.fetch_add(1, std::memory_order_relaxed);
			{
				std::lock_guard<std::mutex> lock(errMutex_);
				error_ = err.empty() ? name_ + ": disconnected" : err;
			}
			fault_.store(true, std::memory_order_release);
			waker_->wake();
			// The source retries (reopens) on the next calls; do not spin on a dead
			// one.
			if (ev == hal::SourceEvent::kError)
				std::this_thread::sleep_for(std::chrono::milliseconds(100));
			break;
		}
		}
	}
}

void CameraCapture::giveBack(const hal::Frame &f)
{
	if (!handoff_.giveBack(f) && overflowCount_ < 8)
		overflow_[overflowCount_++] = f;
	while (overflowCount_ > 0 && handoff_.giveBack(overflow_[overflowCount_ - 1]))
		--overflowCount_;
}

void CameraCapture::stop()
{
	if (!running_)
		return;
	stop_.store(true, std::memory_order_release);
	handoff_.abort();
	if (thread_.joinable())
		thread_.join();
	running_ = false;
	hal::Frame d;
	while (handoff_.takeReturned(&d))
		source_->release(d);
	while (overflowCount_ > 0)
		source_->release(overflow_[--overflowCount_]);
	if (handoff_.takeLeftover(&d))
		source_->release(d);
	source_->stop();
}

void CameraCapture::releaseAfterStop(const hal::Frame &f)
{
	source_->release(f);
}

std::string CameraCapture::takeError()
{
	std::lock_guard<std::mutex> lock(errMutex_);
	fault_.store(false, std::memory_order_release);
	std::string e;
	e.swap(error_);
	return e;
}

CaptureCounters CameraCapture::counters() const
{
	CaptureCounters c;
	c.frames = frames_.load(std::memory_order_relaxed);
	c.busyDrops = busy_.load(std::memory_order_relaxed);
	c.sequenceGaps = gaps_.load(std::memory_order_relaxed);
	c.corrupt = corrupt_.load(std::memory_order_relaxed);
	c.disconnects = disconnects_.load(std::memory_order_relaxed);
	c.reconnects = reconnects_.load(std::memory_order_relaxed);
	c.errors = errors_.load(std::memory_order_relaxed);
	return c;
}

} // namespace mocapi::fw
