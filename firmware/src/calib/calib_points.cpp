#include "calib/calib_points.hpp"

#include "io/ini.hpp"
#include "io/input_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace mocapi::fw {

namespace {

std::vector<std::string> splitCommas(const std::string &s)
{
	std::vector<std::string> out;
	std::string cur;
	for (char ch : s) {
		if (ch == ',') {
			out.push_back(trim(cur));
			cur.clear();
		} else {
			cur += ch;
		}
	}
	out.push_back(trim(cur));
	return out;
}

bool parseDouble(const std::string &s, double *out)
{
	if (s.empty())
		return false;
	errno = 0;
	char *end = nullptr;
	const double v = std::strtod(s.c_str(), &end);
	if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v))
		return false;
	*out = v;
	return true;
}

bool parseInt(const std::string &s, int *out)
{
	if (s.empty())
		return false;
	errno = 0;
	char *end = nullptr;
	const long v = std::strtol(s.c_str(), &end, 10);
	if (errno != 0 || end != s.c_str() + s.size() || v <= 0 || v > 100000)
		return false;
	*out = static_cast<int>(v);
	return true;
}

} // namespace

bool loadCalibPoints(const std::string &path, std::vector<CalibPoint> *points, std::string *err)
{
	static const char *kColumns[7] = {"x", "y", "z", "left_u", "left_v", "right_u", "right_v"};
	std::string text;
	if (!readTextFile(path, &text, err))
		return false;
	std::istringstream in(text);
	points->clear();
	std::string raw;
	int lineNo = 0;
	bool header = false;
	while (std::getline(in, raw)) {
		++lineNo;
		const std::string line = trim(raw);
		if (line.empty() || line[0] == '#')
			continue;
		const auto fields = splitCommas(line);
		const std::string where = path + ":" + std::to_string(lineNo) + ": ";
		if (!header) {
			bool ok = fields.size() == 7;
			for (size_t i = 0; ok && i < 7; ++i)
				ok = fields[i] == kColumns[i];
			if (!ok) {
				*err = where + "expected header 'x,y,z,left_u,left_v,right_u,right_v', got '" +
				       line + "'";
				return false;
			}
			header = true;
			continue;
		}
		if (fields.size() != 7) {
			*err = where + "expected 7 comma-separated values, got " +
			       std::to_string(fields.size());
			return false;
		}
		double v[7];
		for (int i = 0; i < 7; ++i) {
			if (!parseDouble(fields[i], &v[i])) {
				*err = where + "column '" + kColumns[i] + "': not a finite number: '" +
				       fields[i] + "'";
				return false;
			}
		}
		// A world coordinate beyond 100 m or a pixel beyond 100000 is a unit or typing error.
		for (int i = 0; i < 3; ++i) {
			if (std::fabs(v[i]) > 1e5) {
				*err = where + "column '" + kColumns[i] +
				       "': world coordinate beyond 100 m (values are in mm)";
				return false;
			}
		}
		for (int i = 3; i < 7; ++i) {
			if (std::fabs(v[i]) > 1e5) {
				*err = where + "column '" + kColumns[i] + "': absurd pixel coordinate";
				return false;
			}
		}
		CalibPoint p;
		p.X[0] = v[0];
		p.X[1] = v[1];
		p.X[2] = v[2];
		p.obs[0] = {v[3], v[4]};
		p.obs[1] = {v[5], v[6]};
		p.line = lineNo;
		points->push_back(p);
	}
	if (!header) {
		*err = path + ": empty file (no header line)";
		return false;
	}
	return true;
}

bool readY4mSize(const std::string &path, int *width, int *height, std::string *err)
{
	std::FILE *f = openInput(path, err);
	if (!f)
		return false;
	std::string line;
	int ch = 0;
	while (line.size() < 256 && (ch = std::fgetc(f)) != EOF && ch != '\n')
		line += char(ch);
	std::fclose(f);
	std::istringstream ss(line);
	std::string tok;
	ss >> tok;
	if (tok != "YUV4MPEG2") {
		*err = path + ":1: not a YUV4MPEG2 file (missing 'YUV4MPEG2' signature)";
		return false;
	}
	int w = 0, h = 0;
	while (ss >> tok) {
		if (tok[0] == 'W' && !parseInt(tok.substr(1), &w)) {
			*err = path + ":1: bad width '" + tok + "'";
			return false;
		}
		if (tok[0] == 'H' && !parseInt(tok.substr(1), &h)) {
			*err = path + ":1: bad height '" + tok + "'";
			return false;
		}
	}
	if (w == 0 || h == 0) {
		*err = path + ":1: header lacks W or H";
		return false;
	}
	*width = w;
	*height = h;
	return true;
}

} // namespace mocapi::fw
