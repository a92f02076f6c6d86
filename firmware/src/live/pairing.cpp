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
			lagCount_[view] = lagNext_[view] = 0;
		}
	}
	backwardsRun_[view] = 0;
	seen_[view] = true;
	lastSeq_[view] = f.sequence;
	lastT_[view] = f.tNs;
	if (f.arrivalNs) {
		lag_[view][lagNext_[view]] = int64_t(f.arrivalNs - f.tNs);
		lagNext_[view] = (lagNext_[view] + 1) % kArrivalFrames;
		if (lagCount_[view] < kArrivalFrames)
			++lagCount_[view];
	}
	PairFrame fs = f;
	fs.tNs = shifted(view, f.tNs);
	return pairShifted(view, fs, r);
}

PairResult StereoPairer::pairShifted(int view, const PairFrame &f, PairResult r)
{
	const int other = 1 - view;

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

bool StereoPairer::resyncByArrival(int *view, int64_t *offsetNs)
{
	int64_t lag[2];
	for (int v = 0; v < 2; ++v) {
		if (lagCount_[v] == 0)
			return false;
		// The least arrival - capture time (raw), less the offset: arrival - paired time.
		int64_t m = lag_[v][0];
		for (int k = 1; k < lagCount_[v]; ++k)
			if (lag_[v][k] < m)
				m = lag_[v][k];
		lag[v] = m - offset_[v];
	}
	const int64_t a0 = lag[0] < 0 ? -lag[0] : lag[0], a1 = lag[1] < 0 ? -lag[1] : lag[1];
	const int v = a1 > a0 ? 1 : 0;
	offset_[v] += lag[v] - lag[1 - v];
	++stats_.resyncs[v];
	*view = v;
	*offsetNs = offset_[v];
	return true;
}

void StereoPairer::resetHistory()
{
	seen_[0] = seen_[1] = false;
	backwardsRun_[0] = backwardsRun_[1] = 0;
	offset_[0] = offset_[1] = 0;
	lagCount_[0] = lagCount_[1] = lagNext_[0] = lagNext_[1] = 0;
}

} // namespace mocapi::fw
