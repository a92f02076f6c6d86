#include "app/pipeline.hpp"

#include "app/dsp_config.hpp"
#include "calib/calib_file.hpp"
#include "calib/camera_q.hpp"
#include "dsp/classify.hpp"
#include "hal/clock.hpp"
#include "io/input_file.hpp"

namespace mocapi::fw {

bool Pipeline::init(const TakeConfig &config, const Calibration &calib, int width, int height,
		    dsp::PixelFormat format, std::string *err)
{
	pair_.stop(); // its detectors are about to be re-made
	for (int v = 0; v < 2; ++v) {
		const CalibCamera &c = calib.cam[v];
		if (c.width != width || c.height != height) {
			*err = "calibration of the " + std::string(v ? "right" : "left") +
			       " camera is for " + std::to_string(c.width) + "x" +
			       std::to_string(c.height) + " images, the frames are " +
			       std::to_string(width) + "x" + std::to_string(height);
			return false;
		}
		std::string why;
		if (!makeCameraQ(c, &cam_[v], &why)) {
			*err = std::string(v ? "right" : "left") + " camera: " + why;
			return false;
		}
	}
	dsp::ClassTableQ table;
	dsp::DetectConfig dc;
	if (!makeDetectConfig(config, width, height, format, &table, &dc, err))
		return false;
	// One chroma class map (built once, ~264 KB) serves both cameras' detectors.
	chromaMap_ = std::make_unique<dsp::ChromaClassMap>();
	if (!dsp::buildChromaClassMap(table, chromaMap_.get()).ok()) {
		*err = "chroma class map could not be built";
		return false;
	}
	dc.chromaMap = chromaMap_.get();
	dc.backgroundLearnInside = false; // accumulators only while learning (addBackground)
	const size_t bytes = dsp::detectorBytes(dc);
	if (bytes == 0) {
		*err = "detector configuration rejected for " + std::to_string(width) + "x" +
		       std::to_string(height);
		return false;
	}
	for (int v = 0; v < 2; ++v) {
		mem_[v].assign(bytes, 0);
		if (!det_[v].init(dc, mem_[v].data(), bytes).ok()) {
			*err = "detector configuration rejected (check [detect] and [background] "
			       "settings)";
			return false;
		}
	}
	dsp::TrackerConfig tc = makeTrackerConfig(config);
	tc.cameras[0] = cam_[0];
	tc.cameras[1] = cam_[1];
	trackerMem_.assign(dsp::trackerBytes(tc), 0);
	if (!tracker_.init(tc, trackerMem_.data(), trackerMem_.size()).ok()) {
		*err = "tracker configuration rejected (camera image size)";
		return false;
	}
	width_ = width;
	height_ = height;
	format_ = format;
	frame_ = 0;
	return true;
}

bool Pipeline::addBackground(int view, const dsp::ImageView &frame, std::string *err)
{
	dsp::BackgroundModel &bg = det_[view].background();
	if (!bg.canLearn()) {
		// A learning starts: its accumulators, released again by finishBackground().
		const size_t bytes = dsp::backgroundLearnBytes(width_, height_);
		learnMem_[view].assign((bytes + 7) / 8, 0);
		if (!bg.attachLearning(reinterpret_cast<uint8_t *>(learnMem_[view].data()), bytes)
			 .ok()) {
			*err = std::string(view ? "right" : "left") +
			       " background: no learning memory";
			return false;
		}
	}
	if (!bg.accumulate(frame).ok()) {
		*err = std::string(view ? "right" : "left") + " background: frame " +
		       std::to_string(det_[view].background().frames()) +
		       " rejected (size mismatch or more than " +
		       std::to_string(dsp::kMaxBackgroundFrames) + " frames)";
		return false;
	}
	return true;
}

bool Pipeline::finishBackground(std::string *err)
{
	for (int v = 0; v < 2; ++v)
		if (!det_[v].background().finish().ok()) {
			*err = std::string(v ? "right" : "left") + " background: no frames";
			return false;
		}
	for (int v = 0; v < 2; ++v) {
		det_[v].background().detachLearning();
		learnMem_[v] = std::vector<uint64_t>{};
	}
	return true;
}

size_t Pipeline::stateBytes() const
{
	return mem_[0].size() + mem_[1].size() + (chromaMap_ ? sizeof(dsp::ChromaClassMap) : 0) +
	       trackerMem_.size();
}

dsp::Status Pipeline::detect(int view, const dsp::ImageView &frame)
{
	return det_[view].detect(frame, &result_[view]);
}

dsp::Status Pipeline::process(const dsp::ImageView &left, const dsp::ImageView &right, uint64_t tUs,
			      dsp::PoseFrame *out)
{
	dsp::Status status =
	    pair_.running() ? pair_.run(left, right) : detect(0, left) | detect(1, right);
	status |= tracker_.update(result_[0], result_[1], tUs, out);
	out->frame = frame_++;
	out->tUs = tUs;
	return status;
}

bool Pipeline::useTwoThreads(bool on, std::string *err)
{
	if (!on) {
		pair_.stop();
		return true;
	}
	if (pair_.running())
		return true;
	if (!pair_.start(det_, result_)) {
		*err = "could not start the two detection threads";
		return false;
	}
	return true;
}

void Pipeline::resetTracking()
{
	tracker_.reset();
	frame_ = 0;
}

namespace {

// Opens the empty-scene files and checks their size against the take's frames, before
// anything is sized from either.
bool openBackgrounds(const TakeInputs &in, const StereoReader &take,
		     std::unique_ptr<FrameReader> bg[2], std::string *err)
{
	const std::string paths[2] = {in.leftBgPath(), in.rightBgPath()};
	for (int v = 0; v < 2; ++v) {
		bg[v] =
		    openFrameReader(paths[v], in.rawWidth, in.rawHeight, in.fpsNum, in.fpsDen, err);
		if (!bg[v])
			return false;
		if (bg[v]->width() != take.width() || bg[v]->height() != take.height()) {
			*err = "size mismatch: " + paths[v] + " is " +
			       std::to_string(bg[v]->width()) + "x" +
			       std::to_string(bg[v]->height()) + ", the take's frames are " +
			       std::to_string(take.width()) + "x" + std::to_string(take.height());
			return false;
		}
	}
	return true;
}

bool learnBackground(const TakeInputs &in, const TakeConfig &config,
		     std::unique_ptr<FrameReader> bg[2], Pipeline *p, std::string *err)
{
	const std::string paths[2] = {in.leftBgPath(), in.rightBgPath()};
	const int limit = config.bgFrames > 0 ? config.bgFrames : dsp::kMaxBackgroundFrames;
	for (int v = 0; v < 2; ++v) {
		FrameReader *r = bg[v].get();
		dsp::ImageView view;
		int n = 0;
		for (; n < limit; ++n) {
			const FrameReader::Result res = r->next(&view, err);
			if (res == FrameReader::Result::kError)
				return false;
			if (res == FrameReader::Result::kEnd)
				break;
			if (!p->addBackground(v, view, err)) {
				*err = paths[v] + ": " + *err;
				return false;
			}
		}
		if (n == 0) {
			*err = paths[v] + ": no frames of the empty scene";
			return false;
		}
		bg[v].reset();
	}
	return p->finishBackground(err);
}

} // namespace

bool openTakeSession(const TakeInputs &in, const Calibration *calibOverride, TakeSession *s,
		     std::string *err, const dsp::PixelFormat *layout)
{
	if (!in.dir.empty() && !checkTakeDir(in.dir, err))
		return false;
	if (!loadTakeConfig(in.configPath(), &s->config, err))
		return false;
	if (calibOverride)
		s->calib = *calibOverride;
	else if (!loadCalibration(in.calibPath(), &s->calib, err))
		return false;
	if (!s->reader.open(in, err))
		return false;
	std::unique_ptr<FrameReader> bg[2];
	if (!openBackgrounds(in, s->reader, bg, err))
		return false;
	s->pipeline = std::make_unique<Pipeline>();
	std::string why;
	if (!s->pipeline->init(s->config, s->calib, s->reader.width(), s->reader.height(),
			       layout ? *layout : s->reader.format(), &why)) {
		*err = in.dir + ": " + why;
		return false;
	}
	return learnBackground(in, s->config, bg, s->pipeline.get(), err);
}

bool runTake(TakeSession *s, const std::vector<FrameCallback> &callbacks, RunStats *stats,
	     std::string *err, const PaceFn &pace)
{
	*stats = RunStats{};
	const uint64_t t0 = hal::monotonicNs();
	FrameContext ctx;
	ctx.pipeline = s->pipeline.get();
	dsp::PoseFrame pose;
	for (;;) {
		uint64_t tUs = 0;
		const StereoReader::Result r =
		    s->reader.next(&ctx.view[0], &ctx.view[1], &tUs, err);
		if (r == StereoReader::Result::kError)
			return false;
		if (r == StereoReader::Result::kEnd)
			break;
		if (pace)
			pace(uint32_t(stats->frames), tUs);
		const uint64_t p0 = hal::monotonicNs();
		ctx.readyNs = p0;
		stats->status |= s->pipeline->process(ctx.view[0], ctx.view[1], tUs, &pose);
		stats->processNs += hal::monotonicNs() - p0;
		for (const dsp::MarkerEstimate &m : pose.markers) {
			if (m.status != dsp::TrackStatus::kMeasured)
				continue;
			++stats->markersMeasured;
			stats->reprojSumQ16 += m.reprojErrPxQ16;
			if (m.reprojErrPxQ16 > stats->reprojWorstQ16)
				stats->reprojWorstQ16 = m.reprojErrPxQ16;
		}
		ctx.index = pose.frame;
		ctx.tUs = tUs;
		ctx.detect[0] = &s->pipeline->detection(0);
		ctx.detect[1] = &s->pipeline->detection(1);
		ctx.pose = &pose;
		for (const FrameCallback &cb : callbacks)
			if (!cb(ctx, err))
				return false;
		++stats->frames;
	}
	stats->elapsedNs = hal::monotonicNs() - t0;
	return true;
}

} // namespace mocapi::fw
