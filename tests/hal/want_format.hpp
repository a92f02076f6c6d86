#pragma once
// The format the V4L2 tests ask a source for, against the fake kernel (test_v4l2_source.cpp)
// and against vivid (test_vivid.cpp).
#include <cstdint>

#include "hal/v4l2_source.hpp"

namespace mocapi::test {

// w x h at fps frames a second, in layout f, which is also what travels (no MJPEG).
inline hal::FrameFormat wantFormat(int32_t w, int32_t h, int32_t fps,
				   hal::PixelFormat f = hal::PixelFormat::kYuyv)
{
	hal::FrameFormat x;
	x.width = w;
	x.height = h;
	x.fpsNum = fps;
	x.fpsDen = 1;
	x.format = x.wire = f;
	return x;
}

} // namespace mocapi::test
