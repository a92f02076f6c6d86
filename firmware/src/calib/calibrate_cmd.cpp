#include "calib/calibrate_cmd.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/observations.hpp"
#include "calib/calib_file.hpp"
#include "calib/calibrate.hpp"
#include "calib/refine.hpp"
#include "io/input_file.hpp"
#include "take/y4m.hpp"

namespace mocapi::fw {

namespace {

int refineTake(const CalibrateOptions &opt)
{
	namespace fs = std::filesystem;
	const std::string outPath = calibrationOutputPath(opt);
	std::string err, log;
	RunOutputs outs;
	std::string tmp;
	if (!declareCalibrationOutput(opt, &outs, &tmp, &err)) {
		std::cerr << "mocapi calibrate: " << printable(err) << "\n";
		return 1;
	}
	outs.discard(); // checked up front; declared again below once there is something to write
	Calibration cal;
	std::vector<CalibPoint> pts;
	std::error_code ec;
	if (fs::exists(outPath, ec)) {
		if (!loadCalibration(outPath, &cal, &err)) {
			std::cerr << "mocapi calibrate: " << printable(err) << "\n";
			return 1;
		}
		if (!loadCalibPoints((fs::path(opt.takeDir) / "calib_points.csv").string(), &pts, &err)) {
			std::cerr << "mocapi calibrate: " << printable(err) << "\n";
			return 1;
		}
		std::cout << "refining " << outPath << "\n";
	} else {
		if (!calibrateTake(opt, &cal, &pts, &log, &err)) {
			std::cerr << "mocapi calibrate: " << printable(err) << "\n";
			return 1;
		}
		std::cout << log << "refining the fresh calibration\n";
	}
	std::vector<MarkerObservationFrame> frames;
	if (!collectObservations(opt.takeDir, cal, &frames, &err)) {
		std::cerr << "mocapi calibrate: collecting marker observations: " << printable(err) << "\n";
		return 1;
	}
	Calibration refined;
	RefineReport rep;
	RefineOptions ro;
	ro.refineDistortion = opt.distortion;
	const bool ok = refineCalibration(cal, pts, frames, &refined, &rep, ro);
	if (!ok) {
		std::cerr << "mocapi calibrate --refine: " << rep.reason << "\n";
		return 1;
	}
	std::cout << formatRefineReport(rep);
	if (rep.accepted) {
		if (!declareCalibrationOutput(opt, &outs, &tmp, &err) ||
		    !writeText(tmp, formatCalibration(refined), &err) || !outs.commit(&err)) {
			std::cerr << "mocapi calibrate: " << printable(err) << "\n";
			return 1;
		}
		std::cout << "wrote " << outPath << "\n";
	} else {
		std::cout << outPath << " left unchanged\n";
	}
	return 0;
}

} // namespace

CLI::App *addCalibrateCommand(CLI::App *app, CalibrateArgs *args)
{
	CLI::App *cmd = app->add_subcommand("calibrate", "fit TAKE/calib.txt from TAKE/calib_points.csv");
	cmd->add_option("TAKE", args->opt.takeDir, "take directory (calib_points.csv, left.y4m, ...)")->required();
	cmd->add_option("--size", args->size, "image size WxH when TAKE/left.y4m is absent");
	cmd->add_flag("--no-distortion", args->noDistortion, "fit the DLT only (k1 = k2 = 0)");
	cmd->add_flag("--refine", args->refine,
		      "refine TAKE/calib.txt from the actor's markers over the take (constant bone lengths)");
	cmd->add_option("-o,--output", args->opt.output, "calibration file to write (default TAKE/calib.txt)");
	return cmd;
}

int runCalibrate(const CalibrateArgs &args)
{
	CalibrateOptions opt = args.opt;
	const std::string &size = args.size;
	if (!size.empty()) {
		if (!parseSize(size, &opt.width, &opt.height)) {  // take/y4m.hpp, as replay's --size
			std::cerr << "mocapi calibrate: --size: '" << printable(size)
				  << "' is not WxH (e.g. 640x480)\n";
			return 2;
		}
	}
	opt.distortion = !args.noDistortion;
	if (std::string err; !checkTakeDir(opt.takeDir, &err)) {
		std::cerr << "mocapi calibrate: " << printable(err) << "\n";
		return 1;
	}
	if (args.refine)
		return refineTake(opt);
	Calibration cal;
	std::vector<CalibPoint> pts;
	std::string log, err;
	if (!calibrateTake(opt, &cal, &pts, &log, &err)) {
		std::cerr << "mocapi calibrate: " << printable(err) << "\n";
		return 1;
	}
	std::cout << log;
	return 0;
}

} // namespace mocapi::fw
