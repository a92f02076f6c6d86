#include "live/core.hpp"

#include "hal/clock.hpp"
#include "live/replay_source.hpp"

namespace mocapi::fw {

const char *liveStateName(LiveState s)
{
	switch (s) {
	case LiveState::kIdle:
		return "idle";
	case LiveState::kLearning:
		return "learning background";
	case LiveState::kTracking:
		return "tracking";
	case LiveState::kFault:
		return "fault";
	}
	return "?";
}

void LatencyHistogram::add(uint64_t ns)
{
	uint64_t b = ns / kBucketNs;
	if (b >= uint64_t(kBuckets))
		b = kBuckets - 1;
	++bucket_[b];
	++count_;
}

uint64_t LatencyHistogram::percentileNs(int p) const
{
	if (count_ == 0)
		return 0;
	// The smallest bucket whose cumulative count reaches ceil(count * p / 100).
	const uint64_t need = (count_ * uint64_t(p) + 99) / 100;
	uint64_t sum = 0;
	for (int b = 0; b < kBuckets; ++b) {
		sum += bucket_[b];
		if (sum >= need && sum > 0)
			return uint64_t(b + 1) * kBucketNs;
	}
	return uint64_t(kBuckets) * kBucketNs;
}

void LatencyHistogram::reset()
{
	for (uint32_t &b : bucket_)
		b = 0;
	count_ = 0;
}

void LiveCore::init(Pipeline *pipeline, wire::PoseOutputs *outputs, FrameReturn *ret,
		    uint64_t maxSkewNs, bool hasBackground)
{
	pipeline_ = pipeline;
	outputs_ = outputs;
	ret_ = ret;
	pairer_.setMaxSkewNs(maxSkewNs);
	hasBackground_ = hasBackground;
}

void LiveCore::startLearning(int frames)
{
	state_ = LiveState::kLearning;
	learnLeft_ = frames;
	learnedPairs_ = 0;
	hasBackground_ = false;
}

bool LiveCore::finishLearning(std::string *err)
{
	if (!pipeline_->finishBackground(err))
		return false;
	hasBackground_ = true;
	state_ = LiveState::kTracking;
	return true;
}

int32_t LiveCore::hold(int view, const hal::Frame &f)
{
	for (int i = 0; i < kHeld; ++i)
		if (!heldUsed_[view][i]) {
			heldUsed_[view][i] = true;
			held_[view][i] = f;
			return i;
		}
	return -1;
}

void LiveCore::giveBackToken(int view, int32_t token)
{
	heldUsed_[view][token] = false;
	ret_->giveBack(view, held_[view][token]);
}

void LiveCore::resetInterval()
{
	interval_ = CoreCounters{};
	latency_.reset();
}

bool LiveCore::offer(int view, const hal::Frame &f, std::string *err)
{
	++interval_.framesIn[view];
	++total_.framesIn[view];
	const int32_t token = hold(view, f);
	if (token < 0) {
		// Cannot happen (at most one frame waits); give it straight back.
		ret_->giveBack(view, f);
		return true;
	}
	PairFrame pf{f.captureNs, f.sequence, token, f.arrivalNs};
	const PairResult r = pairer_.offer(view, pf);
	for (int i = 0; i < r.dropped; ++i)
		giveBackToken(r.dropView[i], r.drop[i].token);
	if (!r.paired)
		return true;
	const hal::Frame &l = held_[0][r.left.token];
	const hal::Frame &rt = held_[1][r.right.token];
	// The skew as paired (a camera re-paired by arrival has its offset in tNs).
	const uint64_t skew =
	    r.left.tNs > r.right.tNs ? r.left.tNs - r.right.tNs : r.right.tNs - r.left.tNs;
	const bool ok = onPair(l, rt, skew, err);
	giveBackToken(0, r.left.token);
	giveBackToken(1, r.right.token);
	return ok;
}

bool LiveCore::onPair(const hal::Frame &l, const hal::Frame &r, uint64_t skewNs, std::string *err)
{
	for (CoreCounters *c : {&interval_, &total_}) {
		++c->pairs;
		c->skewNsSum += skewNs;
		if (skewNs > c->skewNsMax)
			c->skewNsMax = skewNs;
	}
	const dsp::ImageView lv = frameView(l), rv = frameView(r);
	switch (state_) {
	case LiveState::kIdle:
	case LiveState::kFault:
		return true;
	case LiveState::kLearning:
		if (!pipeline_->addBackground(0, lv, err) || !pipeline_->addBackground(1, rv, err))
			return false;
		if (observer_ && !observer_->onPair(l, r, true, err))
			return false;
		++learnedPairs_;
		if (--learnLeft_ <= 0) {
			if (!finishLearning(err))
				return false;
			learned_ = true;
		}
		return true;
	case LiveState::kTracking:
		break;
	}
	if (!hasBackground_)
		return true;
	if (observer_ && !observer_->onPair(l, r, false, err))
		return false;
	// The pair's time is the left frame's capture time in µs of CLOCK_MONOTONIC (PROTOCOL.md
	// t_us), as replay takes the left timestamps; the latency counts from the earlier capture.
	const uint64_t t0 = l.captureNs < r.captureNs ? l.captureNs : r.captureNs;
	const uint64_t p0 = hal::monotonicNs();
	(void)pipeline_->process(lv, rv, l.captureNs / 1000u, &pose_);
	const uint64_t p1 = hal::monotonicNs();
	if (outputs_ && outputs_->any()) {
		if (!outputs_->sendPose(
			pose_, MC_FLAG_TRACKING | MC_FLAG_CALIBRATED | MC_FLAG_BACKGROUND, p1)) {
			*err = "pose capture file: write failed";
			return false;
		}
	}
	const uint64_t sent = hal::monotonicNs();
	if (observer_)
		observer_->onPose(pose_);
	latency_.add(sent > t0 ? sent - t0 : 0);
	for (CoreCounters *c : {&interval_, &total_}) {
		++c->processed;
		++c->packets;
		c->processNsSum += p1 - p0;
		if (p1 - p0 > c->processNsMax)
			c->processNsMax = p1 - p0;
	}
	return true;
}

void LiveCore::flush()
{
	PairFrame f;
	int v = 0;
	while (pairer_.takeWaiting(&f, &v))
		giveBackToken(v, f.token);
}

} // namespace mocapi::fw
