#include "bvh.hpp"

#include <fstream>
#include <sstream>

namespace mocapi::synth {

int BvhClip::find(const std::string &name) const
{
	for (size_t i = 0; i < joints.size(); ++i)
		if (joints[i].name == name)
			return static_cast<int>(i);
	return -1;
}

std::vector<V3> BvhClip::positions(int frame) const
{
	const std::vector<double> &row = frames.at(static_cast<size_t>(frame));
	std::vector<M3> rot(joints.size());
	std::vector<V3> pos(joints.size());
	for (size_t i = 0; i < joints.size(); ++i) {
		const BvhJoint &j = joints[i];
		V3 local = j.offset;
		M3 r;
		for (size_t c = 0; c < j.channels.size(); ++c) {
			const double v = row[static_cast<size_t>(j.firstChannel) + c];
			const int ch = j.channels[c];
			if (ch == 0)
				local.x += v;
			else if (ch == 1)
				local.y += v;
			else if (ch == 2)
				local.z += v;
			else
				r = r * axisRotation(ch - 3, v);
		}
		if (j.parent < 0) {
			pos[i] = local;
			rot[i] = r;
		} else {
			const size_t p = static_cast<size_t>(j.parent);
			pos[i] = pos[p] + rot[p] * local;
			rot[i] = rot[p] * r;
		}
	}
	return pos;
}

bool loadBvh(const std::string &path, BvhClip *out, std::string *err)
{
	std::ifstream in(path);
	if (!in) {
		*err = "cannot open " + path;
		return false;
	}
	BvhClip clip;
	std::vector<int> stack;
	std::string tok;
	int pending = -1;  // joint whose '{' is expected
	in >> tok;
	if (tok != "HIERARCHY") {
		*err = "not a BVH file (no HIERARCHY)";
		return false;
	}
	while (in >> tok) {
		if (tok == "ROOT" || tok == "JOINT" || tok == "End") {
			BvhJoint j;
			std::string name;
			in >> name;
			j.endSite = tok == "End";
			j.name = j.endSite ? (stack.empty() ? std::string("End") : clip.joints[static_cast<size_t>(stack.back())].name + "_End") : name;
			j.parent = stack.empty() ? -1 : stack.back();
			clip.joints.push_back(j);
			pending = static_cast<int>(clip.joints.size()) - 1;
		} else if (tok == "{") {
			if (pending < 0) {
				*err = "unexpected '{'";
				return false;
			}
			stack.push_back(pending);
			pending = -1;
		} else if (tok == "}") {
			if (stack.empty()) {
				*err = "unbalanced '}'";
				return false;
			}
			stack.pop_back();
		} else if (tok == "OFFSET") {
			if (stack.empty()) {
				*err = "OFFSET outside a joint";
				return false;
			}
			BvhJoint &j = clip.joints[static_cast<size_t>(stack.back())];
			in >> j.offset.x >> j.offset.y >> j.offset.z;
		} else if (tok == "CHANNELS") {
			if (stack.empty()) {
				*err = "CHANNELS outside a joint";
				return false;
			}
			BvhJoint &j = clip.joints[static_cast<size_t>(stack.back())];
			int n = 0;
			in >> n;
			j.firstChannel = clip.channelCount;
			for (int i = 0; i < n; ++i) {
				std::string c;
				in >> c;
				const char axis = c.empty() ? '?' : c[0];
				const int a = axis == 'X' ? 0 : axis == 'Y' ? 1 : axis == 'Z' ? 2 : -1;
				const bool isPos = c.find("position") != std::string::npos;
				const bool isRot = c.find("rotation") != std::string::npos;
				if (a < 0 || isPos == isRot) {
					*err = "bad channel " + c;
					return false;
				}
				j.channels.push_back(isPos ? a : a + 3);
			}
			clip.channelCount += n;
		} else if (tok == "MOTION") {
			break;
		} else {
			*err = "unexpected token " + tok;
			return false;
		}
	}
	if (!stack.empty() || clip.joints.empty()) {
		*err = "incomplete hierarchy";
		return false;
	}
	std::string word;
	int frames = 0;
	in >> word >> frames;  // "Frames:" N
	if (word != "Frames:" || frames <= 0) {
		*err = "bad Frames line";
		return false;
	}
	in >> word >> tok >> clip.frameTime;  // "Frame" "Time:" t
	if (word != "Frame" || tok != "Time:" || !(clip.frameTime > 0)) {
		*err = "bad Frame Time line";
		return false;
	}
	clip.frames.resize(static_cast<size_t>(frames));
	for (auto &row : clip.frames) {
		row.resize(static_cast<size_t>(clip.channelCount));
		for (double &v : row)
			if (!(in >> v)) {
				*err = "truncated motion data";
				return false;
			}
	}
	*out = std::move(clip);
	return true;
}

} // namespace mocapi::synth
