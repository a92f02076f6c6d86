#pragma once
// The preview PNG of `mocapi colours` (libpng; built only where libpng is, MOCAPI_HAVE_PNG).
#include <cstdint>
#include <string>
#include <vector>

namespace mocapi::fw::colours {

// Writes 8-bit RGB rows (width * 3 bytes each) as a PNG. False with *err set.
[[nodiscard]] bool writeRgbPng(const std::string &path, const std::vector<uint8_t> &rgb, int width,
			       int height, std::string *err);

} // namespace mocapi::fw::colours
