// Detector::detect on arbitrary bytes as a 64x48 frame (YUYV or 4:2:0, chosen by the first
// byte), with the default mocapi.conf's classes.
#include <cstring>
#include <vector>

#include "app/dsp_config.hpp"
#include "dsp/detect.hpp"
#include "take/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	constexpr int kW = 64, kH = 48;
	if (size < 1)
		return 0;
	const bool yuyv = data[0] & 1;
	const dsp::PixelFormat fmt = yuyv ? dsp::PixelFormat::kYuyv : dsp::PixelFormat::kI420;
	// The class table and settings of each layout, made once: building the table is the
	// costly part and does not depend on the input.
	struct Made {
		bool ok = false;
		dsp::ClassTableQ table;
		dsp::DetectConfig dc;
	};
	static Made made[2];
	static bool tried[2] = {false, false};
	Made &m = made[yuyv ? 1 : 0];
	if (!tried[yuyv ? 1 : 0]) {
		tried[yuyv ? 1 : 0] = true;
		static fw::TakeConfig config;
		std::string err;
		m.ok = fw::makeDetectConfig(config, kW, kH, fmt, &m.table, &m.dc, &err);
	}
	if (!m.ok)
		return 0;
	dsp::DetectConfig dc = m.dc;
	dc.useBackground = false;
	std::vector<uint8_t> mem(dsp::detectorBytes(dc));
	dsp::Detector det;
	if (mem.empty() || !det.init(dc, mem.data(), mem.size()).ok())
		return 0;
	std::vector<uint8_t> frame(size_t(kW) * kH * 2, 0);
	std::memcpy(frame.data(), data + 1, std::min(frame.size(), size - 1));
	const dsp::ImageView v =
	    yuyv ? dsp::ImageView::packed(fmt, frame.data(), 2 * kW, kW, kH)
		 : dsp::ImageView::planar(fmt, frame.data(), kW, frame.data() + kW * kH, kW / 2,
					  frame.data() + kW * kH * 5 / 4, kW / 2, kW, kH);
	dsp::DetectResult out;
	(void)det.detect(v, &out);
	return 0;
}
