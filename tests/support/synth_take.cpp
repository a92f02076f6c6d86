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

synth::SynthOptions smallReachTake(const std::string &outDir, int frames)
{
	synth::SynthOptions so;
	so.outDir = outDir;
	so.frames = frames;
	so.width = 320;
	so.height = 240;
	so.motion = "reach";
	so.calibPoints = 24;
	so.quiet = true;
	return so;
}

} // namespace mocapi::test
