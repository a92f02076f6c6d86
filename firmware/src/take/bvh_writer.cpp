#include "take/bvh_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mocapi::fw {

namespace {

constexpr double kQ16 = 1.0 / 65536.0;
constexpr double kQ30 = 1.0 / double(1 << 30);
constexpr double kPi = 3.14159265358979323846;
constexpr double kDefaultMm[5] = {280, 260, 280, 260, 360};
constexpr double kSpineM = 0.12, kChestM = 0.12, kNeckM = 0.10, kFingerM = 0.08;

bool bothMeasured(const dsp::PoseFrame &p, int a, int b)
{
	return p.markers[a].status == dsp::TrackStatus::kMeasured && p.markers[b].status == dsp::TrackStatus::kMeasured;
}

double distMm(const dsp::PoseFrame &p, int a, int b)
{
	const dsp::Vec3Mm &u = p.markers[a].posMmQ16, &v = p.markers[b].posMmQ16;
	return std::sqrt(std::pow((u.x - v.x) * kQ16, 2) + std::pow((u.y - v.y) * kQ16, 2) + std::pow((u.z - v.z) * kQ16, 2));
}

// World -> BVH axes: identity for left = +x, a half turn about Y for left = -x.
void axes(int leftSign, double v[3])
{
	if (leftSign < 0) {
		v[0] = -v[0];
		v[2] = -v[2];
	}
}

// Z, X, Y Euler angles in degrees with R(q) = Rz(a) Rx(b) Ry(c).
void eulerZXY(double w, double x, double y, double z, double out[3])
{
	const double n = std::sqrt(w * w + x * x + y * y + z * z);
	w /= n, x /= n, y /= n, z /= n;
	const double r01 = 2 * (x * y - w * z), r11 = 1 - 2 * (x * x + z * z);
	const double r20 = 2 * (x * z - w * y), r21 = 2 * (y * z + w * x), r22 = 1 - 2 * (x * x + y * y);
	const double b = std::asin(std::clamp(r21, -1.0, 1.0));
	double a, c;
	if (std::fabs(r21) < 1 - 1e-12) {
		a = std::atan2(-r01, r11);
		c = std::atan2(-r20, r22);
	} else { // gimbal lock: all of the turn in Z
		const double r00 = 1 - 2 * (y * y + z * z), r10 = 2 * (x * y + w * z);
		a = std::atan2(r10, r00);
		c = 0;
	}
	out[0] = a * 180 / kPi;
	out[1] = b * 180 / kPi;
	out[2] = c * 180 / kPi;
}

void appendf(std::string *s, const char *fmt, double a, double b, double c)
{
	char buf[128];
	std::snprintf(buf, sizeof(buf), fmt, a, b, c);
	*s += buf;
}

} // namespace

BvhBody bvhBody(int leftSign, const double (&rest)[3], const dsp::Tracker &tracker)
{
	BvhBody body;
	body.leftSign = leftSign;
	for (int i = 0; i < 3; ++i)
		body.rest[i] = rest[i];
	for (int b = 0; b < 5; ++b)
		body.boneMm[b] =
		    tracker.boneLearned(b) ? tracker.boneLengthMmQ16(b) / 65536.0 : 0.0;
	return body;
}

bool BvhWriter::write(const BvhBody &body, std::string *out) const
{
	if (frames_.empty())
		return false;
	// Bone lengths: learned, else the median of both-ends-measured frames, else a default.
	static constexpr int kEnds[5][2] = {{0, 1}, {1, 2}, {3, 4}, {4, 5}, {0, 3}};
	double mm[5];
	for (int b = 0; b < 5; ++b) {
		mm[b] = body.boneMm[b];
		if (mm[b] > 0)
			continue;
		std::vector<double> d;
		for (const dsp::PoseFrame &p : frames_)
			if (bothMeasured(p, kEnds[b][0], kEnds[b][1]))
				d.push_back(distMm(p, kEnds[b][0], kEnds[b][1]));
		if (d.empty()) {
			mm[b] = kDefaultMm[b];
		} else {
			std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
			mm[b] = d[d.size() / 2];
		}
	}
	double r[3] = {body.rest[0], body.rest[1], body.rest[2]};
	const double rn = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
	for (double &v : r)
		v /= rn > 0 ? rn : 1;
	axes(body.leftSign, r);

	std::string &s = *out;
	s = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"
	    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
	appendf(&s, "\tJOINT Spine\n\t{\n\t\tOFFSET %.6f %.6f %.6f\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n", 0, kSpineM, 0);
	appendf(&s, "\t\tJOINT Chest\n\t\t{\n\t\t\tOFFSET %.6f %.6f %.6f\n\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n", 0, kChestM, 0);
	for (int side = 0; side < 2; ++side) {
		const char *name = side == 0 ? "Left" : "Right";
		const double sx = side == 0 ? 1 : -1; // the actor's left on +X
		const double half = mm[4] / 2000.0, upper = mm[side * 2] / 1000.0, fore = mm[side * 2 + 1] / 1000.0;
		const std::string t3 = "\t\t\t", t4 = t3 + "\t", t5 = t4 + "\t", t6 = t5 + "\t", t7 = t6 + "\t";
		s += t3 + "JOINT " + name + "Shoulder\n" + t3 + "{\n";
		appendf(&s, (t4 + "OFFSET %.6f %.6f %.6f\n").c_str(), 0, kNeckM, 0);
		s += t4 + "CHANNELS 3 Zrotation Xrotation Yrotation\n";
		s += t4 + "JOINT " + name + "UpperArm\n" + t4 + "{\n";
		appendf(&s, (t5 + "OFFSET %.6f %.6f %.6f\n").c_str(), sx * half, 0, 0);
		s += t5 + "CHANNELS 3 Zrotation Xrotation Yrotation\n";
		s += t5 + "JOINT " + name + "LowerArm\n" + t5 + "{\n";
		appendf(&s, (t6 + "OFFSET %.6f %.6f %.6f\n").c_str(), r[0] * upper, r[1] * upper, r[2] * upper);
		s += t6 + "CHANNELS 3 Zrotation Xrotation Yrotation\n";
		s += t6 + "JOINT " + name + "Hand\n" + t6 + "{\n";
		appendf(&s, (t7 + "OFFSET %.6f %.6f %.6f\n").c_str(), r[0] * fore, r[1] * fore, r[2] * fore);
		s += t7 + "CHANNELS 3 Zrotation Xrotation Yrotation\n";
		s += t7 + "End Site\n" + t7 + "{\n";
		appendf(&s, (t7 + "\tOFFSET %.6f %.6f %.6f\n").c_str(), r[0] * kFingerM, r[1] * kFingerM, r[2] * kFingerM);
		s += t7 + "}\n" + t6 + "}\n" + t5 + "}\n" + t4 + "}\n" + t3 + "}\n";
	}
	s += "\t\t}\n\t}\n}\nMOTION\n";
	char line[96];
	std::snprintf(line, sizeof(line), "Frames: %zu\n", frames_.size());
	s += line;
	const double span = double(frames_.back().tUs - frames_.front().tUs) * 1e-6;
	const double ft = frames_.size() > 1 ? span / double(frames_.size() - 1) : 1.0 / 30;
	std::snprintf(line, sizeof(line), "Frame Time: %.6f\n", ft);
	s += line;

	// The Hips under the shoulder midpoint, the shoulders spineM + chestM + neckM above them.
	double hips[3] = {0, 0, 0};
	auto midShoulders = [&hips](const dsp::PoseFrame &p) {
		const dsp::Vec3Mm &l = p.markers[0].posMmQ16, &rt = p.markers[3].posMmQ16;
		hips[0] = (double(l.x) + rt.x) * kQ16 / 2000.0;
		hips[1] = (double(l.y) + rt.y) * kQ16 / 2000.0;
		hips[2] = (double(l.z) + rt.z) * kQ16 / 2000.0;
	};
	bool have = false;
	for (const dsp::PoseFrame &p : frames_)
		if (bothMeasured(p, 0, 3)) {
			midShoulders(p);
			have = true;
			break;
		}
	for (const dsp::PoseFrame &p : frames_) {
		if (bothMeasured(p, 0, 3))
			midShoulders(p);
		double h[3] = {hips[0], hips[1] - (have ? kSpineM + kChestM + kNeckM : 0), hips[2]};
		axes(body.leftSign, h);
		appendf(&s, "%.6f %.6f %.6f", h[0], h[1], h[2]);
		s += " 0.000000 0.000000 0.000000"; // Hips rotation
		s += " 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000"; // Spine, Chest
		for (int side = 0; side < 2; ++side) {
			s += " 0.000000 0.000000 0.000000"; // Shoulder
			for (int k = 0; k < 2; ++k) {
				const dsp::QuatQ30 &q = p.joints[side * 2 + k].q;
				double v[3] = {q.x * kQ30, q.y * kQ30, q.z * kQ30};
				axes(body.leftSign, v); // a half turn about Y turns the axis like a vector
				double e[3];
				eulerZXY(q.w * kQ30, v[0], v[1], v[2], e);
				appendf(&s, " %.6f %.6f %.6f", e[0], e[1], e[2]);
			}
			s += " 0.000000 0.000000 0.000000"; // Hand
		}
		s += '\n';
	}
	return true;
}

} // namespace mocapi::fw
