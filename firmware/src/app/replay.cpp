#include "app/replay.hpp"
#include "app/trace.hpp"

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "calib/sanity.hpp"
#include "hal/clock.hpp"
#include "hal/files.hpp"
#include "hal/terminal.hpp"
#include "io/input_file.hpp"
#include "io/output_guard.hpp"
#include "live/core.hpp"
#include "pictures/plot.hpp"
#include "score/score.hpp"
#include "take/bvh_writer.hpp"
#include "take/poses_csv.hpp"
#ifdef MOCAPI_HAVE_PNG
#include "pictures/overlay.hpp"
#endif

namespace mocapi::fw {

std::string formatQ16(int64_t q16, int decimals)
{
	std::string s;
	appendFixed(&s, q16, 16, decimals);
	return s;
}

namespace {

FrameCallback progressBar(int64_t expected)
{
	return [expected](const FrameContext &ctx, std::string *) {
		const uint64_t done = uint64_t(ctx.index) + 1;
		if (done % 8 != 0 && int64_t(done) != expected)
			return true;
		if (expected > 0) {
			const int width = 40;
			const int fill = int(int64_t(done) * width / expected);
			std::fprintf(stderr, "\r[%.*s%*s] %" PRIu64 "/%" PRId64, fill,
				     "========================================", width - fill, "",
				     done, expected);
		} else {
			std::fprintf(stderr, "\rframe %" PRIu64, done);
		}
		std::fflush(stderr);
		return true;
	};
}

#ifdef MOCAPI_HAVE_PNG
FrameCallback overlayWriter(const std::string &dir, unsigned every, RunOutputs *outs)
{
	return [dir, every, outs](const FrameContext &ctx, std::string *err) {
		if (ctx.index % every != 0)
			return true;
		OverlayView ov[2];
		for (int v = 0; v < 2; ++v) {
			ov[v].image = ctx.view[v];
			ov[v].blobs = ctx.detect[v];
			for (int m = 0; m < dsp::kNumMarkers; ++m) {
				const dsp::MarkerEstimate &e = ctx.pose->markers[m];
				int32_t u = 0, w = 0;
				if (e.status == dsp::TrackStatus::kMissing ||
				    !dsp::projectPoint(ctx.pipeline->camera(v), e.posMmQ16, &u, &w))
					continue;
				ov[v].markers[m] = {u / 65536.0, w / 65536.0, e.status};
			}
		}
		char name[32];
		std::snprintf(name, sizeof(name), "/frame_%06u.png", unsigned(ctx.index));
		std::string tmp;
		return outs->add(dir + name, &tmp, err, "--overlay") &&
		       writeOverlayPng(tmp, ov[0], ov[1], err);
	};
}
#endif

} // namespace

int runReplay(const ReplayOptions &opt, std::FILE *summary, std::string *err)
{
	const std::string csvPath =
	    opt.csvPath.empty() ? opt.inputs.dir + "/poses.csv" : opt.csvPath;
	// Every output goes to a temporary and is renamed only when the whole run succeeded;
	// none may name an input (io/output_guard.hpp).
	RunOutputs outs;
	for (const std::string &f : opt.inputs.files())
		outs.protect(f);
	if (!opt.inputs.dir.empty() && !checkTakeDir(opt.inputs.dir, err))
		return 1;
	std::string csvTmp, plotTmp;
	if (!outs.add(csvPath, &csvTmp, err, opt.csvPath.empty() ? "" : "--csv"))
		return 1;
	std::FILE *csv = std::fopen(csvTmp.c_str(), "wb");
	if (!csv) {
		*err = csvTmp + ": cannot write";
		return 1;
	}
	std::unique_ptr<std::FILE, int (*)(std::FILE *)> csvClose(csv, std::fclose);
	if (!opt.plotPath.empty() && !outs.add(opt.plotPath, &plotTmp, err, "--plot"))
		return 1;
	std::string bvhTmp;
	if (!opt.bvhPath.empty() && !outs.add(opt.bvhPath, &bvhTmp, err, "--bvh"))
		return 1;
	std::FILE *traceFile = nullptr;
	if (!opt.tracePath.empty() && !(traceFile = outs.openFile(opt.tracePath, err, "--trace")))
		return 1;
	if (!opt.overlayDir.empty()) {
#ifdef MOCAPI_HAVE_PNG
		if (!outs.addDirectory(opt.overlayDir, err, "--overlay"))
			return 1;
#else
		*err = "--overlay: this build has no libpng";
		return 2;
#endif
	}
	if (hal::FileInfo l = hal::fileInfo(opt.inputs.leftPath()),
	    r = hal::fileInfo(opt.inputs.rightPath());
	    l.kind == hal::FileKind::kRegular && l.device == r.device && l.inode == r.inode)
		printWarning(opt.inputs.rightPath() + ": the right view is the same file as the left (" +
			     opt.inputs.leftPath() + "): nothing can be triangulated");

	TakeSession s;
	if (!openTakeSession(opt.inputs, nullptr, &s, err))
		return 1;
	if (const std::string w = swappedCamerasWarning(s.calib, opt.inputs.calibPath()); !w.empty())
		printWarning(w);

	std::vector<FrameCallback> callbacks;
	std::string rows = posesCsvHeader();
	callbacks.push_back([&](const FrameContext &ctx, std::string *e) {
		appendPosesCsvRow(&rows, *ctx.pose);
		if (rows.size() < (1u << 20))
			return true;
		const bool ok = std::fwrite(rows.data(), 1, rows.size(), csv) == rows.size();
		rows.clear();
		if (!ok)
			*e = csvPath + ": write failed";
		return ok;
	});
#ifdef MOCAPI_HAVE_PNG
	if (!opt.overlayDir.empty())
		callbacks.push_back(
		    overlayWriter(opt.overlayDir, opt.overlayEvery ? opt.overlayEvery : 1, &outs));
#endif
	if (traceFile)
		callbacks.push_back(traceWriter(traceFile));
	BvhWriter bvh;
	if (!opt.bvhPath.empty())
		callbacks.push_back([&bvh](const FrameContext &ctx, std::string *) {
			bvh.add(*ctx.pose);
			return true;
		});
	// Pose packets: flags tracking | calibrated | background (a take session always has its
	// calibration and its learned background).
	wire::PoseOutputs outputs;
	wire::OutputOptions wireOpt = opt.wire;
	wireOpt.vmcBody.leftSign = s.config.leftSign;
	for (int i = 0; i < 3; ++i)
		wireOpt.vmcBody.rest[i] = s.config.rest[i];
	if (!wireOpt.capturePath.empty() &&
	    !outs.add(wireOpt.capturePath, &wireOpt.captureFile, err, "--capture"))
		return 1;
	if (!outputs.open(wireOpt, err))
		return 2;
	const bool realtime = opt.rate == ReplayOptions::Rate::kRealtime ||
			      (opt.rate == ReplayOptions::Rate::kDefault && outputs.sends());
	uint64_t wallT0 = 0, takeT0 = 0;
	// Realtime: each pair waits for its capture time on the wall clock before the pipeline
	// sees it, as a camera delivers it.
	PaceFn pace;
	if (outputs.any() && realtime)
		pace = [&](uint32_t index, uint64_t tUs) {
			if (index == 0) {
				wallT0 = hal::monotonicNs();
				takeT0 = tUs;
			} else if (tUs > takeT0) {
				hal::sleepUntilNs(wallT0 + (tUs - takeT0) * 1000u);
			}
		};
	// Capture-to-packet latency as the daemon reports it: from the pair ready for the
	// pipeline (its capture instant in replay) to its packet written.
	LatencyHistogram latency;
	if (outputs.any()) {
		callbacks.push_back([&](const FrameContext &ctx, std::string *e) {
			if (!outputs.sendPose(*ctx.pose,
					      MC_FLAG_TRACKING | MC_FLAG_CALIBRATED | MC_FLAG_BACKGROUND,
					      hal::monotonicNs())) {
				*e = "--capture: write failed";
				return false;
			}
			const uint64_t sent = hal::monotonicNs();
			latency.add(sent > ctx.readyNs ? sent - ctx.readyNs : 0);
			return true;
		});
	}
	const bool bar = opt.progress && hal::isTerminal(2);
	if (bar)
		callbacks.push_back(progressBar(s.reader.expectedFrames()));
	for (const FrameCallback &cb : opt.callbacks)
		callbacks.push_back(cb);

	RunStats st;
	const bool ok = runTake(&s, callbacks, &st, err, pace);
	if (bar)
		std::fputs("\n", stderr);
	if (!ok)
		return 1; // RunOutputs' destructor removes the temporaries: old outputs stay
	if (st.frames == 0) {
		*err = opt.inputs.leftPath() + " and " + opt.inputs.rightPath() +
		       " hold no frames (only a header): nothing to replay, outputs left unchanged";
		return 1;
	}
	const bool written = std::fwrite(rows.data(), 1, rows.size(), csv) == rows.size();
	if (!written || std::fclose(csvClose.release()) != 0) {
		*err = csvPath + ": write failed";
		return 1;
	}
	if (!outputs.finish(2'000'000'000u, err))
		return 1;
	if (!opt.bvhPath.empty()) {
		std::string text;
		if (!bvh.write(bvhBody(s.config.leftSign, s.config.rest, s.pipeline->tracker()),
			       &text) ||
		    !writeText(bvhTmp, text, err))
			return 1;
	}

	// With ground truth beside the take (synthesized takes), score the run and give the
	// plot its error panel.
	CsvTable poses, truth;
	ScoreOptions scoreOpt;
	ScoreReport score;
	const std::string truthPath = opt.inputs.dir + "/truth.csv";
	const bool haveTruth = !opt.inputs.dir.empty() && std::filesystem::exists(truthPath);
	if (haveTruth || !opt.plotPath.empty()) {
		if (!poses.load(csvTmp, err))
			return 1;
	}
	if (haveTruth) {
		if (!truth.load(truthPath, err))
			return 1;
		if (!scoreTake(truth, poses, scoreOpt, &score, err)) {
			*err = truthPath + " against " + csvPath + ": " + *err;
			return 1;
		}
	}
	if (!opt.plotPath.empty() &&
	    !writeTrajectorySvg(plotTmp, poses, haveTruth ? &truth : nullptr,
				haveTruth ? &score : nullptr, err))
		return 1;
	if (!outs.commit(err))
		return 1;

	const uint64_t markerSlots = st.frames * dsp::kNumMarkers;
	const uint64_t fpsMilli = st.processNs ? st.frames * 1000000000000ull / st.processNs : 0;
	const uint64_t wallMilli = st.elapsedNs ? st.frames * 1000000000000ull / st.elapsedNs : 0;
	const int64_t meanQ16 =
	    st.markersMeasured ? st.reprojSumQ16 / int64_t(st.markersMeasured) : 0;
	std::fprintf(summary, "frames: %" PRIu64 "\n", st.frames);
	std::fprintf(summary,
		     "fps: %" PRIu64 ".%01" PRIu64 " (pipeline, single thread; %" PRIu64
		     ".%01" PRIu64 " with reading and output)\n",
		     fpsMilli / 1000, (fpsMilli % 1000) / 100, wallMilli / 1000,
		     (wallMilli % 1000) / 100);
	std::fprintf(summary,
		     "markers measured: %" PRIu64 " of %" PRIu64 " (%" PRIu64 ".%01" PRIu64
		     " %%)\n",
		     st.markersMeasured, markerSlots,
		     markerSlots ? st.markersMeasured * 100 / markerSlots : 0,
		     markerSlots ? (st.markersMeasured * 1000 / markerSlots) % 10 : 0);
	std::fprintf(summary, "reprojection error: mean %s px, worst %s px\n",
		     formatQ16(meanQ16, 2).c_str(), formatQ16(st.reprojWorstQ16, 2).c_str());
	if (st.status.warnings & (dsp::kWarnRunOverflow | dsp::kWarnLabelOverflow))
		std::fprintf(summary,
			     "warning: detection hit a labeller capacity in some frames\n");
	std::fprintf(summary, "poses: %s\n", csvPath.c_str());
	if (!opt.plotPath.empty())
		std::fprintf(summary, "plot: %s\n", opt.plotPath.c_str());
	if (!opt.bvhPath.empty())
		std::fprintf(summary, "bvh: %s (%zu frames)\n", opt.bvhPath.c_str(), bvh.frames());
	if (!opt.overlayDir.empty())
		std::fprintf(summary, "overlays: %s/\n", opt.overlayDir.c_str());
	std::fputs(outputs.summary().c_str(), summary);
	if (latency.count() > 0) {
		// 0.1 ms buckets (the histogram's), printed as ms with one decimal.
		const uint64_t p50 = latency.percentileNs(50) / 100000, p99 = latency.percentileNs(99) / 100000;
		std::fprintf(summary,
			     "latency: p50 %" PRIu64 ".%" PRIu64 " ms, p99 %" PRIu64 ".%" PRIu64
			     " ms (pair ready to packet written, %s)\n",
			     p50 / 10, p50 % 10, p99 / 10, p99 % 10, realtime ? "realtime" : "as fast as possible");
	}
	if (haveTruth)
		std::fputs(formatScore(score, scoreOpt).c_str(), summary);
	return 0;
}

} // namespace mocapi::fw
