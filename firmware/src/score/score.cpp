#include "score/score.hpp"

#include "io/input_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "dsp/pose.hpp"

namespace mocapi::fw {

namespace {

using V3 = std::array<double, 3>;

V3 sub(const V3 &a, const V3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const V3 &a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

struct Q {
	double w, x, y, z;
};

Q mul(const Q &a, const Q &b)
{
	return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
		a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
		a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
		a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

V3 rotate(const Q &q, const V3 &v)
{
	const Q p{0, v[0], v[1], v[2]};
	const Q c{q.w, -q.x, -q.y, -q.z};
	const Q r = mul(mul(q, p), c);
	return {r.x, r.y, r.z};
}

double angleDeg(const V3 &a, const V3 &b)
{
	const double na = norm(a), nb = norm(b);
	if (na <= 0 || nb <= 0)
		return 180;
	double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb);
	c = std::clamp(c, -1.0, 1.0);
	return std::acos(c) * 180.0 / M_PI;
}

} // namespace

bool CsvTable::load(const std::string &path, std::string *err)
{
	std::string text;
	if (!readTextFile(path, &text, err))
		return false;
	std::istringstream in(text);
	names_.clear();
	rows_.clear();
	std::string line;
	if (!std::getline(in, line)) {
		*err = path + ": empty file (no header)";
		return false;
	}
	{
		std::stringstream ss(line);
		std::string cell;
		while (std::getline(ss, cell, ','))
			names_.push_back(cell);
	}
	size_t lineNo = 1;
	while (std::getline(in, line)) {
		++lineNo;
		if (line.empty())
			continue;
		std::vector<double> row;
		row.reserve(names_.size());
		const char *p = line.c_str();
		while (*p) {
			char *end = nullptr;
			const double v = std::strtod(p, &end);
			if (end == p) {
				*err = path + ":" + std::to_string(lineNo) + ": not a number";
				return false;
			}
			row.push_back(v);
			p = end;
			if (*p == ',')
				++p;
			else if (*p)
				break;
		}
		if (row.size() != names_.size()) {
			*err = path + ":" + std::to_string(lineNo) + ": expected " +
			       std::to_string(names_.size()) + " columns, found " +
			       std::to_string(row.size());
			return false;
		}
		rows_.push_back(std::move(row));
	}
	return true;
}

int CsvTable::column(const std::string &name) const
{
	for (size_t i = 0; i < names_.size(); ++i)
		if (names_[i] == name)
			return int(i);
	return -1;
}

bool scoreTake(const CsvTable &truth, const CsvTable &poses, const ScoreOptions &opt,
	       ScoreReport *out, std::string *err)
{
	using dsp::kMarkerNames;
	using dsp::kNumMarkers;
	constexpr int kJ = dsp::kNumJoints;
	struct MarkerCols {
		int tx, ty, tz, lpx, rpx, px, py, pz, ok, err;
	} mc[kNumMarkers];
	struct JointCols {
		int w, x, y, z, ok;
	} jc[kJ];
	auto need = [&](const CsvTable &t, const std::string &name, const char *which, int *col) {
		*col = t.column(name);
		if (*col < 0) {
			*err = std::string(which) + " has no column '" + name + "'";
			return false;
		}
		return true;
	};
	for (int m = 0; m < kNumMarkers; ++m) {
		const std::string n = kMarkerNames[m];
		if (!need(truth, n + "_x", "truth", &mc[m].tx) || !need(truth, n + "_y", "truth", &mc[m].ty) ||
		    !need(truth, n + "_z", "truth", &mc[m].tz) ||
		    !need(truth, n + "_lpx", "truth", &mc[m].lpx) ||
		    !need(truth, n + "_rpx", "truth", &mc[m].rpx) ||
		    !need(poses, n + "_x", "poses", &mc[m].px) || !need(poses, n + "_y", "poses", &mc[m].py) ||
		    !need(poses, n + "_z", "poses", &mc[m].pz) || !need(poses, n + "_ok", "poses", &mc[m].ok))
			return false;
		mc[m].err = poses.column(n + "_err");  // optional: older CSVs have none
	}
	for (int j = 0; j < kJ; ++j) {
		const std::string n = dsp::kJointNames[j];
		if (!need(poses, n + "_w", "poses", &jc[j].w) || !need(poses, n + "_x", "poses", &jc[j].x) ||
		    !need(poses, n + "_y", "poses", &jc[j].y) || !need(poses, n + "_z", "poses", &jc[j].z) ||
		    !need(poses, n + "_ok", "poses", &jc[j].ok))
			return false;
	}
	if (truth.rows() != poses.rows()) {
		*err = "truth has " + std::to_string(truth.rows()) + " frames, poses " +
		       std::to_string(poses.rows());
		return false;
	}

	ScoreReport r;
	r.frames = truth.rows();
	r.perFrame.resize(r.frames);
	std::vector<double> errs;
	const V3 rest{opt.rest[0], opt.rest[1], opt.rest[2]};
	for (size_t f = 0; f < r.frames; ++f) {
		V3 tp[kNumMarkers], pp[kNumMarkers];
		bool vis[kNumMarkers], ok[kNumMarkers];
		for (int m = 0; m < kNumMarkers; ++m) {
			tp[m] = {truth.at(f, mc[m].tx), truth.at(f, mc[m].ty), truth.at(f, mc[m].tz)};
			pp[m] = {poses.at(f, mc[m].px), poses.at(f, mc[m].py), poses.at(f, mc[m].pz)};
			vis[m] = truth.at(f, mc[m].lpx) >= opt.minVisiblePx &&
				 truth.at(f, mc[m].rpx) >= opt.minVisiblePx;
			ok[m] = poses.at(f, mc[m].ok) != 0;
		}
		PerFrameScore &pf = r.perFrame[f];
		for (int m = 0; m < kNumMarkers; ++m) {
			if (!vis[m])
				continue;
			++r.visibleMarkers;
			if (!ok[m])
				continue;
			++r.reportedMarkers;
			const double e = norm(sub(pp[m], tp[m]));
			errs.push_back(e);
			pf.worstErrMm = std::max(pf.worstErrMm, e);
			if (e > opt.grossErrMm)
				++r.grossErrors;
			if (mc[m].err >= 0) {
				++r.errEstimated;
				if (e <= poses.at(f, mc[m].err))
					++r.errCovered;
			}
			const int other = dsp::twinOf(m);  // same colour, other arm
			if (vis[other] && norm(sub(pp[m], tp[other])) < e)
				++r.identitySwaps;
		}
		// Bones: per arm, upper (shoulder->elbow) and fore (elbow->hand).
		bool counted = false, correct = true;
		for (int arm = 0; arm < 2; ++arm) {
			const int s = arm * 3, e = s + 1, h = s + 2;
			const int ju = arm * 2, jf = ju + 1;
			const Q qu{poses.at(f, jc[ju].w), poses.at(f, jc[ju].x), poses.at(f, jc[ju].y),
				   poses.at(f, jc[ju].z)};
			const Q qf{poses.at(f, jc[jf].w), poses.at(f, jc[jf].x), poses.at(f, jc[jf].y),
				   poses.at(f, jc[jf].z)};
			if (vis[s] && vis[e]) {
				counted = true;
				const bool rep = poses.at(f, jc[ju].ok) != 0;
				if (!rep || angleDeg(rotate(qu, rest), sub(tp[e], tp[s])) > opt.maxBoneErrDeg)
					correct = false;
			}
			if (vis[e] && vis[h]) {
				// The forearm is reported by its own joint: its world direction q_upper *
				// q_fore is elbow -> hand whatever the upper arm's state.
				counted = true;
				const bool rep = poses.at(f, jc[jf].ok) != 0;
				if (!rep ||
				    angleDeg(rotate(mul(qu, qf), rest), sub(tp[h], tp[e])) > opt.maxBoneErrDeg)
					correct = false;
			}
		}
		pf.poseCounted = counted;
		pf.poseCorrect = counted && correct;
		if (counted) {
			++r.poseFrames;
			if (correct)
				++r.correctPoseFrames;
		}
	}
	if (!errs.empty()) {
		double ss = 0;
		for (double e : errs)
			ss += e * e;
		r.rmsMm = std::sqrt(ss / double(errs.size()));
		std::sort(errs.begin(), errs.end());
		const size_t rank = size_t(std::ceil(0.95 * double(errs.size())));
		r.p95Mm = errs[std::max<size_t>(rank, 1) - 1];
		r.maxMm = errs.back();
	}
	*out = std::move(r);
	return true;
}

std::string formatScore(const ScoreReport &r, const ScoreOptions &opt)
{
	char cover[128] = "";
	if (r.errEstimated > 0)
		std::snprintf(cover, sizeof cover, "  M_err covers  %zu of %zu reported markers (%.1f %%)\n", r.errCovered,
			      r.errEstimated, 100.0 * double(r.errCovered) / double(r.errEstimated));
	char buf[896];
	std::snprintf(buf, sizeof buf,
		      "accuracy vs truth (%zu frames; markers counted where >= %.0f px show in both views):\n"
		      "  3D error      RMS %.2f mm, 95th percentile %.2f mm, worst %.2f mm\n"
		      "  reported      %zu of %zu visible markers (%.1f %%)\n"
		      "  correct pose  %zu of %zu frames (%.1f %%; every visible bone within %.0f deg)\n"
		      "  identity      %zu swapped marker-frames\n"
		      "  ok=1 beyond %.0f mm  %zu marker-frames\n"
		      "%s",
		      r.frames, opt.minVisiblePx, r.rmsMm, r.p95Mm, r.maxMm, r.reportedMarkers,
		      r.visibleMarkers, 100.0 * r.reportedShare(), r.correctPoseFrames, r.poseFrames,
		      100.0 * r.correctPoseShare(), opt.maxBoneErrDeg, r.identitySwaps,
		      opt.grossErrMm, r.grossErrors, cover);
	return buf;
}

} // namespace mocapi::fw
