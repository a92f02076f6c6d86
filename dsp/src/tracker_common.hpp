#pragma once
// Definitions every tracker stage shares: the marker and bone numbering, the working volume
// and the time unit. Owns nothing.
//
// Scaling and overflow (all tracker stages): positions mm q15_16 in int32; every difference
// is taken in int64 and clamped to +-2^30 before squaring (vec.hpp), so a squared 3D norm is
// below 3 * 2^60 < 2^62. Velocities are mm/s q15_16 (|v| < 32768 mm/s); v * dt with dt below
// 2^32 us fits int64. Costs are mm q15_16 summed in int64 (a few thousand mm at most).
#include <cstdint>

#include "dsp/tracker.hpp"

namespace mocapi::dsp::trk {

inline constexpr int64_t kUsPerS = 1000000;
// A fragment's or a merged blob's ball farther than this from its prediction is not this marker.
inline constexpr int32_t kFragmentPredGateMmQ16 = 50 << 16;
// A prediction's error at no age (the confidence of a predicted marker, and the prediction's
// own uncertainty when it names a marker: tracks, stage 8).
inline constexpr int32_t kPredBaseMmQ16 = 20 << 16;

// The bone ending at marker m (markerOf, pose.hpp): at an elbow the arm's upper bone, at a
// hand its forearm (TrackBone order).
[[nodiscard]] inline int boneOf(int m) { return armOf(m) * 2 + colourOf(m) - 1; }

[[nodiscard]] inline bool inVolume(const TrackerConfig &cfg, const Vec3Mm &p)
{
	const Vec3Mm &a = cfg.volumeMinMmQ16;
	const Vec3Mm &b = cfg.volumeMaxMmQ16;
	return p.x >= a.x && p.x <= b.x && p.y >= a.y && p.y <= b.y && p.z >= a.z && p.z <= b.z;
}

} // namespace mocapi::dsp::trk
