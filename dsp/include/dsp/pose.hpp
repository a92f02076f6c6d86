#pragma once
// The per-frame output of the pipeline: six markers and four joints, each with a status.
// Order and names are part of the poses CSV contract; do not reorder.
#include <cstdint>

#include "dsp/fixed.hpp"

namespace mocapi::dsp {

enum class Marker : uint8_t { kLShoulder, kLElbow, kLHand, kRShoulder, kRElbow, kRHand };
inline constexpr int kNumMarkers = 6;
inline constexpr const char *kMarkerNames[kNumMarkers] = {"l_shoulder", "l_elbow", "l_hand",
							   "r_shoulder", "r_elbow", "r_hand"};

enum class Joint : uint8_t { kLUpper, kLFore, kRUpper, kRFore };
inline constexpr int kNumJoints = 4;
inline constexpr const char *kJointNames[kNumJoints] = {"l_upper", "l_fore", "r_upper", "r_fore"};

// Detection colour classes, in config order [marker.shoulder], [marker.elbow], [marker.hand].
enum class MarkerColour : uint8_t { kShoulder, kElbow, kHand };
inline constexpr int kNumColours = 3;

// Marker order is arm-major (Marker): arm 0 (left) then arm 1 (right), each in colour order.
// These four name that numbering; no other code computes a marker index by hand.
[[nodiscard]] constexpr int markerOf(int arm, int colour) { return arm * kNumColours + colour; }
[[nodiscard]] constexpr int markerOf(int arm, MarkerColour colour) { return markerOf(arm, static_cast<int>(colour)); }
[[nodiscard]] constexpr int armOf(int marker) { return marker / kNumColours; }
[[nodiscard]] constexpr int colourOf(int marker) { return marker % kNumColours; }
// The marker of the same colour on the other arm.
[[nodiscard]] constexpr int twinOf(int marker) { return markerOf(1 - armOf(marker), colourOf(marker)); }

// How a value was obtained this frame.
enum class TrackStatus : uint8_t {
	kMissing = 0,     // no estimate
	kPredicted = 1,   // seen by neither camera; extrapolated for a short time
	kSingleView = 2,  // one camera's ray against the bone-length sphere
	kMeasured = 3,    // triangulated from both views
};

// Unit quaternion (w, x, y, z), Hamilton convention, q1_30.
struct QuatQ30 {
	int32_t w = kOneQ30;
	int32_t x = 0;
	int32_t y = 0;
	int32_t z = 0;
};

struct MarkerEstimate {
	Vec3Mm posMmQ16;                 // world mm, q15_16
	TrackStatus status = TrackStatus::kMissing;
	int32_t reprojErrPxQ16 = 0;     // mean reprojection error of a measured marker, px q15_16
	// The depth along the camera ray comes from the track, not this frame's views: predicted
	// markers, and single views at grazing incidence on their bone sphere.
	bool depthFromTrack = false;
	// Estimated 3D error of posMmQ16, mm q15_16 (tracker_confidence.hpp): an upper bound the
	// true error stays below for about 95 % of seen markers. 0 when missing.
	int32_t errMmQ16 = 0;
};

// A seen marker whose estimated error exceeds this is not trusted as a measurement: the
// estimate flags a doubtful locator (rim and centroid disagreeing on a whole blob, a fragment
// whose depth is ambiguous, a grazing bone sphere), where a wrong position is likelier than
// a slightly inaccurate one.
inline constexpr int32_t kTrustedErrMmQ16 = 40 << 16;

// Seen in this frame, position and depth, and trusted: what the poses CSV reports as ok = 1.
[[nodiscard]] constexpr bool seenThisFrame(const MarkerEstimate &m)
{
	return (m.status == TrackStatus::kMeasured || m.status == TrackStatus::kSingleView) && !m.depthFromTrack &&
	       m.errMmQ16 <= kTrustedErrMmQ16;
}

struct JointEstimate {
	QuatQ30 q;
	TrackStatus status = TrackStatus::kMissing;  // the weaker status of the joint's two markers
};

struct PoseFrame {
	uint32_t frame = 0;
	uint64_t tUs = 0;
	MarkerEstimate markers[kNumMarkers];
	JointEstimate joints[kNumJoints];
};

} // namespace mocapi::dsp
