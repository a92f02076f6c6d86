#pragma once
// Stereo pairing of two cameras' frames by capture timestamp, as pure logic (no threads, no
// I/O), so tests drive it with made-up timestamps.
//
// Frames are offered one at a time, in the order the main loop receives them. At most one
// frame waits for a partner at any time (the invariant below), so nothing grows: a frame is
// either paired, kept as the one waiting frame, or handed back as dropped with its cause.
//   - a frame within maxSkewNs of the waiting frame of the other camera: the pair;
//   - a waiting frame older than the new frame of the other camera by more than the bound:
//     dropped (kNoPartner), the new frame waits instead;
//   - a new frame older than the other camera's waiting frame by more than the bound:
//     dropped (kNoPartner);
//   - a new frame while a frame of the same camera still waits (the other camera delivered
//     nothing in between: stalled or slower): the waiting one is dropped (kSuperseded);
//   - a timestamp not after that camera's previous one: dropped (kBackwards); but the
//     kClockResetFrames-th such frame in a row is taken as that camera's clock having been
//     reset: its history starts again with that frame (clockResets[view] counts it), so a
//     clock that jumps back and stays back loses kClockResetFrames - 1 frames, not the time
//     until it catches up with its old readings.
// Re-pairing by arrival (resyncByArrival(), called by the daemon only after its supervisor's
// no-pair fault: both cameras deliver and no pair formed for LiveSupervisor::kNoPairNs): the
// offset between the two cameras' capture clocks is estimated from the latest frames'
// arrival times on the host clock (per camera the least arrival - capture over its last
// kArrivalFrames frames, which scheduling delay only ever raises), and the camera whose
// capture times lie farther from their arrival gets the difference added to its times from
// then on (offsetNs(view); a pair's PairFrame::tNs is the time as paired). Sane clocks are
// never touched: without that call the offsets stay 0.
// Sequence numbers that jump count the frames the camera lost (lost[view]); they are not
// frames this pairer ever saw.
//
// Memory: fixed members only.
#include <cstdint>

namespace mocapi::fw {

struct PairFrame {
	uint64_t tNs = 0;      // capture timestamp, CLOCK_MONOTONIC ns
	uint32_t sequence = 0; // the source's frame counter
	int32_t token = -1;    // the caller's handle (e.g. its frame slot)
	uint64_t arrivalNs = 0; // CLOCK_MONOTONIC when it reached the host (0: unknown)
};

enum class PairDrop : uint8_t { kNoPartner, kSuperseded, kBackwards };
inline constexpr int kPairDropCauses = 3;
// Frames in a row not after their camera's previous timestamp that mean its clock was reset.
inline constexpr int kClockResetFrames = 3;
// Frames per camera whose arrival times resyncByArrival() consults.
inline constexpr int kArrivalFrames = 8;

[[nodiscard]] const char *pairDropName(PairDrop c);

struct PairStats {
	uint64_t pairs = 0;
	uint64_t dropped[2][kPairDropCauses] = {}; // [view][cause]
	uint64_t lost[2] = {};			   // sequence gaps per view
	uint64_t clockResets[2] = {};		   // see kClockResetFrames
	uint64_t resyncs[2] = {};		   // offsets set by resyncByArrival()
	uint64_t skewSumNs = 0;			   // |left - right| over the pairs
	uint64_t skewMaxNs = 0;
};

// What one offer() did: a pair (left, right) and/or up to two frames dropped, each to be given
// back to its source by the caller.
struct PairResult {
	bool paired = false;
	PairFrame left, right;
	int dropped = 0;
	PairFrame drop[2];
	int dropView[2] = {0, 0};
	PairDrop dropCause[2] = {PairDrop::kNoPartner, PairDrop::kNoPartner};
};

class StereoPairer {
public:
	// maxSkewNs: the largest |left - right| capture-time difference of a pair.
	explicit StereoPairer(uint64_t maxSkewNs = 0) : maxSkewNs_(maxSkewNs) {}
	void setMaxSkewNs(uint64_t ns) { maxSkewNs_ = ns; }
	[[nodiscard]] uint64_t maxSkewNs() const { return maxSkewNs_; }

	// Offers a frame of view 0 (left) or 1 (right).
	[[nodiscard]] PairResult offer(int view, const PairFrame &f);
	// Hands back the waiting frame, if any (shutdown, restart): true with *f and *view.
	[[nodiscard]] bool takeWaiting(PairFrame *f, int *view);
	[[nodiscard]] bool waiting(int view) const { return has_[view]; }
	// The capture time of the latest frame of `view` taken into its history (0 before any).
	// The capture time of the latest frame of `view` taken into its history, its offset
	// applied (0 before any).
	[[nodiscard]] uint64_t lastTimeNs(int view) const { return shifted(view, lastT_[view]); }
	// Re-pairs by arrival (above): false when either camera has no frame with an arrival
	// time since its history started; else true with the view whose offset changed and
	// its new offset in ns.
	[[nodiscard]] bool resyncByArrival(int *view, int64_t *offsetNs);
	[[nodiscard]] int64_t offsetNs(int view) const { return offset_[view]; }

	[[nodiscard]] const PairStats &stats() const { return stats_; }
	// Forgets the timestamps, sequence numbers, arrival times and offsets (a source
	// restarted), keeps the counts.
	void resetHistory();

private:
	void dropInto(PairResult *r, int view, const PairFrame &f, PairDrop cause);
	// offer()'s pairing of a frame taken into its history, f.tNs with its offset applied.
	[[nodiscard]] PairResult pairShifted(int view, const PairFrame &f, PairResult r);
	[[nodiscard]] uint64_t shifted(int view, uint64_t t) const
	{
		const int64_t o = offset_[view];
		if (o < 0 && t < uint64_t(-o))
			return 0;
		return t + uint64_t(o);
	}

	uint64_t maxSkewNs_;
	PairFrame pending_[2];
	bool has_[2] = {false, false};
	bool seen_[2] = {false, false};
	uint64_t lastT_[2] = {0, 0};
	uint32_t lastSeq_[2] = {0, 0};
	int backwardsRun_[2] = {0, 0};
	int64_t offset_[2] = {0, 0};
	int64_t lag_[2][kArrivalFrames] = {}; // arrival - capture time (raw), a ring per view
	int lagCount_[2] = {0, 0};
	int lagNext_[2] = {0, 0};
	PairStats stats_;
};

// Half a frame period at fpsNum / fpsDen frames per second, in ns (the default skew bound).
[[nodiscard]] uint64_t halfFramePeriodNs(int fpsNum, int fpsDen);

} // namespace mocapi::fw
