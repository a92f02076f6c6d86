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
// The classification kernel for this CPU (x86-64: AVX2, else SSE4.1, by its CPU features;
// ARM: NEON when built for a NEON board; else portable), chosen once. The environment
// variable MOCAPI_SIMD=portable|sse41|avx2|neon picks another one the CPU has (for
// benchmarks and instruction counts). Every level gives the same bits.
[[nodiscard]] dsp::SimdLevel simdLevelForThisCpu();
[[nodiscard]] const char *simdLevelName(dsp::SimdLevel level);
[[nodiscard]] dsp::TrackerConfig makeTrackerConfig(const TakeConfig &c);

// round(x * 2^16), saturated to int32.
[[nodiscard]] int32_t toQ16(double x);

} // namespace mocapi::fw
