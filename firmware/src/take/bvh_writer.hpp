#pragma once
// BVH export of a replayed take (`mocapi replay TAKE --bvh FILE`): an upper-body skeleton
// whose rest pose has the arms along the take's rest direction, and one motion frame per
// pose frame, for Blender, three.js, Unity and other BVH importers.
//
// Hierarchy: Hips (root: position + rotation) > Spine > Chest > {Left,Right}Shoulder >
// {Left,Right}UpperArm > {Left,Right}LowerArm > {Left,Right}Hand > End Site. Metres, Y up,
// the actor facing +Z with its left on +X (BVH's usual frame; a take with [body] left = -x
// is turned a half turn about Y). Offsets: UpperArm at +-half the learned shoulder width
// from the chest centre, LowerArm and Hand along the rest direction by the learned
// upper-arm and forearm lengths (each side its own; the tracker's learned bones, else
// the median of both-ends-measured frames, else 0.28 m / 0.26 m / 0.36 m).
// Rotations (channels Zrotation Xrotation Yrotation, degrees, R = Rz Rx Ry): identity for
// Hips..Shoulder; UpperArm = the l_upper/r_upper quaternion, LowerArm = l_fore/r_fore
// (relative, as in the poses CSV), so each bone's direction is the captured one. The Hips
// follow the shoulder markers' midpoint (its last both-measured value; the first one
// before that). Frame Time: the mean frame interval of the take's timestamps.
//
// Memory: the frames are kept (one PoseFrame each) until write(); reserve(n) sizes the
// store once, after which add() allocates nothing while frames() < n (the live daemon).
#include <cstdint>
#include <string>
#include <vector>

#include "dsp/pose.hpp"
#include "dsp/tracker.hpp"

namespace mocapi::fw {

struct BvhBody {
	int leftSign = +1;           // [body] left
	double rest[3] = {0, -1, 0}; // [body] rest (normalised here)
	// Learned lengths in mm (<= 0: unknown): l_upper, l_fore, r_upper, r_fore, shoulder width.
	double boneMm[5] = {0, 0, 0, 0, 0};
};

// The body of a run: [body] left and rest of its configuration, the bones `tracker` learned.
[[nodiscard]] BvhBody bvhBody(int leftSign, const double (&rest)[3], const dsp::Tracker &tracker);

class BvhWriter {
public:
	void add(const dsp::PoseFrame &pose) { frames_.push_back(pose); }
	void reserve(size_t n) { frames_.reserve(n); }
	[[nodiscard]] size_t capacity() const { return frames_.capacity(); }
	[[nodiscard]] size_t frames() const { return frames_.size(); }
	// The whole file. False when there are no frames.
	[[nodiscard]] bool write(const BvhBody &body, std::string *out) const;

private:
	std::vector<dsp::PoseFrame> frames_;
};

} // namespace mocapi::fw
