#include "live/indicators.hpp"

#include <algorithm>

namespace mocapi::fw {

namespace {

uint64_t periodNs(LedPattern p)
{
	return p == LedPattern::kSlowBlink ? StatusLed::kSlowPeriodNs : StatusLed::kFastPeriodNs;
}

bool blinks(LedPattern p)
{
	return p == LedPattern::kSlowBlink || p == LedPattern::kFastBlink;
}

} // namespace

void StatusLed::setPattern(LedPattern p, uint64_t nowNs)
{
	if (p == pattern_)
		return;
	pattern_ = p;
	sinceNs_ = nowNs;
}

bool StatusLed::levelAt(uint64_t nowNs) const
{
	switch (pattern_) {
	case LedPattern::kOff:
		return false;
	case LedPattern::kOn:
		return true;
	case LedPattern::kSlowBlink:
	case LedPattern::kFastBlink:
		break;
	}
	const uint64_t elapsed = nowNs > sinceNs_ ? nowNs - sinceNs_ : 0;
	return elapsed % periodNs(pattern_) < periodNs(pattern_) / 2;
}

uint64_t StatusLed::nextChangeNs(uint64_t nowNs) const
{
	if (!blinks(pattern_))
		return UINT64_MAX;
	if (nowNs < sinceNs_)
		return sinceNs_ + periodNs(pattern_) / 2;
	const uint64_t half = periodNs(pattern_) / 2;
	return sinceNs_ + ((nowNs - sinceNs_) / half + 1) * half;
}

Press ButtonClassifier::settle(uint64_t nowNs)
{
	Press out = Press::kNone;
	if (rawPressed_ != pressed_ && nowNs - rawSinceNs_ >= kDebounceNs) {
		pressed_ = rawPressed_;
		if (pressed_) {
			pressedSinceNs_ = rawSinceNs_;
			longReported_ = false;
		} else if (!longReported_) {
			out = rawSinceNs_ - pressedSinceNs_ >= kLongPressNs ? Press::kLong
									    : Press::kShort;
		}
	}
	// While a release waits to settle, the hold ends at its edge: a release that settles
	// there ends a short press, one that turns out to be bounce lets the hold go on.
	const uint64_t holdEndNs = rawPressed_ ? nowNs : rawSinceNs_;
	if (pressed_ && !longReported_ && holdEndNs - pressedSinceNs_ >= kLongPressNs) {
		longReported_ = true;
		out = Press::kLong;
	}
	return out;
}

Press ButtonClassifier::onEdge(bool pressed, uint64_t tNs)
{
	lastNs_ = std::max(lastNs_, tNs);
	const Press out = settle(lastNs_);
	if (pressed != rawPressed_) {
		rawPressed_ = pressed;
		rawSinceNs_ = lastNs_;
	}
	return out;
}

Press ButtonClassifier::onTick(uint64_t nowNs)
{
	lastNs_ = std::max(lastNs_, nowNs);
	return settle(lastNs_);
}

uint64_t ButtonClassifier::nextDeadlineNs() const
{
	uint64_t t = UINT64_MAX;
	if (rawPressed_ != pressed_)
		t = rawSinceNs_ + kDebounceNs;
	if (pressed_ && rawPressed_ && !longReported_)
		t = std::min(t, pressedSinceNs_ + kLongPressNs);
	return t;
}

} // namespace mocapi::fw
