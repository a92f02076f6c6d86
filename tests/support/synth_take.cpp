#include "support/synth_take.hpp"

#include <vector>

#include "calib/calibrate.hpp"

namespace mocapi::test {

bool writeCalibratedTake(const synth::SynthOptions &options, std::string *err)
{
	if (!synth::writeTake(options, err))
		return false;
	fw::CalibrateOptions co;
	co.takeDir = options.outDir;
	fw::Calibration cal;
	std::vector<fw::CalibPoint> points;
	std::string log;
	return fw::calibrateTake(co, &cal, &points, &log, err);
}

} // namespace mocapi::test
