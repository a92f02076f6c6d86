#pragma once
// Stage 2, the ball model: how a marker ball at a 3D point would look in each view, judged
// against this frame's blobs.
// In: the cameras, the config (marker radii, area ratio bounds, rim tolerance), ViewBlobs
// (stage 1) and the body model's learned segmentation scales (area and radius per colour).
// Out: per question, a verdict (blob bits and area ratio, rim fit, outline score) or a circle
// centre fitted at a known radius. Owns nothing: a view of the façade's state, built per frame.
#include <cstdint>

#include "dsp/tracker.hpp"

namespace mocapi::dsp::trk {

class BallModel {
public:
	BallModel(const CameraQ *cams, const TrackerConfig &cfg, const ViewBlobs &views, const BodyModel &body)
		: cam_(cams), cfg_(cfg), views_(views), body_(body)
	{
	}

	[[nodiscard]] const CameraQ &cam(int view) const { return cam_[view]; }
	[[nodiscard]] const TrackerConfig &cfg() const { return cfg_; }
	[[nodiscard]] const ViewBlobs &views() const { return views_; }
	[[nodiscard]] const BodyModel &body() const { return body_; }
	// Every question names its blob by a BlobRef (tracker_state.hpp).
	[[nodiscard]] const Blob &blob(BlobRef r) const { return *views_.blob[r.view][r.colour][r.index]; }

	// TrackBlobBits of the blob at a ball's depth p: shape bits, plus small/large by area against
	// pi r^2 times the learned scale and by bbox sides against the expected diameter. Writes
	// the raw area / (pi r^2), q16.
	[[nodiscard]] uint8_t judgeBlob(BlobRef r, const Vec3Mm &p, int32_t *ratioQ16) const;
	// The blob's fitted rim has the radius a ball at p would show (within rimRadiusTol).
	[[nodiscard]] bool rimFits(BlobRef r, const Vec3Mm &p) const;
	// How well a ball at p explains the blob's outline (see the definition); -1: not at all.
	[[nodiscard]] int outlineScore(BlobRef r, const Vec3Mm &p, int32_t tolQ16, int32_t scaleQ16) const;
	// The least outlineScore that counts as agreement.
	[[nodiscard]] int outlineAgreement(BlobRef r) const;
	// Centre of a circle of radius rs (px q16) through the blob's outline points near it.
	[[nodiscard]] bool fixedRadiusCentre(BlobRef r, int64_t rsQ16, int32_t u0, int32_t v0,
					     int32_t otherU, int32_t otherV, int64_t otherRsQ16, int32_t *uOut,
					     int32_t *vOut) const;

private:
	const CameraQ *cam_;
	const TrackerConfig &cfg_;
	const ViewBlobs &views_;
	const BodyModel &body_;
};

} // namespace mocapi::dsp::trk
