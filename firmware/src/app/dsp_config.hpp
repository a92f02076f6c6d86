#pragma once
// mocapi.conf (human units, take/config.hpp) -> the dsp configurations, done once at
// start-up. The only place where the take's real-number settings become fixed point.
#include <string>

#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "dsp/tracker.hpp"
#include "take/config.hpp"

namespace mocapi::fw {

// Colour classes in dsp::MarkerColour order (shoulder, elbow, hand); hue, saturation and
// value are rounded to whole degrees / percent (the class table's resolution). *table receives the
// converted class table and must outlive *out until Detector::init has copied it.
[[nodiscard]] bool makeDetectConfig(const TakeConfig &c, int width, int height,
				    dsp::PixelFormat format, dsp::ClassTableQ *table,
				    dsp::DetectConfig *out, std::string *err);
[[nodiscard]] dsp::TrackerConfig makeTrackerConfig(const TakeConfig &c);

// round(x * 2^16), saturated to int32.
[[nodiscard]] int32_t toQ16(double x);

} // namespace mocapi::fw
