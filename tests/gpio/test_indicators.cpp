// fw::StatusLed and fw::ButtonClassifier on a fake clock: patterns and their timing, the
// debounce and the press thresholds to the nanosecond.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "live/indicators.hpp"

using mocapi::fw::ButtonClassifier;
using mocapi::fw::LedPattern;
using mocapi::fw::Press;
using mocapi::fw::StatusLed;

namespace {

constexpr uint64_t kMs = 1'000'000;
constexpr uint64_t kT0 = 5'000 * kMs; // an arbitrary start, not 0

// The LED's level changes between t0 and t1 found by following nextChangeNs().
std::vector<uint64_t> changes(const StatusLed &led, uint64_t t0, uint64_t t1)
{
	std::vector<uint64_t> out;
	bool level = led.levelAt(t0);
	for (uint64_t t = led.nextChangeNs(t0); t <= t1; t = led.nextChangeNs(t)) {
		EXPECT_NE(led.levelAt(t), level) << "no change at " << t;
		EXPECT_EQ(led.levelAt(t - 1), level) << "changed before " << t;
		level = led.levelAt(t);
		out.push_back(t);
	}
	return out;
}

// A button driven through its edges and ticks as the main loop would: every deadline the
// classifier asks for is ticked, in time order with the edges.
struct Driver {
	ButtonClassifier b;
	std::vector<std::pair<Press, uint64_t>> presses;

	void runUntil(uint64_t t)
	{
		for (uint64_t d = b.nextDeadlineNs(); d <= t; d = b.nextDeadlineNs()) {
			const Press p = b.onTick(d);
			if (p != Press::kNone)
				presses.emplace_back(p, d);
			else if (b.nextDeadlineNs() == d)
				ADD_FAILURE() << "deadline " << d << " asked again";
		}
	}
	void edge(bool pressed, uint64_t t)
	{
		runUntil(t);
		const Press p = b.onEdge(pressed, t);
		if (p != Press::kNone)
			presses.emplace_back(p, t);
	}
	// A bounce train: n alternating edges, `gap` apart, starting and ending on `final`.
	void bounce(bool final, uint64_t t, int n, uint64_t gap)
	{
		for (int i = 0; i < n; ++i)
			edge(i % 2 == 0 ? final : !final, t + uint64_t(i) * gap);
	}
};

} // namespace

TEST(StatusLed, OffAndOnNeverChange)
{
	StatusLed led;
	EXPECT_EQ(led.pattern(), LedPattern::kOff);
	EXPECT_FALSE(led.levelAt(kT0));
	EXPECT_EQ(led.nextChangeNs(kT0), UINT64_MAX);
	led.setPattern(LedPattern::kOn, kT0);
	EXPECT_TRUE(led.levelAt(kT0));
	EXPECT_TRUE(led.levelAt(kT0 + 3'600'000 * kMs));
	EXPECT_EQ(led.nextChangeNs(kT0), UINT64_MAX);
}

TEST(StatusLed, SlowBlinkIsOneHertzHalfLit)
{
	StatusLed led;
	led.setPattern(LedPattern::kSlowBlink, kT0);
	EXPECT_TRUE(led.levelAt(kT0)); // lit at once
	EXPECT_TRUE(led.levelAt(kT0 + 500 * kMs - 1));
	EXPECT_FALSE(led.levelAt(kT0 + 500 * kMs));
	EXPECT_FALSE(led.levelAt(kT0 + 1000 * kMs - 1));
	EXPECT_TRUE(led.levelAt(kT0 + 1000 * kMs));
	const auto c = changes(led, kT0, kT0 + 10'000 * kMs);
	ASSERT_EQ(c.size(), 20u); // 10 s at 1 Hz: 10 on and 10 off edges
	for (size_t i = 0; i < c.size(); ++i)
		EXPECT_EQ(c[i], kT0 + (i + 1) * 500 * kMs);
}

TEST(StatusLed, FastBlinkIsFiveHertz)
{
	StatusLed led;
	led.setPattern(LedPattern::kFastBlink, kT0);
	const auto c = changes(led, kT0, kT0 + 1000 * kMs);
	ASSERT_EQ(c.size(), 10u);
	for (size_t i = 0; i < c.size(); ++i)
		EXPECT_EQ(c[i], kT0 + (i + 1) * 100 * kMs);
	// From any instant the next change is at most half a period away.
	for (uint64_t t = kT0; t < kT0 + 400 * kMs; t += 7 * kMs + 3) {
		EXPECT_GT(led.nextChangeNs(t), t);
		EXPECT_LE(led.nextChangeNs(t), t + 100 * kMs);
	}
}

TEST(StatusLed, SamePatternKeepsPhaseNewPatternRestarts)
{
	StatusLed led;
	led.setPattern(LedPattern::kSlowBlink, kT0);
	led.setPattern(LedPattern::kSlowBlink, kT0 + 700 * kMs); // already shown: no restart
	EXPECT_FALSE(led.levelAt(kT0 + 700 * kMs));
	EXPECT_EQ(led.nextChangeNs(kT0 + 700 * kMs), kT0 + 1000 * kMs);
	led.setPattern(LedPattern::kFastBlink, kT0 + 700 * kMs);
	EXPECT_TRUE(led.levelAt(kT0 + 700 * kMs));
	EXPECT_EQ(led.nextChangeNs(kT0 + 700 * kMs), kT0 + 800 * kMs);
	led.setPattern(LedPattern::kOff, kT0 + 750 * kMs);
	EXPECT_FALSE(led.levelAt(kT0 + 750 * kMs));
	EXPECT_EQ(led.nextChangeNs(kT0 + 750 * kMs), UINT64_MAX);
}

TEST(Button, CleanShortPressReportedWhenReleaseSettles)
{
	Driver d;
	d.edge(true, kT0);
	d.edge(false, kT0 + 200 * kMs);
	d.runUntil(kT0 + 10'000 * kMs);
	ASSERT_EQ(d.presses.size(), 1u);
	EXPECT_EQ(d.presses[0].first, Press::kShort);
	EXPECT_EQ(d.presses[0].second, kT0 + 200 * kMs + ButtonClassifier::kDebounceNs);
	EXPECT_EQ(d.b.nextDeadlineNs(), UINT64_MAX);
}

TEST(Button, GlitchesShorterThanDebounceAreIgnored)
{
	Driver d;
	// Isolated pulses of 1 ms .. 29.999999 ms, each followed by a long quiet time.
	uint64_t t = kT0;
	for (uint64_t w : {1 * kMs, 10 * kMs, 29 * kMs, ButtonClassifier::kDebounceNs - 1}) {
		d.edge(true, t);
		d.edge(false, t + w);
		t += 1000 * kMs;
	}
	d.runUntil(t + 5000 * kMs);
	EXPECT_TRUE(d.presses.empty());
	EXPECT_FALSE(d.b.pressed());
}

TEST(Button, PressHeldExactlyTheDebounceCounts)
{
	Driver d;
	d.edge(true, kT0);
	d.edge(false, kT0 + ButtonClassifier::kDebounceNs);
	d.runUntil(kT0 + 1000 * kMs);
	ASSERT_EQ(d.presses.size(), 1u);
	EXPECT_EQ(d.presses[0].first, Press::kShort);
}

TEST(Button, BounceTrainsAtPressAndReleaseMakeOneShortPress)
{
	Driver d;
	// 9 edges 2 ms apart settling pressed, held 300 ms, 7 edges 3 ms apart settling released.
	d.bounce(true, kT0, 9, 2 * kMs);
	const uint64_t settledPress = kT0 + 16 * kMs;
	d.bounce(false, settledPress + 300 * kMs, 7, 3 * kMs);
	const uint64_t settledRelease = settledPress + 300 * kMs + 18 * kMs;
	d.runUntil(kT0 + 5000 * kMs);
	ASSERT_EQ(d.presses.size(), 1u);
	EXPECT_EQ(d.presses[0].first, Press::kShort);
	EXPECT_EQ(d.presses[0].second, settledRelease + ButtonClassifier::kDebounceNs);
}

TEST(Button, BounceWhileHeldDoesNotEndThePress)
{
	Driver d;
	d.edge(true, kT0);
	// Contact chatter mid-hold: releases of 5 and 29 ms.
	d.edge(false, kT0 + 400 * kMs);
	d.edge(true, kT0 + 405 * kMs);
	d.edge(false, kT0 + 900 * kMs);
	d.edge(true, kT0 + 929 * kMs);
	d.runUntil(kT0 + 1400 * kMs);
	EXPECT_TRUE(d.presses.empty());
	d.runUntil(kT0 + 3000 * kMs);
	ASSERT_EQ(d.presses.size(), 1u);
	EXPECT_EQ(d.presses[0].first, Press::kLong);
	EXPECT_EQ(d.presses[0].second, kT0 + ButtonClassifier::kLongPressNs);
}

TEST(Button, LongPressReportedOnceWhenReachedReleaseReportsNothing)
{
	Driver d;
	d.edge(true, kT0);
	d.runUntil(kT0 + ButtonClassifier::kLongPressNs - 1);
	EXPECT_TRUE(d.presses.empty());
	d.runUntil(kT0 + 10'000 * kMs); // held 10 s
	ASSERT_EQ(d.presses.size(), 1u);
	EXPECT_EQ(d.presses[0].first, Press::kLong);
	EXPECT_EQ(d.presses[0].second, kT0 + ButtonClassifier::kLongPressNs);
	EXPECT_EQ(d.b.nextDeadlineNs(), UINT64_MAX); // nothing pending while held on
	d.bounce(false, kT0 + 10'000 * kMs, 5, 4 * kMs);
	d.runUntil(kT0 + 20'000 * kMs);
	EXPECT_EQ(d.presses.size(), 1u);
	EXPECT_FALSE(d.b.pressed());
	// The next press is classified afresh.
	d.edge(true, kT0 + 21'000 * kMs);
	d.edge(false, kT0 + 21'100 * kMs);
	d.runUntil(kT0 + 22'000 * kMs);
	ASSERT_EQ(d.presses.size(), 2u);
	EXPECT_EQ(d.presses[1].first, Press::kShort);
}

TEST(Button, LongThresholdToTheNanosecond)
{
	for (const uint64_t held :
	     {ButtonClassifier::kLongPressNs - 1, ButtonClassifier::kLongPressNs}) {
		Driver d;
		d.edge(true, kT0);
		d.edge(false, kT0 + held);
		d.runUntil(kT0 + 5000 * kMs);
		ASSERT_EQ(d.presses.size(), 1u) << held;
		EXPECT_EQ(d.presses[0].first,
			  held >= ButtonClassifier::kLongPressNs ? Press::kLong : Press::kShort)
		    << held;
	}
}

TEST(Button, ReleaseJustBeforeTheHoldTimeIsShortEvenIfTickedAfter)
{
	// The release edge comes 1 ms before the long threshold; the tick at the threshold must
	// not call it long while that release is still settling.
	ButtonClassifier b;
	EXPECT_EQ(b.onEdge(true, kT0), Press::kNone);
	EXPECT_EQ(b.onTick(kT0 + 100 * kMs), Press::kNone);
	EXPECT_TRUE(b.pressed());
	EXPECT_EQ(b.onEdge(false, kT0 + ButtonClassifier::kLongPressNs - kMs), Press::kNone);
	EXPECT_EQ(b.onTick(kT0 + ButtonClassifier::kLongPressNs), Press::kNone);
	EXPECT_EQ(
	    b.onTick(kT0 + ButtonClassifier::kLongPressNs - kMs + ButtonClassifier::kDebounceNs),
	    Press::kShort);
}

TEST(Button, LongPressFoundAtTheNextEdgeWithoutTicks)
{
	// A main loop that never ticked still gets the long press, once, from the release edge.
	ButtonClassifier b;
	EXPECT_EQ(b.onEdge(true, kT0), Press::kNone);
	EXPECT_EQ(b.onEdge(false, kT0 + 3000 * kMs), Press::kLong);
	EXPECT_EQ(b.onTick(kT0 + 4000 * kMs), Press::kNone);
	EXPECT_FALSE(b.pressed());
}

TEST(Button, RepeatedEdgeOfTheSameLevelIsIgnored)
{
	// Two "pressed" edges in a row (the kernel read the level late): the press starts at the
	// first one.
	Driver d;
	d.edge(true, kT0);
	d.edge(true, kT0 + 10 * kMs);
	d.edge(false, kT0 + ButtonClassifier::kLongPressNs - 5 * kMs);
	d.edge(false, kT0 + ButtonClassifier::kLongPressNs + 5 * kMs);
	d.runUntil(kT0 + 5000 * kMs);
	ASSERT_EQ(d.presses.size(), 1u);
	EXPECT_EQ(d.presses[0].first, Press::kShort);
}

TEST(Button, HeldAtStartIsNotAPress)
{
	// Started while the button was down: the first edge seen is its release.
	Driver d;
	d.edge(false, kT0);
	d.runUntil(kT0 + 5000 * kMs);
	EXPECT_TRUE(d.presses.empty());
}

TEST(Button, TimeGoingBackwardsIsTakenAsTheLatestTime)
{
	ButtonClassifier b;
	EXPECT_EQ(b.onTick(kT0 + 1000 * kMs), Press::kNone);
	EXPECT_EQ(b.onEdge(true, kT0), Press::kNone); // late edge: taken as at kT0 + 1 s
	EXPECT_EQ(b.onTick(kT0 + 1000 * kMs + ButtonClassifier::kLongPressNs - 1), Press::kNone);
	EXPECT_EQ(b.onTick(kT0 + 1000 * kMs + ButtonClassifier::kLongPressNs), Press::kLong);
}
