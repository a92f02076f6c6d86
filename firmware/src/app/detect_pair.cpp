#include "app/detect_pair.hpp"

#include <system_error>

namespace mocapi::fw {

bool DetectPair::start(dsp::Detector *det, dsp::DetectResult *out)
{
	if (running_ || det == nullptr || out == nullptr)
		return false;
	det_ = det;
	out_ = out;
	quit_.store(false);
	frame_.store(0);
	done_.store(0);
	try {
		thread_[0] = std::thread([this] { work(0); });
		try {
			thread_[1] = std::thread([this] { work(1); });
		} catch (const std::system_error &) {
			quit_.store(true);
			frame_.fetch_add(1);
			frame_.notify_all();
			thread_[0].join();
			return false;
		}
	} catch (const std::system_error &) {
		return false;
	}
	running_ = true;
	return true;
}

void DetectPair::stop()
{
	if (!running_)
		return;
	quit_.store(true);
	frame_.fetch_add(1, std::memory_order_release);
	frame_.notify_all();
	for (std::thread &t : thread_)
		t.join();
	running_ = false;
}

dsp::Status DetectPair::run(const dsp::ImageView &left, const dsp::ImageView &right)
{
	view_[0] = left;
	view_[1] = right;
	done_.store(0, std::memory_order_relaxed);
	// The hand-off: the release store publishes the views; each worker's acquire load of
	// the new frame number sees them.
	frame_.fetch_add(1, std::memory_order_release);
	frame_.notify_all();
	for (uint32_t d = done_.load(std::memory_order_acquire); d < 2; d = done_.load(std::memory_order_acquire))
		done_.wait(d, std::memory_order_acquire);
	return status_[0] | status_[1];
}

void DetectPair::work(int view)
{
	uint32_t seen = 0;
	for (;;) {
		frame_.wait(seen, std::memory_order_acquire);
		const uint32_t now = frame_.load(std::memory_order_acquire);
		if (now == seen)
			continue;  // spurious wake-up
		seen = now;
		if (quit_.load(std::memory_order_acquire))
			return;
		status_[view] = det_[view].detect(view_[view], &out_[view]);
		// The release increment publishes this worker's result to run()'s acquire load.
		done_.fetch_add(1, std::memory_order_release);
		done_.notify_one();
	}
}

} // namespace mocapi::fw
