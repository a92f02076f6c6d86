#include "pictures/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "dsp/pose.hpp"

namespace mocapi::fw {

namespace {

constexpr double kW = 960, kPanelH = 200, kLeft = 70, kRight = 130, kTop = 30, kGap = 40;
const char *kColours[dsp::kNumMarkers] = {"#1f77b4", "#d62728", "#bcbd22",
					  "#17becf", "#e377c2", "#8c564b"};

struct Panel {
	double y0;       // top in px
	double lo, hi;   // value range
	double t0, t1;   // time range
	double x(double t) const { return kLeft + (t - t0) / (t1 - t0) * (kW - kLeft - kRight); }
	double y(double v) const { return y0 + kPanelH - (v - lo) / (hi - lo) * kPanelH; }
};

double niceStep(double range)
{
	const double raw = range / 5;
	const double p = std::pow(10.0, std::floor(std::log10(raw)));
	for (double m : {1.0, 2.0, 5.0, 10.0})
		if (m * p >= raw)
			return m * p;
	return 10 * p;
}

void axes(std::ostringstream &o, const Panel &p, const char *label)
{
	o << "<rect x='" << kLeft << "' y='" << p.y0 << "' width='" << (kW - kLeft - kRight)
	  << "' height='" << kPanelH << "' fill='none' stroke='#444'/>\n";
	const double step = niceStep(p.hi - p.lo);
	for (double v = std::ceil(p.lo / step) * step; v <= p.hi; v += step) {
		o << "<line x1='" << kLeft << "' x2='" << (kW - kRight) << "' y1='" << p.y(v) << "' y2='"
		  << p.y(v) << "' stroke='#ddd'/>\n";
		o << "<text x='" << (kLeft - 6) << "' y='" << (p.y(v) + 4)
		  << "' text-anchor='end' font-size='11'>" << (std::abs(v) < 1e-9 ? 0.0 : v) << "</text>\n";
	}
	const double tStep = niceStep(p.t1 - p.t0);
	for (double t = std::ceil(p.t0 / tStep) * tStep; t <= p.t1 + 1e-9; t += tStep)
		o << "<text x='" << p.x(t) << "' y='" << (p.y0 + kPanelH + 13)
		  << "' text-anchor='middle' font-size='11'>" << (std::abs(t) < 1e-9 ? 0.0 : t)
		  << "</text>\n";
	o << "<text x='14' y='" << (p.y0 + kPanelH / 2) << "' font-size='13' transform='rotate(-90 14 "
	  << (p.y0 + kPanelH / 2) << ")' text-anchor='middle'>" << label << "</text>\n";
}

void polyline(std::ostringstream &o, const std::vector<std::pair<double, double>> &pts,
	      const char *colour, bool dashed)
{
	if (pts.size() < 2)
		return;
	o << "<polyline fill='none' stroke='" << colour << "' stroke-width='" << (dashed ? 1 : 1.5)
	  << "'" << (dashed ? " stroke-dasharray='4 3' opacity='0.7'" : "") << " points='";
	for (const auto &[x, y] : pts)
		o << x << ',' << y << ' ';
	o << "'/>\n";
}

} // namespace

bool writeTrajectorySvg(const std::string &path, const CsvTable &poses, const CsvTable *truth,
			const ScoreReport *score, std::string *err)
{
	const int tc = poses.column("t_us");
	if (tc < 0 || poses.rows() < 1) {
		*err = path + ": poses have no rows or no t_us column";
		return false;
	}
	const size_t n = poses.rows();
	const double t0 = poses.at(0, tc) * 1e-6;
	const double t1 = std::max(t0 + 1e-3, poses.at(n - 1, tc) * 1e-6);
	const bool withErr = truth && score && score->perFrame.size() == n;
	const int panels = 3 + (withErr ? 1 : 0);
	const double height = kTop + panels * (kPanelH + kGap) + 10;

	std::ostringstream o;
	o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << height
	  << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
	o << "<text x='" << kLeft << "' y='18' font-size='14'>marker trajectories (world mm) over time (s)"
	  << (truth ? "; dashed: truth" : "") << "</text>\n";
	const char *axisName[3] = {"x", "y", "z"};
	for (int a = 0; a < 3; ++a) {
		double lo = 1e300, hi = -1e300;
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			const int c = poses.column(std::string(dsp::kMarkerNames[m]) + "_" + axisName[a]);
			const int ok = poses.column(std::string(dsp::kMarkerNames[m]) + "_ok");
			if (c < 0 || ok < 0)
				continue;
			for (size_t f = 0; f < n; ++f)
				if (poses.at(f, ok) != 0) {
					lo = std::min(lo, poses.at(f, c));
					hi = std::max(hi, poses.at(f, c));
				}
		}
		if (lo > hi) {
			lo = -1;
			hi = 1;
		}
		const double pad = std::max(10.0, 0.05 * (hi - lo));
		Panel p{kTop + a * (kPanelH + kGap), lo - pad, hi + pad, t0, t1};
		axes(o, p, (std::string(axisName[a]) + " (mm)").c_str());
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			const std::string name = dsp::kMarkerNames[m];
			const int c = poses.column(name + "_" + axisName[a]);
			const int ok = poses.column(name + "_ok");
			if (c < 0 || ok < 0)
				continue;
			std::vector<std::pair<double, double>> run;
			for (size_t f = 0; f <= n; ++f) {
				if (f == n || poses.at(f, ok) == 0) {
					polyline(o, run, kColours[m], false);
					run.clear();
					continue;
				}
				const double v = std::clamp(poses.at(f, c), p.lo, p.hi);
				run.emplace_back(p.x(poses.at(f, tc) * 1e-6), p.y(v));
			}
			if (truth) {
				const int tcol = truth->column(name + "_" + axisName[a]);
				const int tt = truth->column("t_us");
				if (tcol >= 0 && tt >= 0) {
					std::vector<std::pair<double, double>> tr;
					for (size_t f = 0; f < truth->rows(); ++f)
						tr.emplace_back(p.x(truth->at(f, tt) * 1e-6),
								p.y(std::clamp(truth->at(f, tcol), p.lo, p.hi)));
					polyline(o, tr, kColours[m], true);
				}
			}
			if (a == 0)
				o << "<text x='" << (kW - kRight + 10) << "' y='" << (kTop + 14 + 16 * m)
				  << "' font-size='12' fill='" << kColours[m] << "'>" << name << "</text>\n";
		}
	}
	if (withErr) {
		double hi = 1;
		for (const auto &pf : score->perFrame)
			hi = std::max(hi, pf.worstErrMm);
		Panel p{kTop + 3 * (kPanelH + kGap), 0, hi * 1.1, t0, t1};
		axes(o, p, "worst error (mm)");
		std::vector<std::pair<double, double>> run;
		for (size_t f = 0; f <= n; ++f) {
			if (f == n || score->perFrame[f].worstErrMm < 0) {
				polyline(o, run, "#000", false);
				run.clear();
				continue;
			}
			run.emplace_back(p.x(poses.at(f, tc) * 1e-6), p.y(score->perFrame[f].worstErrMm));
		}
	}
	o << "<text x='" << (kW - kRight) << "' y='" << (height - 6)
	  << "' font-size='11' text-anchor='end'>time (s)</text>\n</svg>\n";

	std::ofstream out(path, std::ios::binary | std::ios::trunc);
	out << o.str();
	out.flush();
	if (!out.good()) {
		*err = path + ": cannot write";
		return false;
	}
	return true;
}

} // namespace mocapi::fw
