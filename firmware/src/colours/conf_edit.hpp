#pragma once
// Writing marker boxes into mocapi.conf text in place: only the values of `hue`,
// `saturation` and `value` in [marker.shoulder], [marker.elbow] and [marker.hand] change;
// every other byte (comments, blank lines, other keys and sections, spacing, line endings)
// stays as the user wrote it.
#include <string>

#include "colours/colours.hpp"
#include "dsp/classify.hpp"

namespace mocapi::fw::colours {

// *out = text with the three classes' boxes replaced. The result is parsed again
// (take/config.hpp) and must give exactly these boxes. False with *err set when a section
// or key is missing or the result does not parse; *out is then untouched.
[[nodiscard]] bool setMarkerBoxes(const std::string &text, const std::string &fileName,
				  const dsp::ColourBoxDeg boxes[kClasses], std::string *out,
				  std::string *err);

} // namespace mocapi::fw::colours
