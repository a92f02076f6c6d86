#include <cinttypes>
#include <cstdio>

#include "app/dsp_config.hpp"
#include "app/replay.hpp"
#include "hal/clock.hpp"
#include "take/convert.hpp"
#include "take/poses_csv.hpp"

namespace mocapi::fw {

namespace {

// Repeats `pass` (one run over all frames) until minTimeNs and minPasses are both
// reached; returns the fastest pass's time per frame (the least disturbed figure).
template <typename Pass> uint64_t timePerFrame(const BenchOptions &opt, size_t frames, Pass pass)
{
	uint64_t best = UINT64_MAX, total = 0;
	for (int n = 0; n < opt.minPasses || total < opt.minTimeNs; ++n) {
		const uint64_t t0 = hal::monotonicNs();
		pass();
		const uint64_t dt = hal::monotonicNs() - t0;
		total += dt;
		if (dt < best)
			best = dt;
		if (n > 100000)
			break;
	}
	return best / frames;
}

const char *layoutName(dsp::PixelFormat f)
{
	switch (f) {
	case dsp::PixelFormat::kYuyv:
		return "yuyv";
	case dsp::PixelFormat::kI422:
		return "i422";
	case dsp::PixelFormat::kNv12:
		return "nv12";
	case dsp::PixelFormat::kI420:
		return "i420";
	default:
		return "other";
	}
}

} // namespace

int runBench(const BenchOptions &opt, std::FILE *out, std::string *err)
{
	TakeSession s;
	if (!openTakeSession(opt.inputs, nullptr, &s, err, &opt.layout))
		return 1;

	// Load and re-lay out the frames once; the timed loops only read memory.
	std::vector<std::vector<uint8_t>> buf[2];
	std::vector<uint64_t> times;
	for (;;) {
		if (opt.maxFrames > 0 && int(times.size()) >= opt.maxFrames)
			break;
		dsp::ImageView v[2];
		uint64_t tUs = 0;
		const StereoReader::Result r = s.reader.next(&v[0], &v[1], &tUs, err);
		if (r == StereoReader::Result::kError)
			return 1;
		if (r == StereoReader::Result::kEnd)
			break;
		for (int i = 0; i < 2; ++i) {
			buf[i].emplace_back();
			dsp::ImageView dummy;
			convertFrame(v[i], opt.layout, &buf[i].back(), &dummy);
		}
		times.push_back(tUs);
	}
	const size_t n = times.size();
	if (n == 0) {
		*err = opt.inputs.dir + ": no frames to benchmark";
		return 1;
	}
	const int w = s.reader.width(), h = s.reader.height();
	std::vector<dsp::ImageView> views[2];
	for (int i = 0; i < 2; ++i)
		for (const auto &b : buf[i])
			views[i].push_back(tightView(opt.layout, b.data(), w, h));

	Pipeline &p = *s.pipeline;
	dsp::Status sink;
	uint64_t detectNs = 0, pipelineNs = 0, pipeline2Ns = 0;
	if (opt.detect)
		detectNs = timePerFrame(opt, 2 * n, [&] {
			for (size_t k = 0; k < n; ++k)
				sink |= p.detect(0, views[0][k]) | p.detect(1, views[1][k]);
		});
	dsp::PoseFrame pose;
	auto pipelinePass = [&] {
		p.resetTracking();
		for (size_t k = 0; k < n; ++k)
			sink |= p.process(views[0][k], views[1][k], times[k], &pose);
	};
	// One untimed pass's poses CSV, to check that two threads give the same bytes.
	auto posesOfOnePass = [&] {
		std::string csv;
		p.resetTracking();
		for (size_t k = 0; k < n; ++k) {
			sink |= p.process(views[0][k], views[1][k], times[k], &pose);
			appendPosesCsvRow(&csv, pose);
		}
		return csv;
	};
	bool same = true;
	if (opt.pipeline)
		pipelineNs = timePerFrame(opt, n, pipelinePass);
	if (opt.twoThreads) {
		const std::string one = posesOfOnePass();
		if (!p.useTwoThreads(true, err))
			return 1;
		pipeline2Ns = timePerFrame(opt, n, pipelinePass);
		same = posesOfOnePass() == one;
		(void)p.useTwoThreads(false, err);
	}
	std::fprintf(out, "frames: %zu of %dx%d, layout %s, single thread\n", n, w, h,
		     layoutName(opt.layout));
	std::fprintf(out, "detect: one camera frame (classify, open/close, label), %s kernel\n",
		     simdLevelName(simdLevelForThisCpu()));
	std::fprintf(out, "pipeline: both cameras' detection + tracker (one stereo frame)\n");
	const size_t state = p.stateBytes();
	const size_t mib100 = (state * 100 + (size_t{1} << 19)) >> 20;  // MiB in hundredths, rounded
	std::fprintf(out,
		     "state: %zu bytes (%zu.%02zu MiB) kept while tracking, both cameras; learning adds %zu\n",
		     state, mib100 / 100, mib100 % 100, 2 * dsp::backgroundLearnBytes(w, h));
	if (sink.errors & dsp::kErrInput) {
		*err = "detector rejected the frames (internal layout error)";
		return 1;
	}
	if (pipelineNs > 0)
		std::fprintf(out, "pipeline rate: %" PRIu64 " frames/s\n",
			     uint64_t(1000000000) / pipelineNs);
	if (opt.twoThreads) {
		// Speedup in hundredths, integer arithmetic.
		const uint64_t x100 = pipeline2Ns > 0 ? (pipelineNs * 100 + pipeline2Ns / 2) / pipeline2Ns : 0;
		std::fprintf(out,
			     "two threads: %" PRIu64 " ns pipeline (detection on a pair of worker threads), "
			     "%" PRIu64 ".%02" PRIu64 "x the single thread, poses %s\n",
			     pipeline2Ns, x100 / 100, x100 % 100, same ? "identical" : "DIFFER");
		if (!same) {
			*err = "two-thread pipeline output differs from the single-thread run";
			return 1;
		}
	}
	std::fprintf(out, "per-frame: %" PRIu64 " ns detect, %" PRIu64 " ns pipeline\n", detectNs,
		     pipelineNs);
	return 0;
}

} // namespace mocapi::fw
