// Per-view blob preparation (tracker_views.hpp).
#include "tracker_views.hpp"

#include "dsp/rim.hpp"

namespace mocapi::dsp::trk {

void prepareView(const CameraQ &cam, const TrackerConfig &cfg, int v, const DetectResult &det, ViewBlobs *out,
		 TrackerDebug *debug)
{
	for (int c = 0; c < kNumColours; ++c) {
		for (int b = 0; b < kBlobsPerClass; ++b) {
			// A view with an error has no usable blobs; warnings leave its blobs usable.
			const bool present = det.status.ok() && c < det.numClasses &&
					     b < det.cls[c].count && det.cls[c].blob[b].area > 0;
			out->blob[v][c][b] = present ? &det.cls[c].blob[b] : nullptr;
			out->shapeBits[v][c][b] = 0;
			debug->blobBits[v][c][b] = 0;
			debug->areaRatioQ16[v][c][b] = 0;
			if (!present)
				continue;
			const Blob &bl = det.cls[c].blob[b];
			out->centroidRay[v][c][b] = pixelRay(cam, bl.cxQ16, bl.cyQ16);
			const RimCircle &rim = bl.rim;
			out->useRim[v][c][b] = ((cfg.rimColourMask >> c) & 1) && rim.rQ16 > 0 &&
					       rim.rmsQ16 <= cfg.rimMaxRmsPxQ16 && rim.inliers >= kRimMinPoints &&
					       3 * rim.inliers >= rim.points &&  // a third of the outline on the circle
					       rimOctantCount(rim.octants) >= cfg.rimMinOctants;
			out->ray[v][c][b] = out->useRim[v][c][b] ? pixelRay(cam, rim.cxQ16, rim.cyQ16)
								 : out->centroidRay[v][c][b];
			const int w = bl.x1 - bl.x0 + 1;
			const int h = bl.y1 - bl.y0 + 1;
			const int lo = w < h ? w : h;
			const int hi = w < h ? h : w;
			uint8_t bits = 0;
			// Below 4 px the bbox aspect is pixel noise.
			if (lo >= 4 && (int64_t{hi} << kQ16) > int64_t{lo} * cfg.maxElongationQ16)
				bits |= kBlobElongated;
			if (bl.x0 <= 0 || bl.y0 <= 0 || bl.x1 >= cam.width - 1 || bl.y1 >= cam.height - 1)
				bits |= kBlobBorder;
			out->shapeBits[v][c][b] = bits;
			debug->blobBits[v][c][b] = bits;
		}
	}
}

} // namespace mocapi::dsp::trk
