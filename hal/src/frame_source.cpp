#include "hal/frame_source.hpp"

namespace mocapi::hal {

const char *pixelFormatName(PixelFormat f)
{
	switch (f) {
	case PixelFormat::kYuyv:
		return "YUYV";
	case PixelFormat::kUyvy:
		return "UYVY";
	case PixelFormat::kNv12:
		return "NV12";
	case PixelFormat::kNv21:
		return "NV21";
	case PixelFormat::kI420:
		return "I420";
	case PixelFormat::kI422:
		return "I422";
	case PixelFormat::kMjpeg:
		return "MJPEG";
	case PixelFormat::kRgb24:
		return "RGB24";
	case PixelFormat::kBgr24:
		return "BGR24";
	}
	return "?";
}

} // namespace mocapi::hal
