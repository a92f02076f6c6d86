#include "camera.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace mocapi::synth {

SynthCamera SynthCamera::lookAt(const std::string &name, int w, int h, double focal, V3 centre,
				V3 target, double k1, double k2)
{
	CameraSpec spec;
	spec.focal = focal;
	spec.k1 = k1;
	spec.k2 = k2;
	return make(name, w, h, spec, centre, target);
}

SynthCamera SynthCamera::make(const std::string &name, int w, int h, const CameraSpec &spec, V3 centre,
			      V3 target)
{
	SynthCamera c;
	c.name = name;
	c.width = w;
	c.height = h;
	const double focal = spec.focal, k1 = spec.k1, k2 = spec.k2;
	c.focal = focal;
	c.cx = (w - 1) / 2.0;
	c.cy = (h - 1) / 2.0;
	if (spec.principalDx != 0 || spec.principalDy != 0) {
		c.cx += spec.principalDx;
		c.cy += spec.principalDy;
	}
	c.k1 = k1;
	c.k2 = k2;
	c.centre = centre;
	V3 fwd = normalize(target - centre);
	if (spec.panDeg != 0)
		fwd = axisRotation(1, spec.panDeg) * fwd;
	V3 right = normalize(cross(fwd, V3{0, 1, 0}));
	V3 down = cross(fwd, right);
	if (spec.rollDeg != 0) {
		const double a = spec.rollDeg * M_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
		const V3 r2 = right * ca + down * sa, d2 = down * ca - right * sa;
		right = r2;
		down = d2;
	}
	const V3 rows[3] = {right, down, fwd};
	for (int i = 0; i < 3; ++i) {
		c.rot.m[i][0] = rows[i].x;
		c.rot.m[i][1] = rows[i].y;
		c.rot.m[i][2] = rows[i].z;
	}
	// P = K [R | -R C]; DLT = P / P[2][3].
	const double K[3][3] = {{focal, 0, c.cx}, {0, focal, c.cy}, {0, 0, 1}};
	const V3 t = -(c.rot * centre);
	double P[3][4];
	for (int i = 0; i < 3; ++i) {
		for (int j = 0; j < 3; ++j)
			P[i][j] = K[i][0] * c.rot.m[0][j] + K[i][1] * c.rot.m[1][j] + K[i][2] * c.rot.m[2][j];
		P[i][3] = K[i][0] * t.x + K[i][1] * t.y + K[i][2] * t.z;
	}
	const double s = P[2][3];
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 4; ++j)
			if (i * 4 + j < 11)
				c.calib.dlt[static_cast<size_t>(i * 4 + j)] = P[i][j] / s;
	c.calib.name = name;
	c.calib.width = w;
	c.calib.height = h;
	c.calib.cx = c.cx;
	c.calib.cy = c.cy;
	c.calib.scale = focal;
	c.calib.k1 = k1;
	c.calib.k2 = k2;
	return c;
}

V3 SynthCamera::rayDir(double u, double v) const
{
	const fw::Pixel p = fw::undistort(calib, {u, v});
	const V3 camDir{(p.u - cx) / focal, (p.v - cy) / focal, 1.0};
	return normalize(transpose(rot) * camDir);
}

bool writeTruthCalib(const std::string &path, const SynthCamera cams[2])
{
	std::FILE *f = std::fopen(path.c_str(), "w");
	if (!f)
		return false;
	std::fprintf(f, "# mocapi-synth: the true cameras of this take (see tools/synth/README.md).\n"
			"# dlt = L1..L11 (world mm -> undistorted pixel); distortion about (cx, cy) with scale s:\n"
			"# observed = c + (p - c) * (1 + k1 r^2 + k2 r^4), r = |p - c| / s.\n");
	for (int k = 0; k < 2; ++k) {
		const SynthCamera &c = cams[k];
		std::fprintf(f, "\n[camera.%s]\nwidth = %d\nheight = %d\ndlt =", c.name.c_str(), c.width, c.height);
		for (double l : c.calib.dlt)
			std::fprintf(f, " %.17g", l);
		std::fprintf(f, "\ncx = %.17g\ncy = %.17g\ns = %.17g\nk1 = %.17g\nk2 = %.17g\n", c.cx, c.cy,
			     c.calib.scale, c.k1, c.k2);
		std::fprintf(f, "focal = %.17g\ncentre = %.17g %.17g %.17g\nrotation =", c.focal, c.centre.x,
			     c.centre.y, c.centre.z);
		for (int i = 0; i < 3; ++i)
			for (int j = 0; j < 3; ++j)
				std::fprintf(f, " %.17g", c.rot.m[i][j]);
		std::fprintf(f, "\n");
	}
	return std::fclose(f) == 0;
}

bool readTruthCalib(const std::string &path, fw::Calibration *out, std::string *err)
{
	std::ifstream in(path);
	if (!in) {
		*err = "cannot open " + path;
		return false;
	}
	std::string line;
	int cam = -1;
	int seen[2] = {0, 0};
	while (std::getline(in, line)) {
		if (line.empty() || line[0] == '#')
			continue;
		if (line == "[camera.left]") {
			cam = 0;
			continue;
		}
		if (line == "[camera.right]") {
			cam = 1;
			continue;
		}
		const auto eq = line.find('=');
		if (cam < 0 || eq == std::string::npos)
			continue;
		std::string key = line.substr(0, eq);
		while (!key.empty() && key.back() == ' ')
			key.pop_back();
		std::istringstream v(line.substr(eq + 1));
		fw::CalibCamera &c = out->cam[cam];
		c.name = cam == 0 ? "left" : "right";
		if (key == "width")
			v >> c.width;
		else if (key == "height")
			v >> c.height;
		else if (key == "dlt")
			for (double &l : c.dlt)
				v >> l;
		else if (key == "cx")
			v >> c.cx;
		else if (key == "cy")
			v >> c.cy;
		else if (key == "s")
			v >> c.scale;
		else if (key == "k1")
			v >> c.k1;
		else if (key == "k2")
			v >> c.k2;
		else
			continue;
		if (v.fail()) {
			*err = "bad value in line: " + line;
			return false;
		}
		++seen[cam];
	}
	if (seen[0] < 8 || seen[1] < 8) {
		*err = "missing camera keys in " + path;
		return false;
	}
	return true;
}

} // namespace mocapi::synth
