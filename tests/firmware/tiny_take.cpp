#include "tiny_take.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "calib/calib_file.hpp"
#include "support/files.hpp"

namespace mocapi::test {

namespace {

constexpr double kFocal = 400;
constexpr double kDepth = 2000; // camera plane at z = -2000
constexpr double kCamX[2] = {-250, 250};

struct Disc {
	double x, y, z, r;
	uint8_t Y, U, V;
};

// Marker positions (mm) of frame k, dsp::Marker order, radii 20/20/35 mm.
void markers(int k, Disc out[6])
{
	// light blue, pink, yellow in BT.601 limited range
	const uint8_t col[3][3] = {{151, 177, 78}, {138, 146, 199}, {200, 35, 154}};
	const double base[3][3] = {{200, 300, 0}, {260, 20, 40}, {280, -250, 100}};
	const double radius[3] = {20, 20, 35};
	for (int side = 0; side < 2; ++side)
		for (int c = 0; c < 3; ++c) {
			const double sx = side == 0 ? 1 : -1; // left arm on +x
			Disc &d = out[side * 3 + c];
			d.x = sx * (base[c][0] + (c == 2 ? 4.0 * k : c == 1 ? 1.5 * k : 0));
			d.y = base[c][1] + (c == 2 ? 3.0 * k : 0);
			d.z = base[c][2];
			d.r = radius[c];
			d.Y = col[c][0];
			d.U = col[c][1];
			d.V = col[c][2];
		}
}

void project(int view, double x, double y, double z, double *u, double *v, int w, int h)
{
	const double D = z + kDepth;
	*u = kFocal * (x - kCamX[view]) / D + (w - 1) / 2.0;
	*v = -kFocal * y / D + (h - 1) / 2.0;
}

} // namespace

std::vector<uint8_t> tinyFramePlanes(const TinyTakeOptions &opt, int view, int k, bool background)
{
	const int w = opt.width, h = opt.height, cw = (w + 1) / 2;
	const int ch = opt.chroma420 ? (h + 1) / 2 : h;
	std::vector<uint8_t> Y(size_t(w) * h), U(size_t(cw) * ch, 128), V(size_t(cw) * ch, 128);
	for (int r = 0; r < h; ++r)
		for (int c = 0; c < w; ++c)
			Y[size_t(r) * w + c] = uint8_t(80 + (c * 7 + r * 13) % 24);
	if (!background) {
		Disc d[6];
		markers(k, d);
		for (const Disc &m : d) {
			double u, v;
			project(view, m.x, m.y, m.z, &u, &v, w, h);
			const double rp = kFocal * m.r / (m.z + kDepth);
			for (int r = 0; r < h; ++r)
				for (int c = 0; c < w; ++c) {
					if ((c - u) * (c - u) + (r - v) * (r - v) > rp * rp)
						continue;
					Y[size_t(r) * w + c] = m.Y;
					const int cr = opt.chroma420 ? r >> 1 : r;
					U[size_t(cr) * cw + (c >> 1)] = m.U;
					V[size_t(cr) * cw + (c >> 1)] = m.V;
				}
		}
	}
	std::vector<uint8_t> out(Y);
	out.insert(out.end(), U.begin(), U.end());
	out.insert(out.end(), V.begin(), V.end());
	return out;
}

void tinyMarkerPixel(const TinyTakeOptions &opt, int view, int k, int m, double *u, double *v)
{
	Disc d[6];
	markers(k, d);
	project(view, d[m].x, d[m].y, d[m].z, u, v, opt.width, opt.height);
}

std::string y4mHeader(int w, int h, const char *chroma)
{
	return "YUV4MPEG2 W" + std::to_string(w) + " H" + std::to_string(h) + " F30:1 Ip A1:1 C" +
	       chroma + "\n";
}

std::string tinyConfig()
{
	return "# tiny test take\n"
	       "[marker.shoulder]\nhue = 190..225\nsaturation = 30..100\nvalue = 30..100\n\n"
	       "[marker.elbow]\nhue = 310..345\nsaturation = 30..100\nvalue = 30..100\n\n"
	       "[marker.hand]\nhue = 40..70\nsaturation = 40..100\nvalue = 30..100\n\n"
	       "[body]\nleft = +x\nrest = 0,-1,0\n";
}

void writeTinyTake(const std::string &dir, const TinyTakeOptions &opt)
{
	std::filesystem::remove_all(dir);
	std::filesystem::create_directories(dir);
	const char *chroma = opt.chroma420 ? "420jpeg" : "422";
	const char *names[2] = {"left", "right"};
	for (int view = 0; view < 2; ++view) {
		for (int bg = 0; bg < 2; ++bg) {
			std::string s = y4mHeader(opt.width, opt.height, chroma);
			const int n = bg ? opt.bgFrames : opt.frames;
			for (int k = 0; k < n; ++k) {
				s += "FRAME\n";
				const std::vector<uint8_t> p =
				    tinyFramePlanes(opt, view, k, bg != 0);
				s.append(reinterpret_cast<const char *>(p.data()), p.size());
			}
			writeFile(dir + "/" + names[view] + (bg ? "_bg.y4m" : ".y4m"), s);
		}
		if (opt.timestamps) {
			std::string ts;
			for (int k = 0; k < opt.frames; ++k)
				ts += std::to_string(1000000 + k * 33333 + (k % 3) * 100 + view) +
				      "\n";
			writeFile(dir + "/" + names[view] + ".ts", ts);
		}
	}
	writeFile(dir + "/mocapi.conf", tinyConfig());

	fw::Calibration cal;
	for (int view = 0; view < 2; ++view) {
		fw::CalibCamera &c = cal.cam[view];
		c.name = names[view];
		c.width = opt.width;
		c.height = opt.height;
		const double cx = (opt.width - 1) / 2.0, cy = (opt.height - 1) / 2.0;
		// u = (f (X - xc) + cx D) / D, v = (-f Y + cy D) / D, D = Z + 2000, scaled by
		// 1/2000.
		c.dlt = {kFocal / kDepth,
			 0,
			 cx / kDepth,
			 cx - kFocal * kCamX[view] / kDepth,
			 0,
			 -kFocal / kDepth,
			 cy / kDepth,
			 cy,
			 0,
			 0,
			 1 / kDepth};
		c.cx = cx;
		c.cy = cy;
		c.scale = kFocal;
	}
	std::string err;
	if (!fw::saveCalibration(dir + "/calib.txt", cal, &err))
		throw std::runtime_error(err);
	writeFile(dir + "/calib_points.csv", "");
}

} // namespace mocapi::test
