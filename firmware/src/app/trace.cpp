#include "app/trace.hpp"

#include <cinttypes>

#include "take/poses_csv.hpp"

namespace mocapi::fw {

namespace {

const char *verdictName(dsp::PairVerdict v)
{
	switch (v) {
	case dsp::PairVerdict::kAbsent: return "absent";
	case dsp::PairVerdict::kOk: return "ok";
	case dsp::PairVerdict::kPartial: return "partial";
	case dsp::PairVerdict::kNoPoint: return "no-point";
	case dsp::PairVerdict::kGap: return "gap";
	case dsp::PairVerdict::kVolume: return "volume";
	case dsp::PairVerdict::kBlobShape: return "shape";
	case dsp::PairVerdict::kReproj: return "reproj";
	}
	return "?";
}

const char *statusName(dsp::TrackStatus s)
{
	switch (s) {
	case dsp::TrackStatus::kMissing: return "missing";
	case dsp::TrackStatus::kPredicted: return "predicted";
	case dsp::TrackStatus::kSingleView: return "single";
	case dsp::TrackStatus::kMeasured: return "measured";
	}
	return "?";
}

std::string q16(int64_t v, int decimals = 2)
{
	std::string s;
	appendFixed(&s, v, 16, decimals);
	return s;
}

} // namespace

FrameCallback traceWriter(std::FILE *out)
{
	return [out](const FrameContext &ctx, std::string *e) {
		const dsp::TrackerDebug &dbg = ctx.pipeline->tracker().debug();
		std::fprintf(out, "frame %u t_us %" PRIu64 "\n", ctx.index, ctx.tUs);
		for (int v = 0; v < 2; ++v) {
			const dsp::DetectResult &d = *ctx.detect[v];
			if (!d.status.clean())
				std::fprintf(out, " view %d errors 0x%x warnings 0x%x\n", v, unsigned(d.status.errors),
					     unsigned(d.status.warnings));
			for (int c = 0; c < d.numClasses && c < dsp::kNumColours; ++c) {
				for (int b = 0; b < d.cls[c].count; ++b) {
					const dsp::Blob &bl = d.cls[c].blob[b];
					std::fprintf(out,
						     " view %d colour %d: blob %d %s %s area %u bbox %d,%d-%d,%d "
						     "bits 0x%02x ratio %s rim %s %s %s rms %s in %u/%u oct 0x%02x\n",
						     v, c, b, q16(bl.cxQ16).c_str(), q16(bl.cyQ16).c_str(),
						     unsigned(bl.area), bl.x0, bl.y0, bl.x1, bl.y1,
						     unsigned(dbg.blobBits[v][c][b]),
						     q16(dbg.areaRatioQ16[v][c][b]).c_str(), q16(bl.rim.cxQ16).c_str(),
						     q16(bl.rim.cyQ16).c_str(), q16(bl.rim.rQ16).c_str(),
						     q16(bl.rim.rmsQ16).c_str(), unsigned(bl.rim.inliers),
						     unsigned(bl.rim.points), unsigned(bl.rim.octants));
				}
			}
		}
		for (int c = 0; c < dsp::kNumColours; ++c)
			for (int i = 0; i < dsp::kBlobsPerClass; ++i)
				for (int j = 0; j < dsp::kBlobsPerClass; ++j)
					if (dbg.pair[c][i][j] != dsp::PairVerdict::kAbsent)
						std::fprintf(out, " pair %d %d %d %s gap %s\n", c, i, j,
							     verdictName(dbg.pair[c][i][j]),
							     q16(dbg.pairGapMmQ16[c][i][j], 1).c_str());
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			const dsp::MarkerEstimate &me = ctx.pose->markers[m];
			std::fprintf(out, " marker %s %s %s %s %s blobs %d %d err %s%s%s\n", dsp::kMarkerNames[m],
				     statusName(me.status), q16(me.posMmQ16.x, 1).c_str(),
				     q16(me.posMmQ16.y, 1).c_str(), q16(me.posMmQ16.z, 1).c_str(),
				     dbg.blob[0][m], dbg.blob[1][m], q16(me.errMmQ16, 1).c_str(),
				     me.depthFromTrack ? " depth-from-track" : "", dbg.partial[m] ? " partial" : "");
		}
		if (std::ferror(out)) {
			*e = "trace: write error";
			return false;
		}
		return true;
	};
}

} // namespace mocapi::fw
