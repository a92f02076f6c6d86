// Tracks and filtering (tracker_tracks.hpp).
#include "tracker_tracks.hpp"

#include "dsp/vec.hpp"
#include "tracker_body.hpp"
#include "tracker_common.hpp"

namespace mocapi::dsp::trk {

namespace {

constexpr int32_t kTrackSlowMmPerSQ16 = 150 << 16;  // mm/s: a track this slow predicts its depth well

} // namespace

void resetTracks(const OneEuroParamsQ &params, Tracks *tracks)
{
	for (int m = 0; m < kNumMarkers; ++m) {
		tracks->track[m] = Track{};
		tracks->euro[m].configure(params);
		tracks->euro[m].reset();
	}
}

void predict(const TrackerConfig &cfg, uint64_t tUs, Tracks *tracks, Predictions *pred)
{
	// Predictions: constant velocity, damped beyond dampUs since the last sighting.
	for (int m = 0; m < kNumMarkers; ++m) {
		Track &tr = tracks->track[m];
		pred->has[m] = false;
		if (!tr.alive || tUs < tr.seenUs || tUs - tr.seenUs > cfg.predictUs) {
			tr.alive = false;
			continue;
		}
		// A prediction as uncertain as the gate it names markers by (its error at no age plus
		// speed times the time since the track's last own depth, as the confidence estimates
		// it) names nothing: fast hands coast off within a few frames, and a drifted
		// prediction would hold its marker off both balls while its twin, lost, takes the
		// wrong one. The track is lost instead: the anchor's identity and reach rules apply.
		pred->errMmQ16[m] = kPredBaseMmQ16;
		if (tr.anchored && tUs > tr.anchorUs) {
			const uint64_t since = tUs - tr.anchorUs;
			const int64_t age = static_cast<int64_t>(since < uint64_t{1} << 32 ? since : uint64_t{1} << 32);
			const int64_t err = kPredBaseMmQ16 + dist3(tr.velMmPerSQ16, Vec3Mm{}) * age / kUsPerS;
			if (err > cfg.predGateMmQ16) {
				tr.alive = false;
				continue;
			}
			pred->errMmQ16[m] = static_cast<int32_t>(err);
		}
		int64_t dt = static_cast<int64_t>(tUs - tr.seenUs);
		const int64_t tau = cfg.dampUs > 0 ? cfg.dampUs : 1;
		if (dt > tau)
			dt = tau + (dt - tau) * tau / dt;  // tends to 2 tau: the marker slows to a stop
		pred->posMmQ16[m] = tr.posMmQ16;
		if (tr.hasVel) {
			pred->posMmQ16[m] = {sat32(tr.posMmQ16.x + int64_t{tr.velMmPerSQ16.x} * dt / kUsPerS),
					     sat32(tr.posMmQ16.y + int64_t{tr.velMmPerSQ16.y} * dt / kUsPerS),
					     sat32(tr.posMmQ16.z + int64_t{tr.velMmPerSQ16.z} * dt / kUsPerS)};
		}
		pred->has[m] = true;
	}
}

void updateIdentity(const TrackerConfig &cfg, const BodyModel &body, const Observations &obs, const Assignment &asg,
		    const Predictions &pred, Tracks *tracks)
{
	constexpr int32_t kApartMmQ16 = 100 << 16;  // a twin this far off holds another ball
	bool weak[kNumMarkers] = {};
	for (int m = 0; m < kNumMarkers; ++m) {
		const Track &tr = tracks->track[m];
		const int c = colourOf(m);
		const int twin = twinOf(m);
		if (c == 0)
			continue;  // shoulders never cross the midline: their side names them
		if (asg.best[m].status == TrackStatus::kMissing) {
			// Unexplained this frame but still predicted: the doubt stays with the track until
			// something confirms it (a frame of prediction is no evidence either way).
			weak[m] = pred.has[m] && tr.identityWeak;
			continue;
		}
		// Taken up without a prediction: named by the anchor, chain or midline alone, unless
		// the twin's own track holds it off (predicted and, for a hand, sure of its own ball:
		// hands cross the midline and trade balls; elbows stay on their shoulder's side).
		const Track &tw = tracks->track[twin];
		const bool twinUnsure = !pred.has[twin] || (c == kNumColours - 1 && tw.identityWeak);
		weak[m] = pred.has[m] ? tr.identityWeak : tw.anchored && twinUnsure;
		// Hands crossing: a ball within the twin's own prediction error of the twin's
		// prediction is explained by either track, and the hand that took it may hold its
		// twin's.
		if (c == kNumColours - 1 && pred.has[twin] &&
		    int64_t{dist3(asg.best[m].pMmQ16, pred.posMmQ16[twin])} <= pred.errMmQ16[twin])
			weak[m] = true;
	}
	for (int m = 0; m < kNumMarkers; ++m) {
		if (!weak[m] || asg.best[m].status == TrackStatus::kMissing)
			continue;
		const int c = colourOf(m);
		const int twin = twinOf(m);
		const Cand &cd = asg.best[m];
		const Cand &parent = asg.best[m - 1];
		const int bone = boneOf(m);
		// Only a stereo point confirms by the bone: a single view is placed on its parent's
		// bone sphere, so it has the learned length whichever ball it holds.
		const bool ownDepth = obs.obs[c][asg.obs[m]].kind == kObsStereo;
		if (ownDepth && parent.status == TrackStatus::kMeasured && !weak[m - 1] && body.bones[bone].learned) {
			const int64_t dev = abs64(int64_t{dist3(cd.pMmQ16, parent.pMmQ16)} - body.bones[bone].valueQ16);
			if (dev <= boneTol(body, cfg, bone))
				weak[m] = false;
		}
		const Cand &tw = asg.best[twin];
		if (c > 0 && tw.status == TrackStatus::kMeasured && !weak[twin] && dist3(tw.pMmQ16, cd.pMmQ16) > kApartMmQ16)
			weak[m] = false;
	}
	for (int m = 0; m < kNumMarkers; ++m)
		tracks->track[m].identityWeak = weak[m];
}

void updateTracks(const Assignment &asg, const Predictions &pred, uint64_t tUs, Tracks *tracks, PoseFrame *out)
{
	for (int m = 0; m < kNumMarkers; ++m) {
		const Cand &cd = asg.best[m];
		Track &tr = tracks->track[m];
		MarkerEstimate &me = out->markers[m];
		if (cd.status != TrackStatus::kMissing) {
			if (cd.rayOnly) {
				// Keep the velocity: a ray-only point has no depth information of its own.
			} else if (tr.alive && tUs > tr.seenUs) {
				const int64_t dt = static_cast<int64_t>(tUs - tr.seenUs);
				const Vec3Mm vn = {
					sat32(clampDiff(int64_t{cd.pMmQ16.x} - tr.posMmQ16.x) * kUsPerS / dt),
					sat32(clampDiff(int64_t{cd.pMmQ16.y} - tr.posMmQ16.y) * kUsPerS / dt),
					sat32(clampDiff(int64_t{cd.pMmQ16.z} - tr.posMmQ16.z) * kUsPerS / dt)};
				if (tr.hasVel) {
					tr.velMmPerSQ16 = {sat32((int64_t{tr.velMmPerSQ16.x} + vn.x) / 2),
							   sat32((int64_t{tr.velMmPerSQ16.y} + vn.y) / 2),
							   sat32((int64_t{tr.velMmPerSQ16.z} + vn.z) / 2)};
				} else {
					tr.velMmPerSQ16 = vn;
				}
				tr.hasVel = true;
			} else if (!tr.alive) {
				tr.hasVel = false;
				tr.velMmPerSQ16 = {};
				tracks->euro[m].reset();  // re-acquired after missing
			}
			tr.alive = true;
			tr.posMmQ16 = cd.pMmQ16;
			tr.seenUs = tUs;
			if (!cd.rayOnly) {
				tr.anchorUs = tUs;
				tr.anchorMmQ16 = cd.pMmQ16;
				tr.anchored = true;
			}
			me.posMmQ16 = tracks->euro[m].filter(cd.pMmQ16, tUs);
			// A point whose depth is the prediction's alone (no bone sphere) is predicted.
			me.status = cd.depthPredicted ? TrackStatus::kPredicted : cd.status;
			// A single view at grazing incidence on its bone sphere takes its depth partly from
			// the prediction: trusted as seen only while the track moves slowly (a seated
			// actor's shoulders), where the predicted depth cannot have drifted. A fragment's
			// depth is its outline's: it stays measured.
			const bool slow = tr.hasVel && dist3(tr.velMmPerSQ16, Vec3Mm{}) <= kTrackSlowMmPerSQ16;
			me.depthFromTrack = me.status != TrackStatus::kMeasured && cd.rayOnly && !slow;
			me.reprojErrPxQ16 = cd.reprojPxQ16;
		} else if (pred.has[m]) {
			me.posMmQ16 = pred.posMmQ16[m];
			me.status = TrackStatus::kPredicted;
			me.depthFromTrack = true;
			me.reprojErrPxQ16 = 0;
		} else {
			tr.alive = false;
			me.posMmQ16 = {};
			me.status = TrackStatus::kMissing;
			me.depthFromTrack = false;
			me.reprojErrPxQ16 = 0;
		}
		tr.last = me.status;
	}
}

} // namespace mocapi::dsp::trk
