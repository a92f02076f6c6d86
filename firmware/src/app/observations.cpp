// collectObservations (observations.hpp): the take through the same pipeline as
// replay; per frame, the blob centroids the tracker used for each marker it measured
// from both views.
#include "app/observations.hpp"

#include "app/pipeline.hpp"

namespace mocapi::fw {

namespace {

constexpr uint8_t kBlobDoubtful =
    dsp::kBlobSmall | dsp::kBlobLarge | dsp::kBlobElongated | dsp::kBlobBorder;

} // namespace

bool collectObservations(const std::string &takeDir, const Calibration &calib,
			 std::vector<MarkerObservationFrame> *frames, std::string *err)
{
	TakeInputs in;
	in.dir = takeDir;
	TakeSession s;
	if (!openTakeSession(in, &calib, &s, err))
		return false;
	frames->clear();
	const FrameCallback collect = [frames](const FrameContext &ctx, std::string *) {
		MarkerObservationFrame f;
		const dsp::TrackerDebug &dbg = ctx.pipeline->tracker().debug();
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			if (ctx.pose->markers[m].status != dsp::TrackStatus::kMeasured)
				continue;
			const int colour = m % dsp::kNumColours; // l_shoulder l_elbow l_hand r_...
			bool ok = true;
			Pixel px[2];
			for (int v = 0; v < 2 && ok; ++v) {
				const int b = dbg.blob[v][m];
				if (b < 0 || b >= ctx.detect[v]->cls[colour].count ||
				    (dbg.blobBits[v][colour][b] & kBlobDoubtful)) {
					ok = false;
					break;
				}
				const dsp::Blob &blob = ctx.detect[v]->cls[colour].blob[b];
				px[v] = {blob.cxQ16 / 65536.0, blob.cyQ16 / 65536.0};
			}
			if (!ok)
				continue;
			f.valid[m] = true;
			f.left[m] = px[0];
			f.right[m] = px[1];
		}
		frames->push_back(f);
		return true;
	};
	RunStats stats;
	return runTake(&s, {collect}, &stats, err);
}

} // namespace mocapi::fw
