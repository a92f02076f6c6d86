#include "live/supervisor.hpp"

#include <cinttypes>
#include <cstdio>

namespace mocapi::fw {

namespace {

// "2.0" for 2'000'000'000 ns (tenths, rounded down).
std::string seconds(uint64_t ns)
{
	char b[32];
	std::snprintf(b, sizeof(b), "%" PRIu64 ".%" PRIu64, ns / 1'000'000'000u,
		      (ns / 100'000'000u) % 10u);
	return b;
}

// "16.67" for 16'666'666 ns.
std::string millis(uint64_t ns)
{
	char b[32];
	std::snprintf(b, sizeof(b), "%" PRIu64 ".%02" PRIu64, ns / 1'000'000u, (ns / 10'000u) % 100u);
	return b;
}

} // namespace

LedPattern ledPatternOf(LiveState s)
{
	switch (s) {
	case LiveState::kIdle:
		return LedPattern::kOff;
	case LiveState::kLearning:
		return LedPattern::kSlowBlink;
	case LiveState::kTracking:
		return LedPattern::kOn;
	case LiveState::kFault:
		return LedPattern::kFastBlink;
	}
	return LedPattern::kFastBlink;
}

void LiveSupervisor::start(const std::string &left, const std::string &right, uint64_t nowNs,
			   SupervisorSink *sink)
{
	*this = LiveSupervisor{};
	name_[0] = left;
	name_[1] = right;
	startNs_ = nowNs;
	lastPairNs_ = nowNs;
	lastUpdateNs_ = nowNs;
	sink_ = sink;
}

void LiveSupervisor::raise(int c, const std::string &message, uint64_t nowNs)
{
	(void)nowNs;
	outstanding_ |= 1u << c;
	haveGood_[c] = false;
	faultMessage_ = message;
	sink_->logLine("fault: " + message);
}

void LiveSupervisor::good(int c, uint64_t nowNs)
{
	if (!cause(c))
		return;
	if (!haveGood_[c]) {
		haveGood_[c] = true;
		goodSince_[c] = nowNs;
	} else if (nowNs - goodSince_[c] >= kRecoverNs) {
		outstanding_ &= ~(1u << c);
		haveGood_[c] = false;
		if (c < 2)
			lastMessage_[c].clear();
	}
}

void LiveSupervisor::cameraError(int view, const std::string &message, uint64_t nowNs)
{
	if (cause(view) && message == lastMessage_[view]) {
		haveGood_[view] = false; // the same fault again: flowing starts over
		return;
	}
	lastMessage_[view] = message;
	raise(view, message, nowNs);
}

void LiveSupervisor::cameraFrame(int view, uint64_t nowNs)
{
	seenFrame_[view] = true;
	lastFrameNs_[view] = nowNs;
	good(view, nowNs);
}

void LiveSupervisor::cameraEnded(int view)
{
	ended_[view] = true;
}

void LiveSupervisor::pairs(uint64_t total, uint64_t skewNs, uint64_t boundNs, uint64_t nowNs)
{
	skewNs_ = skewNs;
	boundNs_ = boundNs;
	if (total <= pairsTotal_)
		return;
	pairsTotal_ = total;
	lastPairNs_ = nowNs;
	good(kPairing, nowNs);
}

uint64_t LiveSupervisor::stallDeadline(int view) const
{
	return seenFrame_[view] ? lastFrameNs_[view] + kStallNs : startNs_ + kFirstFrameNs;
}

PressAction LiveSupervisor::press(Press p, LiveState coreState, bool hasBackground)
{
	if (p == Press::kNone)
		return PressAction::kNone;
	if (outstanding_ != 0 || inFault_) {
		sink_->logLine(std::string("button: ignored during the fault (") +
			       (p == Press::kShort ? "short" : "long") + " press)");
		return PressAction::kNone;
	}
	if (p == Press::kLong) {
		sink_->logLine("button: learning the background");
		return PressAction::kStartLearning;
	}
	if (coreState == LiveState::kLearning)
		return PressAction::kNone; // learning finishes first
	if (coreState == LiveState::kTracking) {
		sink_->logLine("button: idle");
		return PressAction::kIdle;
	}
	if (!hasBackground) {
		sink_->logLine("button: tracking, learning the background first");
		return PressAction::kStartLearning;
	}
	sink_->logLine("button: tracking");
	return PressAction::kTracking;
}

LiveState LiveSupervisor::update(LiveState coreState, uint64_t nowNs)
{
	if (nowNs - lastUpdateNs_ >= kLoopGapNs) {
		// The loop was held up: what it did not look at is not the cameras' silence.
		for (int v = 0; v < 2; ++v)
			if (seenFrame_[v] && lastFrameNs_[v] < nowNs)
				lastFrameNs_[v] = nowNs;
		if (!seenFrame_[0] || !seenFrame_[1])
			startNs_ += nowNs - lastUpdateNs_;
		if (lastPairNs_ < nowNs)
			lastPairNs_ = nowNs;
	}
	lastUpdateNs_ = nowNs;
	for (int v = 0; v < 2; ++v) {
		if (ended_[v] || nowNs < stallDeadline(v))
			continue;
		if (cause(v)) {
			haveGood_[v] = false; // still nothing: flowing has not begun
			continue;
		}
		lastMessage_[v].clear();
		raise(v,
		      name_[v] + (seenFrame_[v]
				      ? ": no frame for " + seconds(nowNs - lastFrameNs_[v]) + " s"
				      : ": no frame in the first " + seconds(nowNs - startNs_) + " s"),
		      nowNs);
	}
	// No pair although both cameras deliver: their capture times are too far apart.
	const bool healthy = !cause(0) && !cause(1) && !ended_[0] && !ended_[1] && seenFrame_[0] &&
			     seenFrame_[1];
	if (!healthy) {
		pairCheck_ = false;
	} else {
		if (!pairCheck_ && lastPairNs_ < nowNs)
			lastPairNs_ = nowNs;
		pairCheck_ = true;
		if (nowNs - lastPairNs_ >= kNoPairNs) {
			if (!cause(kPairing))
				raise(kPairing,
				      "no pair for " + seconds(nowNs - lastPairNs_) + " s: " + name_[0] +
					  " and " + name_[1] + " capture times " + millis(skewNs_) +
					  " ms apart, more than the pairing bound " +
					  millis(boundNs_) + " ms ([pairing] max_skew_ms)",
				      nowNs);
			else
				haveGood_[kPairing] = false;
		}
	}

	LiveState s = coreState;
	if (outstanding_ != 0) {
		if (!inFault_) {
			inFault_ = true;
			resume_ = coreState;
		}
		s = LiveState::kFault;
	} else if (inFault_) {
		inFault_ = false;
		s = resume_;
		sink_->logLine(std::string("cameras back: ") + liveStateName(s));
	}
	if (s != announced_) {
		announced_ = s;
		sink_->notify(s == LiveState::kFault ? "STATUS=fault: " + faultMessage_
						     : std::string("STATUS=") + liveStateName(s));
	}
	led_.setPattern(ledPatternOf(s), nowNs);
	return s;
}

uint64_t LiveSupervisor::nextDeadlineNs() const
{
	uint64_t t = UINT64_MAX;
	for (int v = 0; v < 2; ++v)
		if (!ended_[v] && !cause(v) && stallDeadline(v) < t)
			t = stallDeadline(v);
	if (pairCheck_ && !cause(kPairing) && lastPairNs_ + kNoPairNs < t)
		t = lastPairNs_ + kNoPairNs;
	return t;
}

bool LiveSupervisor::takeResync(uint64_t nowNs)
{
	if (!cause(kPairing)) {
		resyncArmed_ = true;
		return false;
	}
	if (!resyncArmed_ && pairsTotal_ != resyncPairs_) {
		resyncPairs_ = pairsTotal_;
		resyncAtNs_ = nowNs;
		return false;
	}
	if (!resyncArmed_ && nowNs - resyncAtNs_ < kNoPairNs)
		return false;
	resyncArmed_ = false;
	resyncAtNs_ = nowNs;
	resyncPairs_ = pairsTotal_;
	return true;
}

} // namespace mocapi::fw
