// Compile-time checks of the integer HSV conversion (no code is generated here).
#include "dsp/hsv.hpp"

namespace mocapi::dsp {

// Primaries and greys land where the header says.
static_assert(hsvFromRgb(255, 0, 0).h == 0 && hsvFromRgb(255, 0, 0).s == 255);
static_assert(hsvFromRgb(0, 255, 0).h == 2 * kHuePerSextant);
static_assert(hsvFromRgb(0, 0, 255).h == 4 * kHuePerSextant);
static_assert(hsvFromRgb(255, 255, 0).h == kHuePerSextant);
static_assert(hsvFromRgb(255, 0, 255).h == 5 * kHuePerSextant);
static_assert(hsvFromRgb(255, 0, 1).h == kHueSteps - 1);
static_assert(hsvFromRgb(128, 128, 128).h == 0 && hsvFromRgb(128, 128, 128).s == 0 &&
	      hsvFromRgb(128, 128, 128).v == 128);
static_assert(hsvFromRgb(0, 0, 0).s == 0 && hsvFromRgb(0, 0, 0).v == 0);
// Limited-range black and white are RGB 0 and 255; full range maps 0..255 straight.
static_assert(rgbFromYuv(16, 128, 128, kYuvLimitedQ16).r == 0);
static_assert(rgbFromYuv(235, 128, 128, kYuvLimitedQ16).g == 255);
static_assert(rgbFromYuv(100, 128, 128, kYuvFullQ16).b == 100);
static_assert(hueFromDeg(360) == kHueSteps && hueFromDeg(60) == kHuePerSextant && hueFromDeg(0) == 0);

} // namespace mocapi::dsp
