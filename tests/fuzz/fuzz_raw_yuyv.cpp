// Raw v4l2-ctl YUYV dumps: the first two bytes choose the size, the rest is the file.
#include "fuzz_file.hpp"
#include "take/y4m.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	if (size < 2)
		return 0;
	const int w = 2 * (1 + data[0] % 32), h = 1 + data[1] % 32;
	std::string err;
	fw::RawYuyvReader r;
	if (r.open(fuzz::writeScratch(data + 2, size - 2), w, h, 30, 1, &err)) {
		dsp::ImageView v;
		for (int k = 0; k < 64 && r.next(&v, &err) == fw::FrameReader::Result::kFrame; ++k) {
		}
	}
	return 0;
}
