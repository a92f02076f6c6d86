// calib_points.csv (and the point-set checks calibrate runs on what it read).
#include "calib/calib_points.hpp"
#include "calib/dlt_fit.hpp"
#include "calib/sanity.hpp"
#include "fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	std::vector<fw::CalibPoint> pts;
	std::string err;
	if (fw::loadCalibPoints(fuzz::writeScratch(data, size, ".csv"), &pts, &err) &&
	    pts.size() <= 2000) {
		(void)fw::checkPointSet(pts, &err);
		(void)fw::unitsWarning(pts, "fuzz");
	}
	return 0;
}
