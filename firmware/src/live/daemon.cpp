#include "live/daemon.hpp"

#include <cerrno>
#include <cinttypes>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "app/pipeline.hpp"
#include "calib/calib_file.hpp"
#include "hal/clock.hpp"
#include "hal/events.hpp"
#include "hal/gpio.hpp"
#include "hal/notify.hpp"
#include "io/input_file.hpp"
#include "io/output_guard.hpp"
#include "live/capture.hpp"
#include "live/core.hpp"
#include "live/indicators.hpp"
#include "live/replay_source.hpp"
#include "live/run_config.hpp"
#include "live/sources.hpp"
#include "live/supervisor.hpp"
#include "take/bvh_writer.hpp"
#include "take/convert.hpp"
#include "take/take.hpp"
#include "take/y4m.hpp"
#include "take/y4m_writer.hpp"
#include "wire/outputs.hpp"

namespace mocapi::fw {

namespace {

namespace fs = std::filesystem;

// Writes pairs of frames as two Y4M streams (planar 4:2:2 or 4:2:0 as the frames are; packed
// and semi-planar layouts re-laid as 4:2:2 / 4:2:0) and, optionally, their .ts sidecars.
// Files are written under their temporaries' names; messages name them as `shown` (the
// targets) with the system's reason (a full disk: "No space left on device").
class Y4mPairWriter {
public:
	bool open(const std::string (&y4m)[2], const std::string (&ts)[2],
		  const hal::FrameFormat &f, const std::string (&shown)[2], std::string *err)
	{
		for (int v = 0; v < 2; ++v)
			shown_[v] = shown[v];
		const bool c420 = f.format == hal::PixelFormat::kI420 ||
				  f.format == hal::PixelFormat::kNv12 ||
				  f.format == hal::PixelFormat::kNv21;
		planar_ = c420 ? dsp::PixelFormat::kI420 : dsp::PixelFormat::kI422;
		for (int v = 0; v < 2; ++v) {
			if (!w_[v].open(y4m[v], f.width, f.height, f.fpsNum > 0 ? f.fpsNum : 30,
					f.fpsNum > 0 ? f.fpsDen : 1,
					c420 ? Y4mChroma::k420jpeg : Y4mChroma::k422)) {
				*err = y4m[v] + ": cannot write";
				return false;
			}
			if (!ts[v].empty() && !(ts_[v] = std::fopen(ts[v].c_str(), "wb"))) {
				*err = ts[v] + ": cannot write";
				return false;
			}
		}
		return true;
	}
	bool write(const hal::Frame &l, const hal::Frame &r, std::string *err)
	{
		const hal::Frame *f[2] = {&l, &r};
		for (int v = 0; v < 2; ++v) {
			dsp::ImageView view = frameView(*f[v]);
			if (view.format != planar_)
				convertFrame(frameView(*f[v]), planar_, &scratch_, &view);
			errno = 0;
			if (!w_[v].writeFrame(view.plane0, view.stride0, view.plane1, view.stride1,
					      view.plane2, view.stride2) ||
			    (ts_[v] &&
			     std::fprintf(ts_[v], "%" PRIu64 "\n", f[v]->captureNs / 1000u) < 0)) {
				*err = failed(v);
				return false;
			}
		}
		++frames_;
		return true;
	}
	bool close(std::string *err)
	{
		bool ok = true;
		for (int v = 0; v < 2; ++v) {
			errno = 0;
			bool closed = w_[v].close();
			if (ts_[v])
				closed = std::fclose(ts_[v]) == 0 && closed;
			ts_[v] = nullptr;
			if (!closed && ok)
				*err = failed(v);
			ok = ok && closed;
		}
		return ok;
	}
	~Y4mPairWriter()
	{
		for (std::FILE *f : ts_)
			if (f)
				std::fclose(f);
	}
	[[nodiscard]] uint64_t frames() const { return frames_; }

private:
	[[nodiscard]] std::string failed(int v) const
	{
		return "recording " + shown_[v] + ": write failed" +
		       (errno ? std::string(": ") + std::strerror(errno) : std::string());
	}

	std::string shown_[2];
	Y4mWriter w_[2];
	std::FILE *ts_[2] = {nullptr, nullptr};
	dsp::PixelFormat planar_ = dsp::PixelFormat::kI422;
	std::vector<uint8_t> scratch_;
	uint64_t frames_ = 0;
};

// Records the learning pairs (background files) and/or the tracked pairs (a take).
class Recorder final : public PairObserver {
public:
	Y4mPairWriter *background = nullptr;
	Y4mPairWriter *take = nullptr;
	bool onPair(const hal::Frame &l, const hal::Frame &r, bool learning,
		    std::string *err) override
	{
		Y4mPairWriter *w = learning ? background : take;
		return !w || w->write(l, r, err);
	}
	// The BVH recording: its store is reserved at start-up; poses past it are counted.
	BvhWriter *bvh = nullptr;
	uint64_t bvhDropped = 0;
	void onPose(const dsp::PoseFrame &pose) override
	{
		if (!bvh)
			return;
		if (bvh->frames() < bvh->capacity())
			bvh->add(pose);
		else
			++bvhDropped;
	}
};

// The background files being written while learning: temporaries renamed when learning ends.
struct BackgroundSave {
	Recorder *recorder = nullptr;
	std::unique_ptr<RunOutputs> outs;
	std::unique_ptr<Y4mPairWriter> writer;
	bool commit(std::string *err)
	{
		recorder->background = nullptr;
		const bool ok = !writer || (writer->close(err) && outs->commit(err));
		writer.reset();
		outs.reset();
		return ok;
	}
	void discard()
	{
		recorder->background = nullptr;
		writer.reset();
		if (outs)
			outs->discard();
		outs.reset();
	}
};

class CaptureReturn final : public FrameReturn {
public:
	explicit CaptureReturn(CameraCapture *cap) : cap_(cap) {}
	void giveBack(int view, const hal::Frame &f) override { cap_[view].giveBack(f); }

private:
	CameraCapture *cap_;
};

struct Live {
	RunConfig cfg;
	TakeConfig detect;
	Calibration calib;
	CameraCapture cap[2];
	hal::FrameFormat fmt[2];
	dsp::PixelFormat layout = dsp::PixelFormat::kI422;
	hal::Waker waker;
	std::unique_ptr<Pipeline> pipeline;
	uint64_t maxSkewNs = 0;
	uint64_t replayEpochNs = 0; // set just before the capture threads start
};

bool setUp(const LiveOptions &opt, Scene scene, Live *L, std::string *err)
{
	if (!loadRunConfig(opt.configPath, &L->cfg, err) ||
	    !loadTakeConfig(L->cfg.detection, &L->detect, err) ||
	    !loadCalibration(L->cfg.calibration, &L->calib, err) || !L->waker.open(err))
		return false;
	for (int v = 0; v < 2; ++v) {
		std::unique_ptr<hal::FrameSource> src =
		    makeFrameSource(L->cfg, v, scene, &L->replayEpochNs, err);
		if (!src || !L->cap[v].open(std::move(src), L->cfg.video, &L->fmt[v], err))
			return false;
	}
	const hal::FrameFormat &a = L->fmt[0], &b = L->fmt[1];
	if (a.width != b.width || a.height != b.height || a.format != b.format) {
		*err = "the cameras differ: " + L->cap[0].name() + " gives " +
		       std::to_string(a.width) + "x" + std::to_string(a.height) + " " +
		       hal::pixelFormatName(a.format) + ", " + L->cap[1].name() + " " +
		       std::to_string(b.width) + "x" + std::to_string(b.height) + " " +
		       hal::pixelFormatName(b.format);
		return false;
	}
	if (!toDspFormat(a.format, &L->layout)) {
		*err = L->cap[0].name() + ": delivers " + hal::pixelFormatName(a.format) +
		       ", which the pipeline does not read";
		return false;
	}
	L->maxSkewNs = L->cfg.maxSkewNs ? L->cfg.maxSkewNs : halfFramePeriodNs(a.fpsNum, a.fpsDen);
	return true;
}

bool initPipeline(Live *L, std::string *err)
{
	if (!L->pipeline)
		L->pipeline = std::make_unique<Pipeline>(); // the core keeps pointing at it
	std::string why;
	if (!L->pipeline->init(L->detect, L->calib, L->fmt[0].width, L->fmt[0].height, L->layout,
			       &why)) {
		*err = L->cfg.path + ": " + why;
		return false;
	}
	// Both cameras' detection on the pipeline's pair of worker threads where the board has
	// cores for them beside the capture threads (the Pis' four); same poses either way.
	if (std::thread::hardware_concurrency() >= 4 && !L->pipeline->useTwoThreads(true, &why)) {
		*err = why;
		return false;
	}
	return true;
}

// The background files into the pipeline, as replay learns a take's (same frames, same count).
bool loadBackground(Live *L, std::string *err)
{
	const std::string paths[2] = {L->cfg.leftBgPath(), L->cfg.rightBgPath()};
	const int limit = L->detect.bgFrames > 0 ? L->detect.bgFrames : dsp::kMaxBackgroundFrames;
	for (int v = 0; v < 2; ++v) {
		Y4mReader r;
		if (!r.open(paths[v], err))
			return false;
		if (r.width() != L->fmt[v].width || r.height() != L->fmt[v].height) {
			*err = paths[v] + ": " + std::to_string(r.width()) + "x" +
			       std::to_string(r.height()) + ", the camera gives " +
			       std::to_string(L->fmt[v].width) + "x" +
			       std::to_string(L->fmt[v].height) +
			       " (learn it again: mocapi background)";
			return false;
		}
		int n = 0;
		dsp::ImageView view;
		for (; n < limit; ++n) {
			const FrameReader::Result res = r.next(&view, err);
			if (res == FrameReader::Result::kError)
				return false;
			if (res == FrameReader::Result::kEnd)
				break;
			if (!L->pipeline->addBackground(v, view, err)) {
				*err = paths[v] + ": " + *err;
				return false;
			}
		}
		if (n == 0) {
			*err = paths[v] + ": no frames";
			return false;
		}
	}
	return L->pipeline->finishBackground(err);
}

// Copies src to dst through the output guard (a temporary renamed at commit).
bool copyInto(RunOutputs *outs, const std::string &src, const std::string &dst, std::string *err)
{
	std::string tmp;
	if (!outs->add(dst, &tmp, err))
		return false;
	std::error_code ec;
	fs::copy_file(src, tmp, fs::copy_options::overwrite_existing, ec);
	if (ec) {
		*err = src + " -> " + dst + ": " + ec.message();
		return false;
	}
	return true;
}

void formatMs(char *buf, size_t n, uint64_t ns)
{
	std::snprintf(buf, n, "%" PRIu64 ".%02" PRIu64, ns / 1'000'000u, (ns / 10'000u) % 100u);
}

struct LoopResult {
	int exitCode = 0;
	const char *why = "";
};

// Opens the background files' temporaries for a new learning (defined below).
bool beginBackgroundSave(Live *L, BackgroundSave *b, std::string *err);

// The supervisor's lines: stderr ("mocapi: " first) and systemd.
class LogAndNotify final : public SupervisorSink {
public:
	LogAndNotify(std::FILE *log, hal::SystemdNotifier *notify) : log_(log), notify_(notify) {}
	void logLine(const std::string &line) override
	{
		std::fprintf(log_, "mocapi: %s\n", line.c_str());
		std::fflush(log_);
	}
	void notify(const std::string &message) override
	{
		(void)notify_->send(message.c_str(), message.size());
	}

private:
	std::FILE *log_;
	hal::SystemdNotifier *notify_;
};

// The poll-driven main loop shared by run and record (and background, with learning only).
class MainLoop {
public:
	MainLoop(Live *L, LiveCore *core, hal::StopSignals *sig, hal::SystemdNotifier *notify,
		 std::FILE *log)
	    : L_(L), core_(core), sig_(sig), notify_(notify), log_(log), sink_(log, notify)
	{
	}
	uint64_t stopAfterPairs = 0; // processed (or learned) pairs; 0 = none
	bool stopWhenLearned = false;
	bool lossless = false;
	BackgroundSave *bgSave = nullptr; // committed when learning finishes
	// Fresh detectors, background files opened, the core learning.
	bool startLearning(std::string *err)
	{
		if (!initPipeline(L_, err))
			return false;
		bgSave->discard();
		if (!beginBackgroundSave(L_, bgSave, err))
			return false;
		core_->startLearning(L_->cfg.backgroundFrames);
		return true;
	}
	wire::PoseOutputs *outputs = nullptr;

	bool run(LoopResult *res, std::string *err);
	void statusLine(uint64_t now, bool final);

private:
	void setLed(uint64_t now);

	Live *L_;
	LiveCore *core_;
	hal::StopSignals *sig_;
	hal::SystemdNotifier *notify_;
	std::FILE *log_;
	uint64_t lastStatusNs_ = 0;
	CaptureCounters lastCounters_[2];
	LogAndNotify sink_;
	LiveSupervisor sup_;
	uint64_t framesSeen_[2] = {0, 0};

public:
	std::unique_ptr<hal::GpioOutput> led;
	std::unique_ptr<hal::GpioInput> button;

private:
	ButtonClassifier classifier_;
};

void MainLoop::setLed(uint64_t now)
{
	if (!led)
		return;
	std::string e;
	(void)led->set(sup_.ledLevelAt(now), &e);
}

void MainLoop::statusLine(uint64_t now, bool final)
{
	const uint64_t span = now > lastStatusNs_ ? now - lastStatusNs_ : 1;
	const CoreCounters &c = core_->interval();
	const PairStats &ps = core_->pairer().stats();
	CaptureCounters cc[2] = {L_->cap[0].counters(), L_->cap[1].counters()};
	uint64_t fpsMilli[2];
	for (int v = 0; v < 2; ++v)
		fpsMilli[v] =
		    (cc[v].frames - lastCounters_[v].frames) * 1'000'000'000'000ull / span;
	char skewMean[24], skewMax[24], pipeMean[24], pipeMax[24], p50[24], p99[24];
	formatMs(skewMean, sizeof(skewMean), c.pairs ? c.skewNsSum / c.pairs : 0);
	formatMs(skewMax, sizeof(skewMax), c.skewNsMax);
	formatMs(pipeMean, sizeof(pipeMean), c.processed ? c.processNsSum / c.processed : 0);
	formatMs(pipeMax, sizeof(pipeMax), c.processNsMax);
	formatMs(p50, sizeof(p50), core_->latency().percentileNs(50));
	formatMs(p99, sizeof(p99), core_->latency().percentileNs(99));
	const uint64_t pairsMilli = c.pairs * 1'000'000'000'000ull / span;
	// Frames the cameras lost before the hand-off: the sequence jumps the pairer saw, less the
	// frames the hand-off itself replaced (they jump the sequence too).
	uint64_t lost[2];
	for (int v = 0; v < 2; ++v)
		lost[v] = ps.lost[v] > cc[v].busyDrops ? ps.lost[v] - cc[v].busyDrops : 0;
	char line[768];
	const int n = std::snprintf(
	    line, sizeof(line),
	    "%s%s: fps L %" PRIu64 ".%01" PRIu64 " R %" PRIu64 ".%01" PRIu64 ", pairs %" PRIu64
	    ".%01" PRIu64 "/s, skew mean %s max %s ms, pipeline mean %s max %s ms, latency p50 %s "
	    "p99 %s ms; drops: busy L%" PRIu64 " R%" PRIu64 ", no partner L%" PRIu64 " R%" PRIu64
	    ", superseded L%" PRIu64 " R%" PRIu64 ", time backwards L%" PRIu64 " R%" PRIu64
	    ", lost L%" PRIu64 " R%" PRIu64 "; clock resets L%" PRIu64 " R%" PRIu64
	    ", re-paired by arrival L%" PRIu64 " R%" PRIu64 "; packets %" PRIu64,
	    final ? "final " : "status ", liveStateName(core_->state()), fpsMilli[0] / 1000,
	    (fpsMilli[0] % 1000) / 100, fpsMilli[1] / 1000, (fpsMilli[1] % 1000) / 100,
	    pairsMilli / 1000, (pairsMilli % 1000) / 100, skewMean, skewMax, pipeMean, pipeMax, p50,
	    p99, cc[0].busyDrops, cc[1].busyDrops, ps.dropped[0][int(PairDrop::kNoPartner)],
	    ps.dropped[1][int(PairDrop::kNoPartner)], ps.dropped[0][int(PairDrop::kSuperseded)],
	    ps.dropped[1][int(PairDrop::kSuperseded)], ps.dropped[0][int(PairDrop::kBackwards)],
	    ps.dropped[1][int(PairDrop::kBackwards)], lost[0], lost[1], ps.clockResets[0],
	    ps.clockResets[1], ps.resyncs[0], ps.resyncs[1], core_->total().packets);
	std::fprintf(log_, "mocapi: %s\n", line);
	std::fflush(log_);
	char status[800];
	const int m = std::snprintf(status, sizeof(status), "STATUS=%s", line);
	if (n > 0 && m > 0 && !final)
		(void)notify_->send(status,
				    size_t(m) < sizeof(status) ? size_t(m) : sizeof(status) - 1);
	lastCounters_[0] = cc[0];
	lastCounters_[1] = cc[1];
	lastStatusNs_ = now;
	core_->resetInterval();
}

bool MainLoop::run(LoopResult *res, std::string *err)
{
	const uint64_t watchdogNs = notify_->watchdogUsec() * 1000u / 2u;
	uint64_t now = hal::monotonicNs();
	uint64_t nextWatchdog = watchdogNs ? now : UINT64_MAX;
	lastStatusNs_ = now;
	uint64_t lastFrameNs = now;
	sup_.start(L_->cap[0].name(), L_->cap[1].name(), now, &sink_);
	core_->setState(sup_.update(core_->state(), now)); // STATUS=<state>, the LED's pattern
	int fds[3] = {L_->waker.fd(), sig_->fd(), -1};
	if (button)
		fds[2] = button->pollFd();
	bool ready[3];
	// Frames taken per loop turn are bounded, so the button, the LED, the status line and the
	// watchdog are served between pairs even when the cameras deliver faster than the pipeline
	// runs (the newest frames then replace older ones in the hand-offs, as always).
	constexpr int kMaxTakesPerTurn = 2;
	bool framesLeft = false;
	setLed(now);
	for (;;) {
		now = hal::monotonicNs();
		uint64_t wakeAt = lastStatusNs_ + L_->cfg.statusIntervalNs;
		if (nextWatchdog < wakeAt)
			wakeAt = nextWatchdog;
		if (led && sup_.ledNextChangeNs(now) < wakeAt)
			wakeAt = sup_.ledNextChangeNs(now);
		if (sup_.nextDeadlineNs() < wakeAt)
			wakeAt = sup_.nextDeadlineNs();
		if (button && classifier_.nextDeadlineNs() < wakeAt)
			wakeAt = classifier_.nextDeadlineNs();
		int timeoutMs = wakeAt > now ? int((wakeAt - now + 999'999u) / 1'000'000u) : 0;
		const bool endedBefore = L_->cap[0].ended() && L_->cap[1].ended();
		if (timeoutMs > 200)
			timeoutMs = 200;
		if (endedBefore || framesLeft)
			timeoutMs = 0; // only what is still in the hand-offs is left
		const int pr = hal::pollReadable(fds, ready, 3, timeoutMs);
		if (pr < 0 && pr != -EINTR) {
			*err = std::string("poll: ") + std::strerror(-pr);
			return false;
		}
		now = hal::monotonicNs();
		if (pr > 0 && ready[1]) {
			if (const int s = sig_->take()) {
				res->exitCode = 0;
				res->why = s == SIGINT	 ? "SIGINT"
					   : s == SIGHUP ? "SIGHUP"
							 : "SIGTERM";
				return true;
			}
		}
		Press press = Press::kNone;
		if (button && pr > 0 && ready[2]) {
			hal::GpioEdge e;
			std::string ge;
			while (button->readEdge(&e, &ge))
				if (const Press p = classifier_.onEdge(e.active, e.tNs);
				    p != Press::kNone)
					press = p;
		}
		if (button)
			if (const Press p = classifier_.onTick(now); p != Press::kNone)
				press = p;
		switch (sup_.press(press, core_->state(), core_->hasBackground())) {
		case PressAction::kNone:
			break;
		case PressAction::kIdle:
			core_->setState(LiveState::kIdle);
			break;
		case PressAction::kTracking:
			core_->setState(LiveState::kTracking);
			break;
		case PressAction::kStartLearning:
			if (!startLearning(err))
				return false;
			break;
		}
		// Frames: both cameras' newest, the older first, so the pair formed is the newest.
		L_->waker.drain();
		bool any = false;
		bool took[2] = {false, false};
		framesLeft = false;
		for (int turn = 0;; ++turn) {
			if (turn == kMaxTakesPerTurn) {
				framesLeft = true; // poll again at once, after the housekeeping
				break;
			}
			hal::Frame f[2];
			// Lossless: a camera's next frame waits in its hand-off (its capture thread
			// with it) while its previous frame still waits for a partner.
			bool got[2];
			for (int v = 0; v < 2; ++v)
				got[v] = !(lossless && core_->pairer().waiting(v)) &&
					 L_->cap[v].take(&f[v]);
			if (!got[0] && !got[1])
				break;
			any = true;
			took[0] = took[0] || got[0];
			took[1] = took[1] || got[1];
			int order[2] = {0, 1};
			if (got[0] && got[1] && f[1].captureNs < f[0].captureNs) {
				order[0] = 1;
				order[1] = 0;
			}
			for (int i : order) {
				if (!got[i])
					continue;
				if (!core_->offer(i, f[i], err))
					return false;
			}
			if (core_->takeLearned()) {
				std::fprintf(log_, "mocapi: background learned (%d pairs)\n",
					     L_->cfg.backgroundFrames);
				if (!bgSave->commit(err))
					return false;
				if (stopWhenLearned) {
					res->why = "background learned";
					return true;
				}
			}
			if (stopAfterPairs && core_->total().processed >= stopAfterPairs) {
				res->why = "frames recorded";
				return true;
			}
		}
		if (outputs)
			outputs->service(now);
		// Faults (live/supervisor.hpp): a camera that failed, went away or stalled, or no
		// pair forming; the interrupted state returns once frames (and pairs) flow again
		// (the sources reopen their devices themselves). A camera whose frame waits in the
		// pairer (lossless: its capture thread waits with it) is delivering, and so is one
		// whose frame was taken in this turn (after a long turn its counter may not have
		// moved since the last look).
		for (int v = 0; v < 2; ++v) {
			if (L_->cap[v].faulted())
				sup_.cameraError(v, printable(L_->cap[v].takeError()), now);
			const uint64_t frames = L_->cap[v].counters().frames;
			if (took[v] || frames != framesSeen_[v] ||
			    (lossless && core_->pairer().waiting(v))) {
				framesSeen_[v] = frames;
				sup_.cameraFrame(v, now);
			}
			if (L_->cap[v].ended())
				sup_.cameraEnded(v);
		}
		{
			const PairStats &ps = core_->pairer().stats();
			const uint64_t t0 = core_->pairer().lastTimeNs(0), t1 = core_->pairer().lastTimeNs(1);
			sup_.pairs(ps.pairs, t0 > t1 ? t0 - t1 : t1 - t0, core_->pairer().maxSkewNs(), now);
		}
		if (const LiveState s = sup_.update(core_->state(), now); s != core_->state())
			core_->setState(s);
		// No pair although both deliver: the cameras' clocks disagree (one was reset);
		// pair them again by their frames' arrival times (StereoPairer::resyncByArrival).
		if (int v; sup_.takeResync(now)) {
			int64_t off = 0;
			if (core_->resyncByArrival(&v, &off)) {
				char ms[24];
				formatMs(ms, sizeof(ms), uint64_t(off < 0 ? -off : off));
				std::fprintf(log_,
					     "mocapi: camera %c clock reset: re-paired by arrival, "
					     "offset %s%s ms\n",
					     v ? 'R' : 'L', off < 0 ? "-" : "", ms);
				std::fflush(log_);
			}
		}
		if (any)
			lastFrameNs = now;
		// One recording ended and the other delivers nothing more: no pair can form.
		const bool oneEnded = L_->cap[0].ended() || L_->cap[1].ended();
		if ((endedBefore || (oneEnded && now - lastFrameNs > 1'000'000'000u)) && !any) {
			// Recorded empty scenes may hold fewer frames than asked for: learn from
			// all.
			if (core_->state() == LiveState::kLearning && core_->learnedPairs() > 0) {
				if (!core_->finishLearning(err))
					return false;
				std::fprintf(log_,
					     "mocapi: background learned (%d pairs: all the "
					     "recording has)\n",
					     core_->learnedPairs());
				if (!bgSave->commit(err))
					return false;
			}
			res->why = "the recorded sources ended";
			return true;
		}
		if (now >= nextWatchdog) {
			(void)notify_->send("WATCHDOG=1");
			nextWatchdog = now + watchdogNs;
		}
		if (now >= lastStatusNs_ + L_->cfg.statusIntervalNs)
			statusLine(now, false);
		setLed(now);
	}
}

// Every file a live run reads (the configuration files, the replay cameras' streams), so
// that no output of the run can replace one (io/output_guard.hpp).
void protectInputs(const RunConfig &cfg, RunOutputs *outs)
{
	for (const std::string *in : {&cfg.calibration, &cfg.detection, &cfg.path, &cfg.boardPath})
		if (!in->empty())
			outs->protect(*in);
	for (const CameraConfig &c : cfg.camera)
		for (const std::string *in : {&c.file, &c.timestamps, &c.empty})
			if (!in->empty())
				outs->protect(*in);
}

bool beginBackgroundSave(Live *L, BackgroundSave *b, std::string *err)
{
	std::error_code ec;
	fs::create_directories(L->cfg.backgroundDir, ec);
	b->outs = std::make_unique<RunOutputs>();
	protectInputs(L->cfg, b->outs.get());
	b->writer = std::make_unique<Y4mPairWriter>();
	const std::string dst[2] = {L->cfg.leftBgPath(), L->cfg.rightBgPath()};
	std::string tmp[2];
	for (int v = 0; v < 2; ++v)
		if (!b->outs->add(dst[v], &tmp[v], err))
			return false;
	const std::string noTs[2];
	if (!b->writer->open(tmp, noTs, L->fmt[0], dst, err))
		return false;
	b->recorder->background = b->writer.get();
	return true;
}

enum class Command { kRun, kBackground, kRecord };

int runCommand(Command cmd, const LiveOptions &opt, std::FILE *log, std::string *err)
{
	// The stop signals first: the capture threads inherit the blocked mask.
	hal::StopSignals sig;
	if (!sig.open(err))
		return 1;
	hal::SystemdNotifier notify;
	if (!notify.openFromEnvironment(err))
		return 1;
	Live L;
	if (!setUp(opt, cmd == Command::kBackground ? Scene::kEmpty : Scene::kLive, &L, err) ||
	    !initPipeline(&L, err))
		return 1;

	const bool haveBg = fs::exists(L.cfg.leftBgPath()) && fs::exists(L.cfg.rightBgPath());
	bool learn = cmd == Command::kBackground || !haveBg;
	if (!learn && !loadBackground(&L, err))
		return 1;

	// Outputs: the pose stream (not while only learning the background).
	wire::PoseOutputs outputs;
	if (cmd != Command::kBackground) {
		wire::OutputOptions wo;
		wo.udp = L.cfg.udp;
		wo.udpBind = L.cfg.udpBind;
		wo.serial = L.cfg.serial;
		wo.vmc = L.cfg.vmc;
		wo.vmcBody.leftSign = L.detect.leftSign;
		for (int i = 0; i < 3; ++i)
			wo.vmcBody.rest[i] = L.detect.rest[i];
		if (!outputs.open(wo, err))
			return 1;
	}

	// Recording: the background files as they are learned; the take's streams.
	RunOutputs takeOuts;
	Y4mPairWriter takeWriter;
	Recorder recorder;
	BackgroundSave bgSave;
	bgSave.recorder = &recorder;
	if (learn && !beginBackgroundSave(&L, &bgSave, err))
		return 1;
	if (cmd == Command::kRecord) {
		if (!takeOuts.addDirectory(opt.recordDir, err))
			return 1;
		const std::string &d = opt.recordDir;
		protectInputs(L.cfg, &takeOuts);
		const std::string y4m[2] = {d + "/left.y4m", d + "/right.y4m"};
		const std::string ts[2] = {d + "/left.ts", d + "/right.ts"};
		std::string ty[2], tt[2];
		for (int v = 0; v < 2; ++v)
			if (!takeOuts.add(y4m[v], &ty[v], err) || !takeOuts.add(ts[v], &tt[v], err))
				return 1;
		if (!takeWriter.open(ty, tt, L.fmt[0], y4m, err))
			return 1;
		recorder.take = &takeWriter;
	}

	// The BVH recording (run and record): written through the output guard at the end.
	RunOutputs bvhOuts;
	std::string bvhTmp;
	BvhWriter bvh;
	if (cmd != Command::kBackground && !L.cfg.bvh.empty()) {
		protectInputs(L.cfg, &bvhOuts);
		if (!bvhOuts.add(L.cfg.bvh, &bvhTmp, err, "[output] bvh"))
			return 1;
		bvh.reserve(L.cfg.bvhFrames);
		recorder.bvh = &bvh;
	}

	CaptureReturn ret(L.cap);
	LiveCore core;
	core.init(L.pipeline.get(), &outputs, &ret, L.maxSkewNs, !learn);
	core.setObserver(&recorder);
	if (learn)
		core.startLearning(L.cfg.backgroundFrames);
	else
		core.setState(L.cfg.startTracking || cmd == Command::kRecord ? LiveState::kTracking
									     : LiveState::kIdle);

	MainLoop loop(&L, &core, &sig, &notify, log);
	loop.outputs = &outputs;
	loop.bgSave = &bgSave;
	loop.stopWhenLearned = cmd == Command::kBackground;
	loop.stopAfterPairs = opt.frames;
	loop.lossless = !L.cfg.realtime;
	// The LED and the button are optional: a board without the lines, or a build without
	// libgpiod, runs without them (a warning says why).
	if (cmd == Command::kRun) {
		std::string ge;
		if (L.cfg.haveLed && !(loop.led = hal::openGpioOutput(L.cfg.led, &ge)))
			printWarning(L.cfg.boardPath + ": status LED: " + ge);
		if (L.cfg.haveButton && !(loop.button = hal::openGpioInput(L.cfg.button, &ge)))
			printWarning(L.cfg.boardPath + ": button: " + ge);
	}

	const bool lossless = !L.cfg.realtime;
	// Frame 0 of replay cameras 20 ms from now, on a whole microsecond, so their
	// timestamps in µs keep the recording's spacing exactly.
	L.replayEpochNs = (hal::monotonicNs() / 1000u + 20'000u) * 1000u;
	for (int v = 0; v < 2; ++v)
		if (!L.cap[v].start(&L.waker, lossless, err))
			return 1;
	std::fprintf(log, "mocapi: %s: %s + %s, %dx%d %s, pairs within %" PRIu64 " us; %s\n",
		     cmd == Command::kRun      ? "run"
		     : cmd == Command::kRecord ? "record"
					       : "background",
		     L.cap[0].name().c_str(), L.cap[1].name().c_str(), L.fmt[0].width,
		     L.fmt[0].height, hal::pixelFormatName(L.fmt[0].format), L.maxSkewNs / 1000u,
		     liveStateName(core.state()));
	(void)notify.send("READY=1");

	LoopResult res;
	const bool ok = loop.run(&res, err);
	(void)notify.send("STOPPING=1");
	core.flush();
	for (CameraCapture &c : L.cap)
		c.stop();
	if (!ok)
		return 1;
	std::string e2;
	if (!outputs.finish(2'000'000'000u, &e2))
		printWarning(e2);

	// Stop reason and the last status line.
	std::fprintf(log, "mocapi: stopped (%s)\n", res.why);
	loop.statusLine(hal::monotonicNs(), true);
	const CoreCounters &t = core.total();
	std::fprintf(
	    log, "mocapi: total: %" PRIu64 " pairs, %" PRIu64 " processed, %" PRIu64 " packets\n",
	    t.pairs, t.processed, t.packets);
	std::fputs(outputs.summary().c_str(), log);

	if (recorder.bvh) {
		std::string text;
		if (!bvh.write(bvhBody(L.detect.leftSign, L.detect.rest, L.pipeline->tracker()),
			       &text)) {
			printWarning(L.cfg.bvh + ": no poses tracked, not written");
		} else {
			if (!writeText(bvhTmp, text, err) || !bvhOuts.commit(err))
				return 1;
			std::fprintf(log, "mocapi: bvh: %s (%zu frames", L.cfg.bvh.c_str(),
				     bvh.frames());
			if (recorder.bvhDropped)
				std::fprintf(log, "; %" PRIu64 " more past [output] bvh_frames",
					     recorder.bvhDropped);
			std::fputs(")\n", log);
		}
	}

	const bool unfinished = core.state() == LiveState::kLearning;
	bgSave.discard(); // a background still being learned is not saved
	if (cmd == Command::kBackground && unfinished) {
		*err = "stopped before the background was learned (" +
		       std::to_string(L.cfg.backgroundFrames) + " pairs needed)";
		return 1;
	}
	if (cmd == Command::kRecord) {
		if (!takeWriter.close(err))
			return 1;
		if (takeWriter.frames() == 0) {
			*err = opt.recordDir + ": no frame pairs recorded";
			return 1;
		}
		const std::string &d = opt.recordDir;
		if (!copyInto(&takeOuts, L.cfg.leftBgPath(), d + "/left_bg.y4m", err) ||
		    !copyInto(&takeOuts, L.cfg.rightBgPath(), d + "/right_bg.y4m", err) ||
		    !copyInto(&takeOuts, L.cfg.detection, d + "/mocapi.conf", err) ||
		    !copyInto(&takeOuts, L.cfg.calibration, d + "/calib.txt", err) ||
		    !copyInto(&takeOuts, L.cfg.path, d + "/run.conf", err) || !takeOuts.commit(err))
			return 1;
		std::fprintf(log, "mocapi: recorded %" PRIu64 " frame pairs into %s\n",
			     takeWriter.frames(), d.c_str());
	}
	return 0;
}

} // namespace

int runLive(const LiveOptions &opt, std::FILE *log, std::string *err)
{
	return runCommand(Command::kRun, opt, log, err);
}

int runBackgroundCommand(const LiveOptions &opt, std::FILE *log, std::string *err)
{
	return runCommand(Command::kBackground, opt, log, err);
}

int runRecord(const LiveOptions &opt, std::FILE *log, std::string *err)
{
	return runCommand(Command::kRecord, opt, log, err);
}

} // namespace mocapi::fw
