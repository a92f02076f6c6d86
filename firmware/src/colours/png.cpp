#include "colours/png.hpp"

#include <png.h>

namespace mocapi::fw::colours {

bool writeRgbPng(const std::string &path, const std::vector<uint8_t> &rgb, int width, int height,
		 std::string *err)
{
	if (width <= 0 || height <= 0 || rgb.size() != size_t(width) * size_t(height) * 3) {
		*err = path + ": no picture to write";
		return false;
	}
	png_image img{};
	img.version = PNG_IMAGE_VERSION;
	img.width = png_uint_32(width);
	img.height = png_uint_32(height);
	img.format = PNG_FORMAT_RGB;
	if (!png_image_write_to_file(&img, path.c_str(), 0, rgb.data(), width * 3, nullptr)) {
		*err = path + ": cannot write PNG: " + img.message;
		return false;
	}
	return true;
}

} // namespace mocapi::fw::colours
