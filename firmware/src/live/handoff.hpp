#pragma once
// The lock-free hand-off of one camera's frames from its capture thread (the producer) to the
// main loop (the consumer): a triple buffer, newest wins, plus a bounded return ring through
// which the consumer gives frames back for the producer to release to its source (so only the
// capture thread ever calls its source).
//
// publish() puts a frame in the middle slot; a frame still there unconsumed comes back to the
// producer as displaced (the pipeline was busy: a drop the producer counts and releases).
// take() moves the newest frame to the consumer, who then owns it until giveBack().
// In lossless mode (recorded sources played as fast as possible) the producer waits instead
// until the consumer has taken the previous frame, so no frame is ever displaced.
//
// Memory: three T slots and kReturnSlots T entries, fixed; nothing is allocated.
#include <atomic>
#include <cstdint>

namespace mocapi::fw {

template <typename T, unsigned kReturnSlots = 16> class FrameHandoff {
	static_assert((kReturnSlots & (kReturnSlots - 1)) == 0, "a power of two");

public:
	// Producer: publishes f. True with *displaced when an unconsumed frame was replaced.
	[[nodiscard]] bool publish(const T &f, T *displaced)
	{
		slot_[back_] = f;
		const uint8_t prev =
		    middle_.exchange(uint8_t(back_ | kFresh), std::memory_order_acq_rel);
		back_ = uint8_t(prev & kIndex);
		if (!(prev & kFresh))
			return false;
		*displaced = slot_[back_];
		return true;
	}
	// Producer, lossless mode: waits until the last published frame was taken or abort()
	// was called. True when the middle slot is free.
	bool waitTaken()
	{
		for (;;) {
			const uint32_t g = taken_.load(std::memory_order_acquire);
			if (!(middle_.load(std::memory_order_acquire) & kFresh))
				return true;
			if (aborted_.load(std::memory_order_acquire))
				return false;
			taken_.wait(g, std::memory_order_acquire);
		}
	}
	// Consumer: the newest frame, if one arrived since the last take().
	[[nodiscard]] bool take(T *out)
	{
		if (!(middle_.load(std::memory_order_acquire) & kFresh))
			return false;
		const uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
		front_ = uint8_t(prev & kIndex);
		*out = slot_[front_];
		taken_.fetch_add(1, std::memory_order_release);
		taken_.notify_all();
		return true;
	}
	// Consumer: hands a taken frame back. False when the ring is full (the consumer holds more
	// frames than it ever should; the caller keeps the frame and retries later).
	[[nodiscard]] bool giveBack(const T &f)
	{
		const uint32_t h = retHead_.load(std::memory_order_relaxed);
		if (h - retTail_.load(std::memory_order_acquire) >= kReturnSlots)
			return false;
		ret_[h & (kReturnSlots - 1)] = f;
		retHead_.store(h + 1, std::memory_order_release);
		return true;
	}
	// Producer: the next frame given back, if any.
	[[nodiscard]] bool takeReturned(T *out)
	{
		const uint32_t t = retTail_.load(std::memory_order_relaxed);
		if (t == retHead_.load(std::memory_order_acquire))
			return false;
		*out = ret_[t & (kReturnSlots - 1)];
		retTail_.store(t + 1, std::memory_order_release);
		return true;
	}
	// Producer, at the end: the frame left in the middle slot, unconsumed.
	[[nodiscard]] bool takeLeftover(T *out)
	{
		const uint8_t prev = middle_.exchange(back_, std::memory_order_acq_rel);
		back_ = uint8_t(prev & kIndex);
		if (!(prev & kFresh))
			return false;
		*out = slot_[back_];
		return true;
	}
	// Any thread: ends a waitTaken().
	void abort()
	{
		aborted_.store(true, std::memory_order_release);
		taken_.fetch_add(1, std::memory_order_release);
		taken_.notify_all();
	}

private:
	static constexpr uint8_t kFresh = 0x4, kIndex = 0x3;
	T slot_[3] = {};
	std::atomic<uint8_t> middle_{1};
	uint8_t back_ = 0;  // producer's
	uint8_t front_ = 2; // consumer's
	std::atomic<uint32_t> taken_{0};
	std::atomic<bool> aborted_{false};
	T ret_[kReturnSlots] = {};
	std::atomic<uint32_t> retHead_{0}, retTail_{0};
};

} // namespace mocapi::fw
