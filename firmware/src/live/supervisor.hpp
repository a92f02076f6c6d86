#pragma once
// The daemon's state switch (idle / learning / tracking / fault) as pure logic over time: no
// threads, no I/O, no clock of its own. The main loop (daemon.cpp) feeds it what it saw in one
// turn (camera errors, frames, pairs, the end of a recording, a button press) with
// hal::monotonicNs(); tests feed it made-up times (tests/live/test_supervisor.cpp).
//
// Faults, each with its own cause (camera 0, camera 1, pairing), all CLOCK_MONOTONIC:
//   - a camera reports an error or a disconnect (the capture thread's fault);
//   - a camera delivers no frame for kStallNs (kFirstFrameNs before its first frame), unless
//     its recording ended;
//   - both cameras deliver, neither has a fault, and no pair forms for kNoPairNs (their
//     capture times differ by more than the pairing bound: a clock gone astray).
// The first fault remembers the state it interrupted; the state is kFault (LED fast blink)
// while any cause is outstanding. A cause clears when what it lacked flows again for
// kRecoverNs: a camera's frames (its first frame after the fault and a frame at least
// kRecoverNs later, with no new fault of it between), or pairs for the pairing cause. When
// the last cause clears the interrupted state returns.
// The bounds count the daemon's own time: when update() was not called for kLoopGapNs (the main
// loop itself held up, e.g. by re-initialising the pipeline on a slow machine), the silence of
// the cameras and of the pairer is counted afresh from that update.
// Button presses during a fault change nothing (logged); otherwise a short press toggles
// tracking and idle (tracking without a background learns one first) except while learning,
// and a long press starts learning.
//
// Lines: "fault: MESSAGE" once per cause (a camera's repeated identical message is not
// repeated), "cameras back: STATE" when the fault ends, "button: ..." on presses; systemd
// STATUS= on every change of state, and at the first update: "STATUS=STATE", for a fault
// "STATUS=fault: MESSAGE" (the latest cause).
//
// Memory: fixed members and the two camera names; update() allocates nothing unless it
// writes a line.
#include <cstdint>
#include <string>

#include "live/core.hpp"
#include "live/indicators.hpp"

namespace mocapi::fw {

// Where the supervisor's lines go (the daemon: stderr with "mocapi: " before each, and
// hal::SystemdNotifier).
class SupervisorSink {
public:
	virtual ~SupervisorSink() = default;
	virtual void logLine(const std::string &line) = 0;
	virtual void notify(const std::string &message) = 0;
};

// What a button press asks of the daemon (it owns the pipeline and the background files).
enum class PressAction : uint8_t { kNone, kIdle, kTracking, kStartLearning };

[[nodiscard]] LedPattern ledPatternOf(LiveState s);

class LiveSupervisor {
public:
	static constexpr uint64_t kStallNs = 2'000'000'000;	    // no frame: the camera stalled
	static constexpr uint64_t kFirstFrameNs = 5'000'000'000;  // from start to the first frame
	static constexpr uint64_t kNoPairNs = 2'000'000'000;	    // both deliver, no pair forms
	static constexpr uint64_t kRecoverNs = 1'000'000'000;	    // flowing again this long
	static constexpr uint64_t kLoopGapNs = 1'000'000'000;	    // the main loop held up

	// names: the cameras' names (messages); sink must outlive the supervisor.
	void start(const std::string &left, const std::string &right, uint64_t nowNs,
		   SupervisorSink *sink);

	// One turn's observations, before update():
	// camera `view` reported an error or a disconnect (message names the camera);
	void cameraError(int view, const std::string &message, uint64_t nowNs);
	// camera `view` delivered at least one frame since the last turn;
	void cameraFrame(int view, uint64_t nowNs);
	// camera `view`'s recording ended (no stall is reported for it from now on);
	void cameraEnded(int view);
	// the pairer's total of pairs formed so far, and the capture-time difference between the
	// two cameras' latest frames (for the message when no pair forms).
	void pairs(uint64_t total, uint64_t skewNs, uint64_t boundNs, uint64_t nowNs);

	// A button press given the core's state; the daemon carries out the action (kIdle /
	// kTracking: setState; kStartLearning: a fresh background).
	[[nodiscard]] PressAction press(Press p, LiveState coreState, bool hasBackground);

	// The core's state after the turn (it changes by itself when learning completes) in,
	// the state it must be in out: kFault while a cause is outstanding, the interrupted state
	// when the last clears. Checks the stall and no-pair bounds, writes the lines, sets the LED.
	[[nodiscard]] LiveState update(LiveState coreState, uint64_t nowNs);

	// After update(): true when the pairer should re-pair by arrival
	// (StereoPairer::resyncByArrival): at the turn the no-pair cause is raised, and again
	// each kNoPairNs in which no pair formed while it stays outstanding.
	[[nodiscard]] bool takeResync(uint64_t nowNs);

	[[nodiscard]] bool faulted() const { return outstanding_ != 0; }
	// Whether cause c (0, 1: camera; 2: pairing) is outstanding.
	[[nodiscard]] bool cause(int c) const { return (outstanding_ >> c) & 1u; }
	[[nodiscard]] LedPattern ledPattern() const { return led_.pattern(); }
	[[nodiscard]] bool ledLevelAt(uint64_t nowNs) const { return led_.levelAt(nowNs); }
	[[nodiscard]] uint64_t ledNextChangeNs(uint64_t nowNs) const { return led_.nextChangeNs(nowNs); }
	// The next time update() has something to check (a stall or no-pair bound); UINT64_MAX
	// when none.
	[[nodiscard]] uint64_t nextDeadlineNs() const;

private:
	static constexpr int kCauses = 3;
	static constexpr int kPairing = 2;
	void raise(int c, const std::string &message, uint64_t nowNs);
	void good(int c, uint64_t nowNs);
	[[nodiscard]] uint64_t stallDeadline(int view) const;

	SupervisorSink *sink_ = nullptr;
	std::string name_[2];
	std::string lastMessage_[2]; // the latest error of each camera, while outstanding
	std::string faultMessage_;   // the latest cause's message (STATUS=fault: ...)
	uint64_t startNs_ = 0;
	uint64_t lastUpdateNs_ = 0;
	bool seenFrame_[2] = {false, false};
	bool ended_[2] = {false, false};
	uint64_t lastFrameNs_[2] = {0, 0};
	uint64_t pairsTotal_ = 0;
	uint64_t lastPairNs_ = 0;   // or the time both cameras became healthy, whichever is later
	bool pairCheck_ = false;    // both cameras healthy and delivering at the last turn
	uint64_t skewNs_ = 0, boundNs_ = 0;
	uint32_t outstanding_ = 0;	    // bit per cause
	bool haveGood_[kCauses] = {};	    // a good event since the cause's latest fault
	uint64_t goodSince_[kCauses] = {}; // the first of them
	bool inFault_ = false;
	bool resyncArmed_ = true;  // the no-pair cause not outstanding at the last takeResync()
	uint64_t resyncAtNs_ = 0;  // the latest resync asked for, or pair seen after it
	uint64_t resyncPairs_ = 0; // pairsTotal_ then
	LiveState resume_ = LiveState::kIdle;
	LiveState announced_ = LiveState(0xff);
	StatusLed led_;
};

} // namespace mocapi::fw
