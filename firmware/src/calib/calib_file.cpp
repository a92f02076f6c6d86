#include "calib/calib_file.hpp"

#include "io/input_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace mocapi::fw {

namespace {

bool toDouble(const std::string &s, double *out)
{
	errno = 0;
	char *end = nullptr;
	const double v = std::strtod(s.c_str(), &end);
	if (s.empty() || errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v))
		return false;
	*out = v;
	return true;
}

bool toInt(const std::string &s, int *out)
{
	errno = 0;
	char *end = nullptr;
	const long v = std::strtol(s.c_str(), &end, 10);
	if (s.empty() || errno != 0 || end != s.c_str() + s.size() || v < -1000000 || v > 1000000)
		return false;
	*out = static_cast<int>(v);
	return true;
}

enum Field { kSize, kDlt, kDistortion, kRms, kLoo, kPoints, kNumFields };
const char *kFieldName[kNumFields] = {"size", "dlt", "distortion", "rms_px", "loo_rms_px", "points"};
const int kFieldArgs[kNumFields] = {2, 11, 5, 1, 1, 1};

} // namespace

std::string formatCalibration(const Calibration &cal)
{
	std::string s = "mocapi-calib " + std::to_string(kCalibFileVersion) + "\n";
	s += "# DLT world mm -> undistorted pixel; distortion: d = c + (p - c)(1 + k1 r^2 + k2 r^4), "
	     "r = |p - c| / s\n";
	char buf[512];
	for (const auto &c : cal.cam) {
		s += "camera " + c.name + "\n";
		s += "size " + std::to_string(c.width) + " " + std::to_string(c.height) + "\n";
		s += "dlt";
		for (double v : c.dlt) {
			std::snprintf(buf, sizeof(buf), " %.17g", v);
			s += buf;
		}
		std::snprintf(buf, sizeof(buf), "\ndistortion %.17g %.17g %.17g %.17g %.17g\n", c.cx, c.cy,
			      c.scale, c.k1, c.k2);
		s += buf;
		std::snprintf(buf, sizeof(buf), "rms_px %.17g\nloo_rms_px %.17g\n", c.rmsPx, c.looRmsPx);
		s += buf;
		s += "points " + std::to_string(c.points) + "\n";
	}
	return s;
}

bool parseCalibration(const std::string &text, const std::string &name, Calibration *cal,
		      std::string *err)
{
	std::istringstream in(text);
	std::string raw;
	int lineNo = 0;
	bool versionSeen = false;
	int current = -1;          // camera block being read
	bool seen[2][kNumFields] = {};
	bool camSeen[2] = {};
	int camLine[2] = {};
	Calibration out;
	auto fail = [&](int line, const std::string &msg) {
		*err = name + ":" + std::to_string(line) + ": " + msg;
		return false;
	};
	auto checkBlock = [&](int cam, int line) {
		for (int f = 0; f < kNumFields; ++f)
			if (!seen[cam][f])
				return fail(line, std::string("camera ") + out.cam[cam].name + " (line " +
							  std::to_string(camLine[cam]) + ") lacks '" + kFieldName[f] +
							  "'");
		const CalibCamera &c = out.cam[cam];
		if (std::fabs(c.cx - (c.width - 1) / 2.0) > c.width || std::fabs(c.cy - (c.height - 1) / 2.0) > c.height)
			return fail(camLine[cam], "camera " + c.name + ": distortion centre far outside the image");
		double C[3];
		if (!cameraCentre(c, C))
			return fail(camLine[cam], "camera " + c.name + ": singular DLT (no camera centre)");
		return true;
	};
	while (std::getline(in, raw)) {
		++lineNo;
		std::istringstream ls(raw);
		std::vector<std::string> tok;
		std::string t;
		while (ls >> t)
			tok.push_back(t);
		if (tok.empty() || tok[0][0] == '#')
			continue;
		if (!versionSeen) {
			if (tok[0] != "mocapi-calib")
				return fail(lineNo, "not a mocapi calibration file (expected 'mocapi-calib " +
							    std::to_string(kCalibFileVersion) + "')");
			int v = 0;
			if (tok.size() != 2 || !toInt(tok[1], &v))
				return fail(lineNo, "bad version line");
			if (v != kCalibFileVersion)
				return fail(lineNo, "unsupported calibration version " + tok[1] + " (this build reads " +
							    std::to_string(kCalibFileVersion) + ")");
			versionSeen = true;
			continue;
		}
		if (tok[0] == "camera") {
			if (tok.size() != 2 || (tok[1] != "left" && tok[1] != "right"))
				return fail(lineNo, "expected 'camera left' or 'camera right'");
			const int cam = tok[1] == "left" ? 0 : 1;
			if (camSeen[cam])
				return fail(lineNo, "camera " + tok[1] + " appears twice");
			if (current >= 0 && !checkBlock(current, lineNo))
				return false;
			current = cam;
			camSeen[cam] = true;
			camLine[cam] = lineNo;
			out.cam[cam].name = tok[1];
			continue;
		}
		int f = 0;
		while (f < kNumFields && tok[0] != kFieldName[f])
			++f;
		if (f == kNumFields)
			return fail(lineNo, "unknown keyword '" + tok[0] + "'");
		if (current < 0)
			return fail(lineNo, "'" + tok[0] + "' before any 'camera' line");
		if (seen[current][f])
			return fail(lineNo, "'" + tok[0] + "' repeated in camera " + out.cam[current].name);
		if (static_cast<int>(tok.size()) != kFieldArgs[f] + 1)
			return fail(lineNo, "'" + tok[0] + "' needs " + std::to_string(kFieldArgs[f]) +
						    " values, got " + std::to_string(tok.size() - 1));
		seen[current][f] = true;
		CalibCamera &c = out.cam[current];
		if (f == kSize || f == kPoints) {
			int v[2] = {};
			for (int i = 0; i < kFieldArgs[f]; ++i)
				if (!toInt(tok[1 + i], &v[i]))
					return fail(lineNo, "'" + tok[0] + "': not an integer: '" + tok[1 + i] + "'");
			if (f == kSize) {
				if (v[0] < 16 || v[0] > 16384 || v[1] < 16 || v[1] > 16384)
					return fail(lineNo, "absurd image size " + tok[1] + " x " + tok[2]);
				c.width = v[0];
				c.height = v[1];
			} else {
				if (v[0] < 0)
					return fail(lineNo, "negative point count");
				c.points = v[0];
			}
			continue;
		}
		double v[11] = {};
		for (int i = 0; i < kFieldArgs[f]; ++i)
			if (!toDouble(tok[1 + i], &v[i]))
				return fail(lineNo, "'" + tok[0] + "': not a finite number: '" + tok[1 + i] + "'");
		switch (f) {
		case kDlt:
			for (int i = 0; i < 11; ++i)
				c.dlt[i] = v[i];
			break;
		case kDistortion:
			if (!(v[2] > 0))
				return fail(lineNo, "distortion scale s must be positive");
			if (std::fabs(v[3]) > 1 || std::fabs(v[4]) > 1)
				return fail(lineNo, "absurd distortion coefficients (|k1|, |k2| must be <= 1)");
			c.cx = v[0];
			c.cy = v[1];
			c.scale = v[2];
			c.k1 = v[3];
			c.k2 = v[4];
			break;
		case kRms:
		case kLoo:
			if (v[0] < 0 || v[0] > 1000)
				return fail(lineNo, "absurd residual '" + tok[1] + "' px");
			(f == kRms ? c.rmsPx : c.looRmsPx) = v[0];
			break;
		default:
			break;
		}
	}
	if (!versionSeen)
		return fail(lineNo, "empty calibration file");
	if (current >= 0 && !checkBlock(current, lineNo))
		return false;
	for (int cam = 0; cam < 2; ++cam)
		if (!camSeen[cam])
			return fail(lineNo, std::string("missing 'camera ") + (cam == 0 ? "left" : "right") + "' block");
	*cal = out;
	return true;
}

bool loadCalibration(const std::string &path, Calibration *cal, std::string *err)
{
	std::string text;
	if (!readTextFile(path, &text, err))
		return false;
	return parseCalibration(text, path, cal, err);
}

bool saveCalibration(const std::string &path, const Calibration &cal, std::string *err)
{
	const std::string tmp = path + ".tmp";
	{
		std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
		if (!out) {
			*err = tmp + ": cannot create";
			return false;
		}
		out << formatCalibration(cal);
		out.flush();
		if (!out) {
			*err = tmp + ": write failed";
			std::remove(tmp.c_str());
			return false;
		}
	}
	if (std::rename(tmp.c_str(), path.c_str()) != 0) {
		*err = path + ": cannot rename " + tmp + " over it";
		std::remove(tmp.c_str());
		return false;
	}
	return true;
}

} // namespace mocapi::fw
