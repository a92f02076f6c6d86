// The daemon's state switch (live/supervisor.hpp) driven with a made-up clock: the state it
// puts the core in, the LED pattern and level, and the lines it writes to the log and to
// systemd, for cameras lost and back, stalling silently, both at once, never starting, no
// pair forming, a recording ending, and the button during and outside a fault.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "live/supervisor.hpp"

using namespace mocapi::fw;

namespace {

constexpr uint64_t kMs = 1'000'000;
constexpr uint64_t kS = 1'000'000'000;
constexpr uint64_t kFrameNs = 33 * kMs;

class Lines final : public SupervisorSink {
public:
	void logLine(const std::string &l) override { log.push_back(l); }
	void notify(const std::string &m) override { notes.push_back(m); }
	std::vector<std::string> log, notes;
	void clear()
	{
		log.clear();
		notes.clear();
	}
};

// A daemon's main loop in miniature: a turn every kFrameNs in which each camera delivers a
// frame or not, a pair forms when both did, the core's state follows what update() says.
struct Loop {
	LiveSupervisor sup;
	Lines lines;
	LiveState state = LiveState::kTracking;
	uint64_t now = 1000 * kS;
	uint64_t pairs = 0;
	uint64_t skewNs = 0;
	bool pairing = true; // frames of both cameras in one turn pair

	explicit Loop(LiveState s)
	{
		state = s;
		sup.start("left", "right", now, &lines);
		state = sup.update(state, now);
	}
	// Runs turns until `until` (exclusive), each camera delivering as told.
	void run(uint64_t forNs, bool left, bool right)
	{
		const uint64_t until = now + forNs;
		while (now + kFrameNs <= until)
			turn(left, right);
	}
	// One turn, kFrameNs after the last.
	void turn(bool left, bool right)
	{
		now += kFrameNs;
		if (left)
			sup.cameraFrame(0, now);
		if (right)
			sup.cameraFrame(1, now);
		if (left && right && pairing)
			++pairs;
		sup.pairs(pairs, skewNs, 16'666'666, now);
		state = sup.update(state, now);
	}
};

TEST(Supervisor, StartAnnouncesTheStateAndShowsItsPattern)
{
	const struct {
		LiveState s;
		const char *note;
		LedPattern led;
	} cases[] = {{LiveState::kIdle, "STATUS=idle", LedPattern::kOff},
		     {LiveState::kLearning, "STATUS=learning background", LedPattern::kSlowBlink},
		     {LiveState::kTracking, "STATUS=tracking", LedPattern::kOn}};
	for (const auto &c : cases) {
		Loop l(c.s);
		EXPECT_EQ(l.state, c.s);
		EXPECT_EQ(l.lines.notes, std::vector<std::string>{c.note});
		EXPECT_TRUE(l.lines.log.empty());
		EXPECT_EQ(l.sup.ledPattern(), c.led);
		l.run(3 * kS, true, true);
		EXPECT_EQ(l.state, c.s);
		EXPECT_EQ(l.lines.notes.size(), 1u); // nothing changed, nothing announced
	}
	// Slow blink: lit for the first half of each second from the pattern's start.
	Loop l(LiveState::kLearning);
	const uint64_t t = l.now;
	EXPECT_TRUE(l.sup.ledLevelAt(t));
	EXPECT_TRUE(l.sup.ledLevelAt(t + 499 * kMs));
	EXPECT_FALSE(l.sup.ledLevelAt(t + 500 * kMs));
	EXPECT_TRUE(l.sup.ledLevelAt(t + 1000 * kMs));
}

TEST(Supervisor, CameraLostThenBackResumesOnlyAfterItsFramesFlowForASecond)
{
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	l.lines.clear();
	l.sup.cameraError(0, "left: disconnected (ENODEV)", l.now);
	l.turn(false, true);
	const uint64_t faultAt = l.now;
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_EQ(l.lines.log, std::vector<std::string>{"fault: left: disconnected (ENODEV)"});
	EXPECT_EQ(l.lines.notes, std::vector<std::string>{"STATUS=fault: left: disconnected (ENODEV)"});
	// Fast blink from the fault on: 100 ms lit, 100 ms dark.
	EXPECT_EQ(l.sup.ledPattern(), LedPattern::kFastBlink);
	EXPECT_TRUE(l.sup.ledLevelAt(faultAt + 99 * kMs));
	EXPECT_FALSE(l.sup.ledLevelAt(faultAt + 100 * kMs));
	EXPECT_TRUE(l.sup.ledLevelAt(faultAt + 200 * kMs));
	// The other camera's frames alone do not end the fault, however long they flow; the
	// same report again is not repeated; the silence of the lost camera is not a second line.
	l.run(1 * kS, false, true);
	l.sup.cameraError(0, "left: disconnected (ENODEV)", l.now);
	l.run(3 * kS, false, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_EQ(l.lines.log.size(), 1u);
	EXPECT_EQ(l.lines.notes.size(), 1u);
	// Back: still a fault 0.9 s after its first frame, tracking from 1 s on.
	l.turn(true, true);
	const uint64_t backAt = l.now;
	l.run(900 * kMs, true, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	for (int i = 0; i < 100 && l.state == LiveState::kFault; ++i)
		l.turn(true, true);

	EXPECT_GE(l.now - backAt, LiveSupervisor::kRecoverNs);
	EXPECT_LT(l.now - backAt, LiveSupervisor::kRecoverNs + kFrameNs);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_EQ(l.lines.log.back(), "cameras back: tracking");
	EXPECT_EQ(l.lines.notes.back(), "STATUS=tracking");
	EXPECT_EQ(l.sup.ledPattern(), LedPattern::kOn);
	EXPECT_TRUE(l.sup.ledLevelAt(l.now + 150 * kMs));
}

TEST(Supervisor, ASilentlyStalledCameraIsAFaultAfterTwoSeconds)
{
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	const uint64_t lastLeft = l.now;
	l.lines.clear();
	l.run(LiveSupervisor::kStallNs - kFrameNs, false, true);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_TRUE(l.lines.log.empty());
	l.run(2 * kFrameNs, false, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_GE(l.sup.nextDeadlineNs(), l.now); // no busy loop while stalled
	EXPECT_EQ(l.lines.log, std::vector<std::string>{"fault: left: no frame for 2.0 s"});
	EXPECT_EQ(l.lines.notes, std::vector<std::string>{"STATUS=fault: left: no frame for 2.0 s"});
	EXPECT_GT(l.now - lastLeft, LiveSupervisor::kStallNs - 1);
	l.run(5 * kS, false, true);
	EXPECT_EQ(l.lines.log.size(), 1u);
	// One frame, then silence again: not back, no new line.
	l.turn(true, true);
	l.run(3 * kS, false, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_EQ(l.lines.log.size(), 1u);
	l.run(1100 * kMs, true, true);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_EQ(l.lines.log.back(), "cameras back: tracking");
}

TEST(Supervisor, BothCamerasStallingIsOneFaultUntilBothFlowAgain)
{
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	l.lines.clear();
	l.run(3 * kS, false, false);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_EQ(l.lines.log, (std::vector<std::string>{"fault: left: no frame for 2.0 s",
							 "fault: right: no frame for 2.0 s"}));
	EXPECT_EQ(l.lines.notes, std::vector<std::string>{"STATUS=fault: right: no frame for 2.0 s"});
	EXPECT_FALSE(l.sup.cause(2)); // no pairing fault on top: the cameras are the cause
	// The left camera back alone: still a fault.
	l.run(2 * kS, true, false);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_FALSE(l.sup.cause(0));
	EXPECT_TRUE(l.sup.cause(1));
	l.run(1100 * kMs, true, true);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_EQ(l.lines.log.back(), "cameras back: tracking");
	EXPECT_EQ(l.lines.notes.back(), "STATUS=tracking");
}

TEST(Supervisor, TheMainLoopHeldUpIsNoCameraStall)
{
	// 2.8 s without an update (the pipeline re-initialised on a slow machine), then a turn in
	// which the hand-offs happen to be empty: not a stall; 2 s more of silence is one.
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	l.lines.clear();
	l.now += 2800 * kMs;
	l.turn(false, false);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_TRUE(l.lines.log.empty());
	l.run(LiveSupervisor::kStallNs - 2 * kFrameNs, false, false);
	EXPECT_EQ(l.state, LiveState::kTracking);
	l.run(3 * kFrameNs, false, false);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_EQ(l.lines.log.size(), 2u);
}

TEST(Supervisor, ACameraThatNeverDeliversIsAFaultFiveSecondsAfterStart)
{
	Loop l(LiveState::kLearning);
	l.run(LiveSupervisor::kFirstFrameNs - kFrameNs, false, true);
	EXPECT_EQ(l.state, LiveState::kLearning);
	l.run(2 * kFrameNs, false, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	EXPECT_EQ(l.lines.log, std::vector<std::string>{"fault: left: no frame in the first 5.0 s"});
}

TEST(Supervisor, AFaultReturnsToTheStateItInterrupted)
{
	for (const LiveState s : {LiveState::kIdle, LiveState::kLearning, LiveState::kTracking}) {
		Loop l(s);
		l.run(500 * kMs, true, true);
		l.sup.cameraError(1, "right: VIDIOC_DQBUF: Input/output error", l.now);
		l.turn(true, false);
		EXPECT_EQ(l.state, LiveState::kFault);
		EXPECT_EQ(l.sup.ledPattern(), LedPattern::kFastBlink);
		l.run(1100 * kMs, true, true);
		EXPECT_EQ(l.state, s);
		EXPECT_EQ(l.sup.ledPattern(), ledPatternOf(s));
		EXPECT_EQ(l.lines.log.back(), std::string("cameras back: ") + liveStateName(s));
	}
}

TEST(Supervisor, AnotherErrorWhileComingBackStartsTheSecondOver)
{
	Loop l(LiveState::kTracking);
	l.sup.cameraError(0, "left: disconnected (ENODEV)", l.now);
	l.turn(false, true);
	l.run(900 * kMs, true, true);
	l.sup.cameraError(0, "left: VIDIOC_STREAMON: No such device", l.now);
	l.turn(true, true);
	EXPECT_EQ(l.lines.log.back(), "fault: left: VIDIOC_STREAMON: No such device");
	l.run(900 * kMs, true, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	l.run(200 * kMs, true, true);
	EXPECT_EQ(l.state, LiveState::kTracking);
}

TEST(Supervisor, NoPairWhileBothDeliverIsAFaultNamingTheSkew)
{
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	l.lines.clear();
	l.pairing = false;
	l.skewNs = 50 * kMs;
	l.run(LiveSupervisor::kNoPairNs - kFrameNs, true, true);
	EXPECT_EQ(l.state, LiveState::kTracking);
	l.run(2 * kFrameNs, true, true);
	EXPECT_EQ(l.state, LiveState::kFault);
	const std::string m = "no pair for 2.0 s: left and right capture times 50.00 ms apart, more "
			      "than the pairing bound 16.66 ms ([pairing] max_skew_ms)";
	EXPECT_EQ(l.lines.log, std::vector<std::string>{"fault: " + m});
	EXPECT_EQ(l.lines.notes, std::vector<std::string>{"STATUS=fault: " + m});
	l.run(3 * kS, true, true);
	EXPECT_EQ(l.lines.log.size(), 1u);
	l.pairing = true;
	l.run(1100 * kMs, true, true);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_EQ(l.lines.log.back(), "cameras back: tracking");
}

TEST(Supervisor, NoPairAsksForAResyncWhenRaisedAndEveryTwoSecondsWithoutAPair)
{
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	EXPECT_FALSE(l.sup.takeResync(l.now)) << "pairs flow";
	l.pairing = false;
	l.skewNs = 100 * kMs;
	std::vector<uint64_t> asked;
	const uint64_t from = l.now;
	for (uint64_t until = l.now + 5 * kS; l.now < until;) {
		l.turn(true, true);
		if (l.sup.takeResync(l.now))
			asked.push_back(l.now - from);
	}
	// At the fault (2 s after the last pair), then each 2 s without a pair.
	ASSERT_EQ(asked.size(), 2u);
	EXPECT_GE(asked[0], LiveSupervisor::kNoPairNs);
	EXPECT_LE(asked[0], LiveSupervisor::kNoPairNs + kFrameNs);
	EXPECT_GE(asked[1] - asked[0], LiveSupervisor::kNoPairNs);
	EXPECT_LE(asked[1] - asked[0], LiveSupervisor::kNoPairNs + kFrameNs);
	// Pairs again: no resync while they flow, the fault ends by the usual rule, and a later
	// no-pair fault asks again at once.
	l.pairing = true;
	for (uint64_t until = l.now + 3 * kS; l.now < until;) {
		l.turn(true, true);
		EXPECT_FALSE(l.sup.takeResync(l.now));
	}
	EXPECT_EQ(l.state, LiveState::kTracking);
	l.pairing = false;
	bool again = false;
	for (uint64_t until = l.now + LiveSupervisor::kNoPairNs + 2 * kFrameNs; l.now < until;) {
		l.turn(true, true);
		again = again || l.sup.takeResync(l.now);
	}
	EXPECT_TRUE(again);
}

TEST(Supervisor, ARecordingThatEndedIsNoStall)
{
	Loop l(LiveState::kTracking);
	l.run(1 * kS, true, true);
	l.sup.cameraEnded(0);
	l.sup.cameraEnded(1);
	l.run(10 * kS, false, false);
	EXPECT_EQ(l.state, LiveState::kTracking);
	EXPECT_TRUE(l.lines.log.empty());
	EXPECT_EQ(l.sup.nextDeadlineNs(), UINT64_MAX);
}

TEST(Supervisor, ButtonOutsideAndDuringAFault)
{
	Loop l(LiveState::kTracking);
	EXPECT_EQ(l.sup.press(Press::kNone, LiveState::kTracking, true), PressAction::kNone);
	EXPECT_EQ(l.sup.press(Press::kShort, LiveState::kTracking, true), PressAction::kIdle);
	EXPECT_EQ(l.sup.press(Press::kShort, LiveState::kIdle, true), PressAction::kTracking);
	EXPECT_EQ(l.sup.press(Press::kShort, LiveState::kIdle, false), PressAction::kStartLearning);
	EXPECT_EQ(l.sup.press(Press::kShort, LiveState::kLearning, false), PressAction::kNone);
	EXPECT_EQ(l.sup.press(Press::kLong, LiveState::kTracking, true), PressAction::kStartLearning);
	EXPECT_EQ(l.lines.log, (std::vector<std::string>{
				   "button: idle", "button: tracking",
				   "button: tracking, learning the background first",
				   "button: learning the background"}));
	l.lines.clear();
	l.sup.cameraError(0, "left: disconnected (ENODEV)", l.now);
	l.turn(false, true);
	EXPECT_EQ(l.sup.press(Press::kShort, l.state, true), PressAction::kNone);
	EXPECT_EQ(l.sup.press(Press::kLong, l.state, true), PressAction::kNone);
	EXPECT_EQ(l.lines.log, (std::vector<std::string>{
				   "fault: left: disconnected (ENODEV)",
				   "button: ignored during the fault (short press)",
				   "button: ignored during the fault (long press)"}));
	EXPECT_EQ(l.state, LiveState::kFault);
}

} // namespace
