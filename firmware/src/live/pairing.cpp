#include "live/pairing.hpp"

namespace mocapi::fw {

const char *pairDropName(PairDrop c)
{
	switch (c) {
	case PairDrop::kNoPartner:
		return "no partner";
	case PairDrop::kSuperseded:
		return "superseded";
	case PairDrop::kBackwards:
		return "time backwards";
	}
	return "?";
}

uint64_t halfFramePeriodNs(int fpsNum, int fpsDen)
{
	if (fpsNum <= 0 || fpsDen <= 0)
		return 0;
	// 1e9 * den / (2 * num), rounded down.
	return uint64_t(fpsDen) * 1'000'000'000u / (2u * uint64_t(fpsNum));
}

void StereoPairer::dropInto(PairResult *r, int view, const PairFrame &f, PairDrop cause)
{
	const int i = r->dropped++;
	r->drop[i] = f;
	r->dropView[i] = view;
	r->dropCause[i] = cause;
	++stats_.dropped[view][int(cause)];
}

PairResult StereoPairer::offer(int view, const PairFrame &f)
{
	PairResult r;
	const int other = 1 - view;
	if (seen_[view]) {
		// Modulo 2^32, so a counter that wraps is no gap; a jump backwards (a restarted
		// source) is not counted as loss either.
		const uint32_t step = f.sequence - lastSeq_[view];
		if (step > 1u && step < 0x8000'0000u)
			stats_.lost[view] += step - 1u;
		if (f.tNs <= lastT_[view]) {
			if (++backwardsRun_[view] < kClockResetFrames) {
				dropInto(&r, view, f, PairDrop::kBackwards);
				return r;
			}
			++stats_.clockResets[view];
		}
	}
	backwardsRun_[view] = 0;
	seen_[view] = true;
	lastSeq_[view] = f.sequence;
	lastT_[view] = f.tNs;

	if (has_[other]) {
		const PairFrame &o = pending_[other];
		const uint64_t skew = f.tNs > o.tNs ? f.tNs - o.tNs : o.tNs - f.tNs;
		if (skew <= maxSkewNs_) {
			r.paired = true;
			r.left = view == 0 ? f : o;
			r.right = view == 0 ? o : f;
			has_[other] = false;
			++stats_.pairs;
			stats_.skewSumNs += skew;
			if (skew > stats_.skewMaxNs)
				stats_.skewMaxNs = skew;
			return r;
		}
		if (f.tNs > o.tNs) {
			// The waiting frame is too old for this one and for anything after it.
			dropInto(&r, other, o, PairDrop::kNoPartner);
			has_[other] = false;
			pending_[view] = f;
			has_[view] = true;
		} else {
			dropInto(&r, view, f, PairDrop::kNoPartner);
		}
		return r;
	}
	if (has_[view])
		dropInto(&r, view, pending_[view], PairDrop::kSuperseded);
	pending_[view] = f;
	has_[view] = true;
	return r;
}

bool StereoPairer::takeWaiting(PairFrame *f, int *view)
{
	for (int v = 0; v < 2; ++v)
		if (has_[v]) {
			*f = pending_[v];
			*view = v;
			has_[v] = false;
			return true;
		}
	return false;
}

void StereoPairer::resetHistory()
{
	seen_[0] = seen_[1] = false;
	backwardsRun_[0] = backwardsRun_[1] = 0;
}

} // namespace mocapi::fw
