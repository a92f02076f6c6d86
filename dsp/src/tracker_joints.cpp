// Joints (tracker_joints.hpp).
#include "tracker_joints.hpp"

#include "dsp/quat.hpp"

namespace mocapi::dsp::trk {

namespace {

TrackStatus weaker(TrackStatus a, TrackStatus b) { return a < b ? a : b; }

} // namespace

void armJointsFromMarkers(const TrackerConfig &cfg, const BodyModel &body, PoseFrame *out)
{
	// Joints: upper from shoulder->elbow, fore from elbow->hand relative to upper.
	for (int arm = 0; arm < 2; ++arm) {
		const MarkerEstimate &s = out->markers[markerOf(arm, MarkerColour::kShoulder)];
		const MarkerEstimate &e = out->markers[markerOf(arm, MarkerColour::kElbow)];
		const MarkerEstimate &h = out->markers[markerOf(arm, MarkerColour::kHand)];
		JointEstimate &up = out->joints[arm * 2];
		JointEstimate &fo = out->joints[arm * 2 + 1];
		up = JointEstimate{};
		fo = JointEstimate{};
		if (e.status == TrackStatus::kMissing)
			continue;
		up.status = weaker(s.status, e.status);
		fo.status = weaker(e.status, h.status);
		Vec3Mm sp = s.posMmQ16;
		Vec3Mm hp = h.posMmQ16;
		if (s.status == TrackStatus::kMissing) {
			// Stand-in shoulder at rest above the elbow, so fore is the world forearm rotation.
			const SampleStat &b = body.bones[arm * 2];
			const int64_t len = b.learned ? b.valueQ16 : int64_t{300} << kQ16;
			sp = {sat32(e.posMmQ16.x - roundShift(len * cfg.restQ30.x, kQ30)),
			      sat32(e.posMmQ16.y - roundShift(len * cfg.restQ30.y, kQ30)),
			      sat32(e.posMmQ16.z - roundShift(len * cfg.restQ30.z, kQ30))};
		}
		if (h.status == TrackStatus::kMissing)
			hp = {sat32(2 * int64_t{e.posMmQ16.x} - sp.x), sat32(2 * int64_t{e.posMmQ16.y} - sp.y),
			      sat32(2 * int64_t{e.posMmQ16.z} - sp.z)};
		QuatQ30 qu, qf;
		armJoints(cfg.restQ30, sp, e.posMmQ16, hp, &qu, &qf);
		if (up.status != TrackStatus::kMissing)
			up.q = qu;
		if (fo.status != TrackStatus::kMissing)
			fo.q = qf;
	}
}

} // namespace mocapi::dsp::trk
