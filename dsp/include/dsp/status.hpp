#pragma once
// The one status every dsp stage returns from init() and from its per-frame call.
//
// Errors and warnings are separate sets:
//   errors    the call did nothing useful: an init() left the object unusable, a per-frame
//             call produced an empty result. A caller must not use what it returned.
//   warnings  the call ran and its result is usable but partial or degraded (a capacity
//             was reached, a model was not ready); the bits say how.
// ok() is "no error"; clean() is "no error and no warning". Statuses of several calls
// (one per class, one per camera) combine with |.
#include <cstdint>

namespace mocapi::dsp {

enum StatusError : uint16_t {
	kErrConfig = 1u << 0,      // a configuration value outside its documented range
	kErrMemory = 1u << 1,      // caller memory null, misaligned or shorter than its formula
	kErrInput = 1u << 2,       // input not matching the configuration (size, format, a null
				   // plane), a stage not initialised, or nothing to work on
	kErrClassCount = 1u << 3,  // class table: count outside 0..capacity, or boxes missing
	kErrHue = 1u << 4,         // class table: a hue bound outside 0..360
	kErrSaturation = 1u << 5,  // class table: a saturation bound outside 0..100, or lo > hi
	kErrValue = 1u << 6,       // class table: a value bound outside 0..100, or lo > hi
	kErrFull = 1u << 7,        // a bounded accumulation (background frames) is full
};

enum StatusWarning : uint16_t {
	kWarnRunOverflow = 1u << 0,    // labelling stopped at the run capacity: blobs partial
	kWarnLabelOverflow = 1u << 1,  // labels ran out: runs dropped, blobs partial
	kWarnNoBackground = 1u << 2,   // background drop requested but the model is not learned:
				       // the frame was classified without it
	kWarnViewIgnored = 1u << 3,    // tracker: a view whose detection had an error was ignored
};

struct [[nodiscard]] Status {
	uint16_t errors = 0;    // StatusError bits
	uint16_t warnings = 0;  // StatusWarning bits

	[[nodiscard]] static constexpr Status error(uint16_t bits) { return Status{bits, 0}; }
	[[nodiscard]] static constexpr Status warning(uint16_t bits) { return Status{0, bits}; }

	[[nodiscard]] constexpr bool ok() const { return errors == 0; }
	[[nodiscard]] constexpr bool clean() const { return errors == 0 && warnings == 0; }
	constexpr Status &operator|=(Status o)
	{
		errors = static_cast<uint16_t>(errors | o.errors);
		warnings = static_cast<uint16_t>(warnings | o.warnings);
		return *this;
	}
	[[nodiscard]] friend constexpr Status operator|(Status a, Status b) { return a |= b; }
	[[nodiscard]] friend constexpr bool operator==(Status a, Status b) = default;
};

inline constexpr Status kStatusOk{};

} // namespace mocapi::dsp
