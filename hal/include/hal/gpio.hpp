#pragma once
// GPIO lines for the status LED and the push button, found by the names a board file gives
// (boards/*/board.conf: [gpio.ROLE] chip, line, active, bias), never by number.
//
// The implementation uses libgpiod (1.6 on Debian 12 and Raspberry Pi OS bookworm, or 2.x,
// chosen at configure time by pkg-config version). "Active" is the logical level: an
// active-low LED is lit by set(true); an active-low button reads true while pressed.
//
// A chip is matched on its name ("gpiochip3") or its label ("pinctrl-bcm2711"); the chip
// kFakeGpioChip ("fake", boards/host-sim) gives in-process lines: an output that keeps its
// level and an input that is never pressed and has no events. Without libgpiod at build time
// (gpioBackend() says so) every other chip fails to open with "built without libgpiod".
#include <cstdint>
#include <memory>
#include <string>

namespace mocapi::hal {

inline constexpr const char *kFakeGpioChip = "fake";

struct GpioLineSpec {
	std::string chip;	   // chip name or label (e.g. "pinctrl-bcm2711", "gpio-sim.0-node0")
	std::string line;	   // line name (e.g. "GPIO17")
	bool activeLow = false;
	enum class Bias : uint8_t { kAsIs, kPullUp, kPullDown, kDisabled } bias = Bias::kAsIs;
	std::string consumer = "mocapi";
};

class GpioOutput {
public:
	virtual ~GpioOutput() = default;
	[[nodiscard]] virtual bool set(bool active, std::string *err) = 0;
};

struct GpioEdge {
	bool active = false; // the logical level after the edge
	uint64_t tNs = 0;    // CLOCK_MONOTONIC of the edge (the kernel's event timestamp)
};

class GpioInput {
public:
	virtual ~GpioInput() = default;
	// Readable when edge events wait; -1 for the fake chip (poll() skips a negative fd).
	[[nodiscard]] virtual int pollFd() const = 0;
	// Reads one waiting edge without blocking; false when none waits (or on error, *err set).
	[[nodiscard]] virtual bool readEdge(GpioEdge *edge, std::string *err) = 0;
	[[nodiscard]] virtual bool value(bool *active, std::string *err) = 0;
};

// Which GPIO implementation this build has: "libgpiod 1.x", "libgpiod 2.x" or "none (...)".
[[nodiscard]] const char *gpioBackend();

// Requests the line as an output, initially inactive. Null with *err naming chip and line
// when either is not found or the line is busy.
[[nodiscard]] std::unique_ptr<GpioOutput> openGpioOutput(const GpioLineSpec &spec, std::string *err);
// Requests the line as an input with edge events on both edges.
[[nodiscard]] std::unique_ptr<GpioInput> openGpioInput(const GpioLineSpec &spec, std::string *err);

} // namespace mocapi::hal
