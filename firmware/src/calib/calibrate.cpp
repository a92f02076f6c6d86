#include "calib/calibrate.hpp"

#include <filesystem>

#include "calib/calib_file.hpp"
#include "calib/sanity.hpp"
#include "take/take.hpp"

namespace mocapi::fw {

bool takeImageSize(const CalibrateOptions &opt, int *width, int *height, std::string *err)
{
	namespace fs = std::filesystem;
	int w = 0, h = 0;
	const char *views[2] = {"left.y4m", "right.y4m"};
	std::string from;
	for (const char *v : views) {
		const std::string path = (fs::path(opt.takeDir) / v).string();
		std::error_code ec;
		if (!fs::exists(path, ec))
			continue;
		int vw = 0, vh = 0;
		if (!readY4mSize(path, &vw, &vh, err))
			return false;
		if (w == 0) {
			w = vw;
			h = vh;
			from = path;
		} else if (vw != w || vh != h) {
			*err = path + ": size " + std::to_string(vw) + "x" + std::to_string(vh) + " differs from " +
			       from + " (" + std::to_string(w) + "x" + std::to_string(h) + ")";
			return false;
		}
	}
	if (w == 0) {
		if (opt.width <= 0 || opt.height <= 0) {
			*err = "image size unknown: no " + (fs::path(opt.takeDir) / "left.y4m").string() +
			       "; pass --size WxH";
			return false;
		}
		*width = opt.width;
		*height = opt.height;
		return true;
	}
	if (opt.width > 0 && (opt.width != w || opt.height != h)) {
		*err = "--size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
		       " disagrees with " + from + " (" + std::to_string(w) + "x" + std::to_string(h) + ")";
		return false;
	}
	*width = w;
	*height = h;
	return true;
}

std::string calibrationOutputPath(const CalibrateOptions &opt)
{
	namespace fs = std::filesystem;
	return opt.output.empty() ? (fs::path(opt.takeDir) / "calib.txt").string() : opt.output;
}

bool declareCalibrationOutput(const CalibrateOptions &opt, RunOutputs *outs, std::string *tmpPath,
			      std::string *err)
{
	TakeInputs in;
	in.dir = opt.takeDir;
	// calib.txt is what calibrate writes (and what --refine starts from and rewrites).
	for (const std::string &f : in.files())
		if (f != in.calibPath())
			outs->protect(f);
	return outs->add(calibrationOutputPath(opt), tmpPath, err, opt.output.empty() ? "" : "-o");
}

bool calibrateTake(const CalibrateOptions &opt, Calibration *cal, std::vector<CalibPoint> *points,
		   std::string *log, std::string *err)
{
	namespace fs = std::filesystem;
	RunOutputs outs;
	std::string tmp;
	if (!declareCalibrationOutput(opt, &outs, &tmp, err))
		return false;
	int w = 0, h = 0;
	if (!takeImageSize(opt, &w, &h, err))
		return false;
	const std::string csv = (fs::path(opt.takeDir) / "calib_points.csv").string();
	if (!loadCalibPoints(csv, points, err))
		return false;
	if (const std::string warn = unitsWarning(*points, csv); !warn.empty())
		*log += "warning: " + warn + "\n";
	FitOptions fo;
	fo.tryDistortion = opt.distortion;
	StereoFitReport rep;
	std::string e;
	if (!calibrateStereo(*points, w, h, fo, cal, &rep, &e)) {
		*err = csv + ": " + e;
		return false;
	}
	*log += "image size " + std::to_string(w) + "x" + std::to_string(h) + "\n";
	*log += formatReport(*points, *cal, rep);
	if (const std::string warn = swappedCamerasWarning(*cal, csv); !warn.empty())
		*log += "warning: " + warn + "\n";
	const std::string outPath = calibrationOutputPath(opt);
	if (!writeText(tmp, formatCalibration(*cal), err) || !outs.commit(err))
		return false;
	*log += "wrote " + outPath + "\n";
	return true;
}

} // namespace mocapi::fw
