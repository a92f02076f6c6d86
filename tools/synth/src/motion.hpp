#pragma once
// Arm motions in the actor frame (x = actor's left, y = up, z = forward towards the cameras).
// A motion gives, per time, the unit directions of both upper arms and forearms; the actor
// applies them to its own bone lengths with the torso fixed.
#include <memory>
#include <string>

#include "bvh.hpp"
#include "vec.hpp"

namespace mocapi::synth {

struct ArmDirs {
	V3 upper{0, -1, 0};
	V3 fore{0, -1, 0};
};

struct ArmsPose {
	ArmDirs left, right;
};

class Motion {
public:
	virtual ~Motion() = default;
	[[nodiscard]] virtual ArmsPose at(double tSec) const = 0;
};

// "spread", "reach", "wave", "cross"; nullptr for an unknown name.
[[nodiscard]] std::unique_ptr<Motion> makeParametricMotion(const std::string &name);

// Retargets a BVH clip: bone directions of CC_Base_{L,R}_{Upperarm,Forearm,Hand} expressed
// in the chest frame (lateral = R->L clavicle, up = chest->neck, forward = lateral x up).
// startFrame is the first clip frame used; past the clip's end it plays back and forth.
class BvhMotion : public Motion {
public:
	[[nodiscard]] bool load(const std::string &path, int startFrame, std::string *err);
	[[nodiscard]] ArmsPose at(double tSec) const override;
	[[nodiscard]] const BvhClip &clip() const { return clip_; }
	// Arm directions at one clip frame (no interpolation).
	[[nodiscard]] ArmsPose atFrame(int frame) const;

private:
	BvhClip clip_;
	int start_ = 0;
	int jUpper_[2] = {-1, -1}, jFore_[2] = {-1, -1}, jHand_[2] = {-1, -1}, jClav_[2] = {-1, -1};
	int jChest_ = -1, jNeck_ = -1;
};

} // namespace mocapi::synth
