// calib.txt.
#include "calib/calib_file.hpp"
#include "calib/sanity.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	fw::Calibration cal;
	std::string err;
	if (fw::parseCalibration(std::string(reinterpret_cast<const char *>(data), size), "fuzz.txt",
				 &cal, &err))
		(void)fw::cameraOrder(cal);
	return 0;
}
