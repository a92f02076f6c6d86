#pragma once
// BVH (Biovision hierarchy) reader and forward kinematics.
// Convention: a joint's global transform is parent * T(offset) * R(channels in file order);
// rotation channels multiply in the order listed (e.g. "Zrotation Yrotation Xrotation"
// gives Rz * Ry * Rx). Root position channels add to the root OFFSET. Units as in the file.
#include <string>
#include <vector>

#include "vec.hpp"

namespace mocapi::synth {

struct BvhJoint {
	std::string name;
	int parent = -1;
	V3 offset;
	std::vector<int> channels;  // 0..2 = X/Y/Z position, 3..5 = X/Y/Z rotation
	int firstChannel = 0;       // index of this joint's first value in a frame row
	bool endSite = false;
};

struct BvhClip {
	std::vector<BvhJoint> joints;
	int channelCount = 0;
	double frameTime = 0;
	std::vector<std::vector<double>> frames;

	[[nodiscard]] int find(const std::string &name) const;
	// Global positions of every joint at one frame.
	[[nodiscard]] std::vector<V3> positions(int frame) const;
};

// Parses a file; false with *err set on failure.
[[nodiscard]] bool loadBvh(const std::string &path, BvhClip *out, std::string *err);

} // namespace mocapi::synth
