#pragma once
// The poses CSV (the output contract of `mocapi replay`, read by score/ and plots):
//   frame,t_us, then per marker M in dsp::kMarkerNames order: M_x,M_y,M_z,M_ok,M_err
//   (world mm, 2 decimals; M_err the estimated 3D error, -1 when missing), then per joint J in dsp::kJointNames order:
//   J_w,J_x,J_y,J_z,J_ok (unit quaternion, 6 decimals). ok = 1 when seen in this
//   frame (dsp::seenThisFrame; for a joint, jointSeenThisFrame), else 0: the wire
//   protocol's states 1 and 2 (wire/pose_packet.hpp). Numbers are formatted from
//   the fixed-point values with integer arithmetic: no locale, no float printing.
#include <cstdint>
#include <cstdio>
#include <string>

#include "dsp/pose.hpp"

namespace mocapi::fw {

// value / 2^fracBits (fracBits 0..32) rounded half away from zero to `decimals` (0..9)
// decimals, e.g.
// appendFixed(s, 98304, 16, 2) appends "1.50". Negative values that round to zero print
// as "0.00" (no "-0.00").
void appendFixed(std::string *s, int64_t value, int fracBits, int decimals);

// The CSV's J_ok of joint k (dsp::kJointNames order): the joint's status is single-view or
// measured and both its markers were seen this frame (dsp::seenThisFrame). M_ok is
// dsp::seenThisFrame of the marker. The wire protocol's states agree (wire/pose_packet.hpp).
[[nodiscard]] bool jointSeenThisFrame(const dsp::PoseFrame &p, int k);

[[nodiscard]] std::string posesCsvHeader();			 // ends with '\n'
void appendPosesCsvRow(std::string *s, const dsp::PoseFrame &p); // ends with '\n'

// Writes to PATH.tmp and renames to PATH only on commit(), so a failed run never leaves
// a partial file under the final name (the .tmp is removed on destruction without commit).
class AtomicFile {
public:
	AtomicFile() = default;
	~AtomicFile();
	AtomicFile(const AtomicFile &) = delete;
	AtomicFile &operator=(const AtomicFile &) = delete;

	[[nodiscard]] bool open(const std::string &path, std::string *err);
	[[nodiscard]] bool write(const std::string &data, std::string *err);
	[[nodiscard]] bool commit(std::string *err);
	void abandon();

private:
	std::string path_, tmp_;
	std::FILE *file_ = nullptr;
};

} // namespace mocapi::fw
