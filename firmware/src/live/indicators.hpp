#pragma once
// The status LED and the push button of the live board, as pure logic over time: no I/O
// here (the daemon feeds them edges and the clock, and writes the LED level they ask for
// through hal::GpioOutput), so tests drive them with a fake clock.
//
// LED: off when idle, slow blink (1 Hz) while learning the background, on while tracking,
// fast blink (5 Hz) on a fault.
// Button: debounced; a press shorter than kLongPressNs is a short press (start/stop
// streaming), one held at least kLongPressNs is a long press (learn the background),
// reported when the hold time is reached, not at release.
#include <cstdint>

namespace mocapi::fw {

enum class LedPattern : uint8_t { kOff, kSlowBlink, kOn, kFastBlink };

class StatusLed {
public:
	void setPattern(LedPattern p, uint64_t nowNs);
	// The level the LED should show at nowNs.
	[[nodiscard]] bool levelAt(uint64_t nowNs) const;
	// When the level next changes (UINT64_MAX when it never does): the main loop's timeout.
	[[nodiscard]] uint64_t nextChangeNs(uint64_t nowNs) const;
	[[nodiscard]] LedPattern pattern() const { return pattern_; }

private:
	LedPattern pattern_ = LedPattern::kOff;
	uint64_t sinceNs_ = 0;
};

enum class Press : uint8_t { kNone, kShort, kLong };

class ButtonClassifier {
public:
	static constexpr uint64_t kDebounceNs = 30'000'000;	  // edges closer than 30 ms are bounce
	static constexpr uint64_t kLongPressNs = 1'500'000'000; // 1.5 s held: long press

	// A raw edge of the (logical, active = pressed) button level.
	[[nodiscard]] Press onEdge(bool pressed, uint64_t tNs);
	// Called from the main loop; reports a long press once its hold time is reached.
	[[nodiscard]] Press onTick(uint64_t nowNs);
	// When onTick next needs calling (UINT64_MAX when nothing is pending).
	[[nodiscard]] uint64_t nextDeadlineNs() const;

private:
	bool pressed_ = false;	  // debounced level
	bool rawPressed_ = false; // last raw level seen
	uint64_t rawSinceNs_ = 0;
	uint64_t pressedSinceNs_ = 0;
	bool longReported_ = false;
};

} // namespace mocapi::fw
