#pragma once
// VMC protocol output (OSC over UDP, receivers listen on port 39539 by convention): one OSC
// bundle per pose frame for VTuber-style avatar apps. PROTOCOL.md, "VMC output", is the
// contract; this header and vmc.cpp are the encoder.
//
// Axes: Unity's left-handed, metres: the actor's left is Unity -X, up +Y, and the actor faces
// Unity +Z. From the right-handed world (y up): with [body] left = +x,
//   x_unity = -x_world, y_unity = y_world, z_unity = z_world;
// with left = -x (a half turn about y first, so the actor still faces +Z),
//   x_unity = x_world, y_unity = y_world, z_unity = -z_world.
// A rotation q = (w, v) becomes (w, -M v) under the reflection M above.
// Rotations: each bone's local rotation from the humanoid T-pose (left arm along (-1,0,0),
// right arm along (+1,0,0)). With A = shortest arc from the T-pose direction t onto the rest
// direction r (both Unity axes), q_u / q_f the joint quaternions in Unity axes:
//   UpperArm = q_u A   (relative to the chest, sent as identity), so UpperArm t = q_u r;
//   LowerArm = A^-1 q_f A   (relative to the upper arm), so UpperArm LowerArm t = q_u q_f r.
//
// Memory: none allocated; the bundle is at most kVmcBundleMax bytes.
#include <cstddef>
#include <cstdint>

#include "dsp/pose.hpp"

namespace mocapi::wire {

inline constexpr uint16_t kVmcDefaultPort = 39539;
inline constexpr size_t kVmcBundleMax = 1472; // one Ethernet frame's UDP payload over IPv4

struct VmcBody {
	int leftSign = +1;             // [body] left: +x -> +1, -x -> -1
	double rest[3] = {0, -1, 0};   // [body] rest, world axes (normalised here)
	double shoulderHalfM = 0.18;   // chest centre to upper arm, metres (bone positions)
	double upperArmM = 0.28;       // upper arm length, metres
};

// The bones sent, in order: identity ones, then the four arm bones.
inline constexpr int kVmcBones = 9;
inline constexpr const char *kVmcBoneNames[kVmcBones] = {
    "Hips", "Spine", "Chest", "LeftShoulder", "RightShoulder",
    "LeftUpperArm", "LeftLowerArm", "RightUpperArm", "RightLowerArm"};

// Unity-axis local rotations (x, y, z, w as VMC sends them) of the four arm bones
// LeftUpperArm LeftLowerArm RightUpperArm RightLowerArm.
void vmcArmRotations(const dsp::PoseFrame &pose, const VmcBody &body, double (*xyzw)[4]);

// The bundle of one frame: /VMC/Ext/OK 1, /VMC/Ext/T (t_us in seconds), /VMC/Ext/Root/Pos
// "root" at the origin, and /VMC/Ext/Bone/Pos for every bone above. Returns its size, or 0
// when cap is too small.
size_t encodeVmcBundle(const dsp::PoseFrame &pose, const VmcBody &body, uint8_t *buf, size_t cap);

} // namespace mocapi::wire
