#pragma once
// The status LED and the push button of the live board, as pure logic over time: no I/O
// here (the daemon feeds them edges and the clock, and writes the LED level they ask for
// through hal::GpioOutput), so tests drive them with a fake clock.
//
// LED: off when idle, slow blink (1 Hz) while learning the background, on while tracking,
// fast blink (5 Hz) on a fault. A blink is lit for the first half of each period, counted
// from the setPattern() that chose it, so a new pattern shows at once; choosing the pattern
// already shown keeps its phase.
// Button: debounced; a press shorter than kLongPressNs is a short press (start/stop
// streaming), one held at least kLongPressNs is a long press (learn the background),
// reported when the hold time is reached, not at release.
//
// Debouncing: a raw level counts once it has stayed unchanged for kDebounceNs; it then
// holds from its first edge, so a press lasts from the edge that began the settled "pressed"
// run to the edge that began the settled "released" run. Shorter runs are bounce and change
// nothing. A short press is reported when the release has settled (kDebounceNs after its
// edge), a long press once, when the hold reaches kLongPressNs; its release reports nothing.
// A raw edge repeating the last raw level is ignored (the kernel may report two edges of the
// same kind when bounces come faster than it reads the line).
// All times are CLOCK_MONOTONIC ns and must not go backwards: feed the edges waiting before
// a tick first (an edge or tick earlier than the last one seen is taken as at that time).
#include <cstdint>

namespace mocapi::fw {

enum class LedPattern : uint8_t { kOff, kSlowBlink, kOn, kFastBlink };

class StatusLed {
public:
	static constexpr uint64_t kSlowPeriodNs = 1'000'000'000; // 1 Hz
	static constexpr uint64_t kFastPeriodNs = 200'000'000;	 // 5 Hz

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
	[[nodiscard]] bool pressed() const { return pressed_; }

private:
	// Applies what the time nowNs settles: a pending raw level, then a long hold.
	Press settle(uint64_t nowNs);

	bool pressed_ = false;	  // debounced level
	bool rawPressed_ = false; // last raw level seen
	uint64_t rawSinceNs_ = 0;
	uint64_t pressedSinceNs_ = 0;
	uint64_t lastNs_ = 0; // latest time seen (edges and ticks)
	bool longReported_ = false;
};

} // namespace mocapi::fw
