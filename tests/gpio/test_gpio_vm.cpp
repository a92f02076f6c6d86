// hal GPIO, the status LED and the button against the kernel's gpio-sim driver, in the test
// VM (tools/vm/README.md, --setup gpio-sim): one simulated chip labelled $MOCAPI_VM_GPIO_LABEL,
// named $MOCAPI_VM_GPIO_CHIP (never assumed to be gpiochip0), lines GPIO17 (LED) and GPIO27
// (button). The simulator's side, $MOCAPI_VM_GPIO_SIM/sim_gpioN/, reads back what an output
// drives (value) and makes input edges (writing pull-up / pull-down to pull).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/gpio.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "live/indicators.hpp"
#include "support/thread_allocs.hpp"

using namespace mocapi;
using hal::GpioLineSpec;

// Allocations are counted on the counting thread (the LED loop and the button loop).
using mocapi::test::threadAllocations;

namespace {

constexpr uint64_t kMs = 1'000'000;

std::string env(const char *name)
{
	const char *v = std::getenv(name);
	return v ? v : "";
}

struct Vm {
	std::string chip;  // e.g. gpiochip0
	std::string label; // e.g. vm-sim
	std::string sim;   // .../gpio-sim.0/gpiochipN
};

Vm vm()
{
	return {env("MOCAPI_VM_GPIO_CHIP"), env("MOCAPI_VM_GPIO_LABEL"), env("MOCAPI_VM_GPIO_SIM")};
}

class GpioVm : public ::testing::Test {
protected:
	void SetUp() override
	{
		ASSERT_NE(env("MOCAPI_VM"), "")
		    << "runs inside the test VM only (tools/vm/run.sh --setup gpio-sim)";
		v_ = vm();
		ASSERT_NE(v_.chip, "");
		ASSERT_NE(v_.label, "");
		ASSERT_NE(v_.sim, "");
		ASSERT_NE(v_.chip, v_.label);
	}
	Vm v_;
};

// The simulator's files of a line by offset.
std::string readSim(const Vm &v, int offset, const char *file)
{
	const std::string path = v.sim + "/sim_gpio" + std::to_string(offset) + "/" + file;
	FILE *f = std::fopen(path.c_str(), "r");
	if (!f)
		return "cannot open " + path;
	char buf[64] = {};
	const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
	std::fclose(f);
	std::string s(buf, n);
	while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
		s.pop_back();
	return s;
}

// Opened once per script so a bounce train is not slowed by open/close.
class SimPull {
public:
	SimPull(const Vm &v, int offset)
	{
		const std::string path = v.sim + "/sim_gpio" + std::to_string(offset) + "/pull";
		fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
	}
	~SimPull()
	{
		if (fd_ >= 0)
			::close(fd_);
	}
	bool ok() const { return fd_ >= 0; }
	// Physical level: true = pull-up (high).
	bool set(bool high)
	{
		const char *s = high ? "pull-up" : "pull-down";
		return ::pwrite(fd_, s, std::strlen(s), 0) == ssize_t(std::strlen(s));
	}

private:
	int fd_ = -1;
};

// What the kernel says about a line (uAPI v2 line info), found by name.
struct LineInfo {
	bool found = false;
	uint32_t offset = 0;
	uint64_t flags = 0;
	std::string consumer;
};

LineInfo lineInfo(const Vm &v, const std::string &name)
{
	LineInfo out;
	const int fd = ::open(("/dev/" + v.chip).c_str(), O_RDONLY | O_CLOEXEC);
	if (fd < 0)
		return out;
	gpiochip_info chip{};
	if (ioctl(fd, GPIO_GET_CHIPINFO_IOCTL, &chip) == 0) {
		for (uint32_t i = 0; i < chip.lines; ++i) {
			gpio_v2_line_info li{};
			li.offset = i;
			if (ioctl(fd, GPIO_V2_GET_LINEINFO_IOCTL, &li) == 0 && name == li.name) {
				out = {true, i, li.flags, li.consumer};
				break;
			}
		}
	}
	::close(fd);
	return out;
}

// A button press script run in a thread while the caller's loop classifies.
struct Step {
	bool high; // physical level to pull to
	uint64_t holdNs;
};

std::vector<Step> bounceTrain(bool finalHigh, int edges, uint64_t gapNs)
{
	std::vector<Step> s;
	for (int i = 0; i < edges; ++i) {
		const bool high = (edges - 1 - i) % 2 == 0 ? finalHigh : !finalHigh;
		s.push_back({high, gapNs});
	}
	return s;
}

struct Classified {
	std::vector<std::pair<fw::Press, uint64_t>> presses; // and when reported
	std::vector<hal::GpioEdge> edges;
	std::vector<uint64_t> writeNs; // when each pull was written (just before)
	long readAllocs = 0;	       // allocations inside readEdge()
	bool writesOk = true;
};

// Runs the script on the button line (offset) in a thread, and the classifier on the hal input
// in this one, as the daemon's loop does: poll the edge fd until the classifier's deadline,
// feed the waiting edges, then tick. Ends `tailNs` after the script.
Classified classify(const Vm &v, int offset, hal::GpioInput &in, const std::vector<Step> &script,
		    uint64_t tailNs)
{
	Classified out;
	fw::ButtonClassifier button;
	std::atomic<bool> done{false};
	std::atomic<uint64_t> endNs{UINT64_MAX};
	std::vector<uint64_t> writes;
	bool writesOk = true;
	std::thread presser([&] {
		SimPull pull(v, offset);
		writesOk = pull.ok();
		for (const Step &s : script) {
			const uint64_t t = hal::monotonicNs();
			writes.push_back(t);
			writesOk = pull.set(s.high) && writesOk;
			hal::sleepUntilNs(t + s.holdNs);
		}
		endNs = hal::monotonicNs() + tailNs;
		done = true;
	});
	for (;;) {
		const uint64_t now = hal::monotonicNs();
		if (done && now >= endNs)
			break;
		const uint64_t deadline = std::min(button.nextDeadlineNs(), now + 20 * kMs);
		pollfd p{in.pollFd(), POLLIN, 0};
		const int timeoutMs = deadline > now ? int((deadline - now + kMs - 1) / kMs) : 0;
		(void)::poll(&p, 1, timeoutMs);
		hal::GpioEdge e;
		std::string err;
		for (;;) {
			const long a0 = threadAllocations();
			const bool got = in.readEdge(&e, &err);
			out.readAllocs += threadAllocations() - a0;
			if (!got)
				break;
			out.edges.push_back(e);
			const fw::Press r = button.onEdge(e.active, e.tNs);
			if (r != fw::Press::kNone)
				out.presses.emplace_back(r, e.tNs);
		}
		EXPECT_EQ(err, "");
		const uint64_t t = hal::monotonicNs();
		const fw::Press r = button.onTick(t);
		if (r != fw::Press::kNone)
			out.presses.emplace_back(r, t);
	}
	presser.join();
	out.writeNs = writes;
	out.writesOk = writesOk;
	return out;
}

GpioLineSpec buttonSpec(const std::string &chip)
{
	GpioLineSpec s;
	s.chip = chip;
	s.line = "GPIO27";
	s.activeLow = true;
	s.bias = GpioLineSpec::Bias::kPullUp;
	s.consumer = "mocapi-button";
	return s;
}

std::string printPresses(const Classified &c, uint64_t t0)
{
	std::string s;
	for (const auto &[p, t] : c.presses)
		s += std::string(p == fw::Press::kShort ? "short" : "long") + "@" +
		     std::to_string((t - t0) / kMs) + "ms ";
	s += "| edges:";
	for (const auto &e : c.edges)
		s += std::string(" ") + (e.active ? "+" : "-") +
		     std::to_string(double(e.tNs - t0) / 1e6) + "ms";
	return s;
}

// Whether the kernel saw the script as written: one edge per pull, and every step meant to be
// shorter than the debounce time (a bounce) shorter in the kernel's timestamps too. On a
// loaded host the VM may be descheduled mid-train, which stretches a bounce into a real level.
bool asWritten(const Classified &c, const std::vector<Step> &script, std::string *why)
{
	if (c.edges.size() != script.size()) {
		*why = std::to_string(c.edges.size()) + " edges for " +
		       std::to_string(script.size()) + " pulls";
		return false;
	}
	for (size_t i = 0; i + 1 < script.size(); ++i) {
		const uint64_t gap = c.edges[i + 1].tNs - c.edges[i].tNs;
		if (script[i].holdNs < fw::ButtonClassifier::kDebounceNs &&
		    gap >= fw::ButtonClassifier::kDebounceNs) {
			*why = "a bounce lasted " + std::to_string(double(gap) / 1e6) + " ms";
			return false;
		}
	}
	return true;
}

// classify(), tried up to three times until the kernel saw the script as written.
Classified classifyAsWritten(const Vm &v, int offset, hal::GpioInput &in,
			     const std::vector<Step> &script, uint64_t tailNs, const char *what)
{
	Classified c;
	for (int attempt = 1; attempt <= 3; ++attempt) {
		c = classify(v, offset, in, script, tailNs);
		std::string why;
		if (asWritten(c, script, &why))
			return c;
		std::printf("%s: attempt %d disturbed (%s), again\n", what, attempt, why.c_str());
		hal::sleepUntilNs(hal::monotonicNs() + 200 * kMs);
	}
	ADD_FAILURE() << what << ": the stimulus never reached the line as written";
	return c;
}

} // namespace

TEST_F(GpioVm, ChipFoundByConfigfsNameAndByLabelLinesByName)
{
	const LineInfo led = lineInfo(v_, "GPIO17");
	ASSERT_TRUE(led.found);
	for (const std::string &chip : {v_.chip, v_.label}) {
		std::string err;
		GpioLineSpec spec{chip, "GPIO17"};
		spec.consumer = "mocapi-led";
		auto out = hal::openGpioOutput(spec, &err);
		ASSERT_TRUE(out) << chip << ": " << err;
		const LineInfo li = lineInfo(v_, "GPIO17");
		EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_USED);
		EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_OUTPUT);
		EXPECT_FALSE(li.flags & GPIO_V2_LINE_FLAG_ACTIVE_LOW);
		EXPECT_EQ(li.consumer, "mocapi-led");
		EXPECT_EQ(readSim(v_, int(li.offset), "value"), "0") << "requested inactive";
		ASSERT_TRUE(out->set(true, &err)) << err;
		EXPECT_EQ(readSim(v_, int(li.offset), "value"), "1");
		ASSERT_TRUE(out->set(false, &err)) << err;
		EXPECT_EQ(readSim(v_, int(li.offset), "value"), "0");
	}
	// Released with the object.
	EXPECT_FALSE(lineInfo(v_, "GPIO17").flags & GPIO_V2_LINE_FLAG_USED);
}

TEST_F(GpioVm, ErrorsNameWhatIsMissingOrBusy)
{
	std::string err;
	EXPECT_FALSE(hal::openGpioOutput({v_.label, "GPIO99"}, &err));
	EXPECT_EQ(err, "GPIO line 'GPIO99' on chip '" + v_.label +
			   "': the chip has no line of that name");
	EXPECT_FALSE(hal::openGpioOutput({"pinctrl-bcm2711", "GPIO17"}, &err));
	EXPECT_NE(err.find("no GPIO chip named or labelled 'pinctrl-bcm2711'"), std::string::npos)
	    << err;
	EXPECT_NE(err.find(v_.chip + " [" + v_.label + "]"), std::string::npos)
	    << "lists the chips found: " << err;
	auto first = hal::openGpioOutput({v_.label, "GPIO17"}, &err);
	ASSERT_TRUE(first) << err;
	EXPECT_FALSE(hal::openGpioInput({v_.label, "GPIO17"}, &err));
	EXPECT_NE(err.find("request failed: Device or resource busy"), std::string::npos) << err;
}

TEST_F(GpioVm, ActiveLowOutputDrivesTheLineLowWhenActive)
{
	std::string err;
	const LineInfo led = lineInfo(v_, "GPIO17");
	GpioLineSpec spec{v_.label, "GPIO17", true};
	auto out = hal::openGpioOutput(spec, &err);
	ASSERT_TRUE(out) << err;
	EXPECT_TRUE(lineInfo(v_, "GPIO17").flags & GPIO_V2_LINE_FLAG_ACTIVE_LOW);
	EXPECT_EQ(readSim(v_, int(led.offset), "value"), "1") << "inactive = high";
	ASSERT_TRUE(out->set(true, &err)) << err;
	EXPECT_EQ(readSim(v_, int(led.offset), "value"), "0");
	ASSERT_TRUE(out->set(false, &err)) << err;
	EXPECT_EQ(readSim(v_, int(led.offset), "value"), "1");
}

// The LED's patterns through hal, read back from the simulator by a sampler thread: every
// change the simulator shows, with the monotonic time it was seen.
TEST_F(GpioVm, LedPatternsTimedOnTheLine)
{
	std::string err;
	const LineInfo led = lineInfo(v_, "GPIO17");
	auto out = hal::openGpioOutput({v_.label, "GPIO17"}, &err);
	ASSERT_TRUE(out) << err;

	// The daemon's LED loop: sleep until the pattern's next change, write the level. A run in
	// which the host stalled the VM (the loop woke more than 20 ms late, or the sampler looked
	// more than 30 ms after its last look) says nothing about the LED's timing: it is played
	// again, up to five times.
	std::vector<std::pair<uint64_t, bool>> seen; // sampler: (time, level) at each change
	long setAllocs = 0, sets = 0;
	uint64_t offAt = 0, onAt = 0, slowAt = 0, fastAt = 0, endAt = 0;
	const uint64_t kStall = 20 * kMs, kSampleGap = 30 * kMs;
	bool steady = false;
	for (int attempt = 1; attempt <= 5 && !steady; ++attempt) {
		seen.clear();
		std::atomic<bool> stop{false};
		uint64_t sampleGap = 0, late = 0;
		std::thread sampler([&] {
			const std::string path =
			    v_.sim + "/sim_gpio" + std::to_string(led.offset) + "/value";
			const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
			if (fd < 0)
				return;
			int last = -1;
			uint64_t prev = hal::monotonicNs();
			while (!stop) {
				char c = 0;
				const uint64_t now = hal::monotonicNs();
				sampleGap = std::max(sampleGap, now - prev);
				prev = now;
				if (::pread(fd, &c, 1, 0) == 1 && (c == '0' || c == '1') &&
				    c - '0' != last) {
					last = c - '0';
					seen.emplace_back(now, last == 1);
				}
				::usleep(1000);
			}
			::close(fd);
		});
		fw::StatusLed status;
		auto runFor = [&](fw::LedPattern p, uint64_t durNs) -> uint64_t {
			const uint64_t t0 = hal::monotonicNs();
			status.setPattern(p, t0);
			for (uint64_t t = t0; t < t0 + durNs;) {
				const long a0 = threadAllocations();
				EXPECT_TRUE(out->set(status.levelAt(t), &err)) << err;
				setAllocs += threadAllocations() - a0;
				++sets;
				const uint64_t next = std::min(status.nextChangeNs(t), t0 + durNs);
				hal::sleepUntilNs(next);
				const uint64_t woke = hal::monotonicNs();
				late = std::max(late, woke > next ? woke - next : 0);
				t = std::max(next, woke);
			}
			return t0;
		};
		offAt = runFor(fw::LedPattern::kOff, 300 * kMs);
		onAt = runFor(fw::LedPattern::kOn, 300 * kMs);
		slowAt = runFor(fw::LedPattern::kSlowBlink, 3000 * kMs);
		fastAt = runFor(fw::LedPattern::kFastBlink, 1000 * kMs);
		endAt = runFor(fw::LedPattern::kOff, 200 * kMs);
		stop = true;
		sampler.join();
		steady = late <= kStall && sampleGap <= kSampleGap;
		if (!steady)
			std::printf("LED run %d disturbed (loop %.1f ms late, sampler gap %.1f "
				    "ms), again\n",
				    attempt, double(late) / 1e6, double(sampleGap) / 1e6);
	}
	ASSERT_TRUE(steady) << "the host stalled the VM in every run";

	// Changes seen within [from, to) and the intervals between them.
	auto window = [&](uint64_t from, uint64_t to) {
		std::vector<std::pair<uint64_t, bool>> w;
		for (const auto &s : seen)
			if (s.first >= from && s.first < to)
				w.push_back(s);
		return w;
	};
	const uint64_t lag = kSampleGap; // a change may be seen this late
	EXPECT_TRUE(window(offAt + lag, onAt).empty()) << "off stays off";
	ASSERT_EQ(window(onAt, onAt + lag).size(), 1u) << "lit at once";
	EXPECT_TRUE(window(onAt, onAt + lag)[0].second);
	EXPECT_TRUE(window(onAt + lag, slowAt).empty()) << "on stays on";

	auto checkBlink = [&](uint64_t from, uint64_t to, uint64_t halfNs, size_t changes,
			      const char *what) {
		// Changes strictly inside the pattern's run: the k-th at from + k * half.
		const auto w = window(from + lag, to - lag);
		EXPECT_EQ(w.size(), changes) << what;
		std::vector<uint64_t> gaps;
		for (size_t i = 1; i < w.size(); ++i) {
			EXPECT_NE(w[i].second, w[i - 1].second) << what;
			gaps.push_back(w[i].first - w[i - 1].first);
		}
		ASSERT_GE(gaps.size(), 3u) << what;
		EXPECT_NEAR(double(w[0].first - from), double(halfNs), double(lag))
		    << what << ": phase";
		std::sort(gaps.begin(), gaps.end());
		const uint64_t median = gaps[gaps.size() / 2];
		std::printf(
		    "%s: %zu changes, half periods %.1f / %.1f / %.1f ms (min / median / max), "
		    "nominal %.0f ms\n",
		    what, w.size(), double(gaps.front()) / 1e6, double(median) / 1e6,
		    double(gaps.back()) / 1e6, double(halfNs) / 1e6);
		EXPECT_NEAR(double(median), double(halfNs), 10.0 * kMs) << what;
		// Each change is written at most kStall late and seen at most lag later.
		EXPECT_GE(gaps.front() + kStall + lag, halfNs) << what;
		EXPECT_LE(gaps.back(), halfNs + kStall + lag) << what;
	};
	// Slow: from "on", first change (off) at 0.5 s, then every 0.5 s up to 2.5 s. Fast: starts
	// lit, changes at 0.1 .. 0.9 s.
	checkBlink(slowAt, fastAt, 500 * kMs, 5, "slow blink (1 Hz)");
	checkBlink(fastAt, endAt, 100 * kMs, 9, "fast blink (5 Hz)");
	ASSERT_FALSE(seen.empty());
	EXPECT_FALSE(seen.back().second) << "off at the end";
	EXPECT_EQ(setAllocs, 0) << "set() allocates nothing, " << sets << " calls";
}

TEST_F(GpioVm, ButtonEdgesAreLogicalWithMonotonicKernelTimestamps)
{
	std::string err;
	const LineInfo info = lineInfo(v_, "GPIO27");
	ASSERT_TRUE(info.found);
	auto in = hal::openGpioInput(buttonSpec(v_.chip), &err);
	ASSERT_TRUE(in) << err;
	const LineInfo li = lineInfo(v_, "GPIO27");
	EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_INPUT);
	EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_ACTIVE_LOW);
	EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_BIAS_PULL_UP);
#if MOCAPI_GPIOD_API == 2
	// Only uAPI v2 requests (libgpiod 2.x) show their edge detection in the line info; the
	// edges below are what counts for both.
	EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_EDGE_RISING);
	EXPECT_TRUE(li.flags & GPIO_V2_LINE_FLAG_EDGE_FALLING);
#endif
	EXPECT_EQ(li.consumer, "mocapi-button");
	// The requested pull-up holds the simulated line high: released.
	EXPECT_EQ(readSim(v_, int(info.offset), "pull"), "pull-up");
	bool active = true;
	ASSERT_TRUE(in->value(&active, &err)) << err;
	EXPECT_FALSE(active);
	hal::GpioEdge e;
	EXPECT_FALSE(in->readEdge(&e, &err)) << "no edge yet";
	EXPECT_EQ(err, "");

	SimPull pull(v_, int(info.offset));
	ASSERT_TRUE(pull.ok());
	for (const bool press : {true, false, true, false}) {
		const uint64_t before = hal::monotonicNs();
		ASSERT_TRUE(pull.set(!press)); // active low: pressed = pulled down
		pollfd p{in->pollFd(), POLLIN, 0};
		ASSERT_EQ(::poll(&p, 1, 1000), 1) << "an edge within 1 s";
		ASSERT_TRUE(in->readEdge(&e, &err)) << err;
		const uint64_t after = hal::monotonicNs();
		EXPECT_EQ(e.active, press);
		EXPECT_GE(e.tNs, before);
		EXPECT_LE(e.tNs, after);
		ASSERT_TRUE(in->value(&active, &err)) << err;
		EXPECT_EQ(active, press);
		EXPECT_FALSE(in->readEdge(&e, &err)) << "one edge per change";
	}
}

TEST_F(GpioVm, ButtonPressesClassified)
{
	std::string err;
	const LineInfo info = lineInfo(v_, "GPIO27");
	ASSERT_TRUE(info.found);
	auto in = hal::openGpioInput(buttonSpec(v_.label), &err);
	ASSERT_TRUE(in) << err;
	const int off = int(info.offset);
	const bool kUp = true, kDown = false; // released, pressed (active low)

	{
		const uint64_t t0 = hal::monotonicNs();
		const Classified c =
		    classify(v_, off, *in, {{kDown, 200 * kMs}, {kUp, 0}}, 300 * kMs);
		ASSERT_TRUE(c.writesOk);
		ASSERT_EQ(c.presses.size(), 1u) << printPresses(c, t0);
		EXPECT_EQ(c.presses[0].first, fw::Press::kShort) << printPresses(c, t0);
	}
	{
		// Held 2.5 s: long, reported when 1.5 s is reached (before the release), and once.
		const uint64_t t0 = hal::monotonicNs();
		const Classified c =
		    classify(v_, off, *in, {{kDown, 2500 * kMs}, {kUp, 0}}, 500 * kMs);
		ASSERT_EQ(c.presses.size(), 1u) << printPresses(c, t0);
		EXPECT_EQ(c.presses[0].first, fw::Press::kLong);
		ASSERT_EQ(c.writeNs.size(), 2u);
		const uint64_t reachedNs = c.writeNs[0] + fw::ButtonClassifier::kLongPressNs;
		EXPECT_GE(c.presses[0].second + 20 * kMs, reachedNs) << printPresses(c, t0);
		EXPECT_LE(c.presses[0].second, reachedNs + 100 * kMs) << printPresses(c, t0);
		EXPECT_LT(c.presses[0].second, c.writeNs[1]) << "reported while still held";
	}
	{
		// Bounce trains at press and release (edges ~2 ms apart), held 400 ms between: one
		// short press.
		const uint64_t t0 = hal::monotonicNs();
		std::vector<Step> s = bounceTrain(kDown, 9, 2 * kMs);
		s.back().holdNs = 400 * kMs;
		for (const Step &r : bounceTrain(kUp, 7, 2 * kMs))
			s.push_back(r);
		const Classified c = classifyAsWritten(v_, off, *in, s, 300 * kMs, "bounce trains");
		ASSERT_TRUE(c.writesOk);
		ASSERT_EQ(c.presses.size(), 1u) << printPresses(c, t0);
		EXPECT_EQ(c.presses[0].first, fw::Press::kShort) << printPresses(c, t0);
		uint64_t maxBounceGap = 0;
		for (size_t i = 1; i < c.edges.size(); ++i)
			if (s[i - 1].holdNs < fw::ButtonClassifier::kDebounceNs)
				maxBounceGap =
				    std::max(maxBounceGap, c.edges[i].tNs - c.edges[i - 1].tNs);
		std::printf(
		    "bounce trains: %zu pulls written, %zu edges seen, longest bounce %.1f ms\n",
		    s.size(), c.edges.size(), double(maxBounceGap) / 1e6);
		EXPECT_EQ(c.readAllocs, 0) << "readEdge() allocates nothing";
	}
	{
		// Glitches alone (pressed for ~5 ms, three times): no press at all.
		const uint64_t t0 = hal::monotonicNs();
		const std::vector<Step> s = {{kDown, 5 * kMs}, {kUp, 200 * kMs}, {kDown, 5 * kMs},
					     {kUp, 200 * kMs}, {kDown, 5 * kMs}, {kUp, 0}};
		const Classified c = classifyAsWritten(v_, off, *in, s, 300 * kMs, "glitches");
		EXPECT_TRUE(c.presses.empty()) << printPresses(c, t0);
	}
	{
		// Long press with bounces at both ends, then a short press: long, then short; the
		// release after the long press is not a short press.
		const uint64_t t0 = hal::monotonicNs();
		std::vector<Step> s = bounceTrain(kDown, 5, 2 * kMs);
		s.back().holdNs = 2000 * kMs;
		for (const Step &r : bounceTrain(kUp, 5, 2 * kMs))
			s.push_back(r);
		s.back().holdNs = 500 * kMs;
		s.push_back({kDown, 300 * kMs});
		s.push_back({kUp, 0});
		const Classified c =
		    classifyAsWritten(v_, off, *in, s, 300 * kMs, "long then short");
		ASSERT_EQ(c.presses.size(), 2u) << printPresses(c, t0);
		EXPECT_EQ(c.presses[0].first, fw::Press::kLong) << printPresses(c, t0);
		EXPECT_EQ(c.presses[1].first, fw::Press::kShort) << printPresses(c, t0);
	}
}
