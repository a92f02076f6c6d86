// hal::LibcameraSource (hal/libcamera_source.hpp). MOCAPI_HAVE_LIBCAMERA comes from
// hal/CMakeLists.txt.
#include "hal/libcamera_source.hpp"

#if MOCAPI_HAVE_LIBCAMERA

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/property_ids.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <libcamera/version.h>

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>

// libcamera 0.5 replaced AeEnable with ExposureTimeMode + AnalogueGainMode and AeLocked with
// AeState (the Raspberry Pi fork follows); 0.0.3 (Debian 12) has only the older pair.
#if LIBCAMERA_VERSION_MAJOR > 0 || LIBCAMERA_VERSION_MINOR >= 5
#define MOCAPI_LIBCAMERA_EXPOSURE_MODES 1
#else
#define MOCAPI_LIBCAMERA_EXPOSURE_MODES 0
#endif

namespace mocapi::hal {

namespace lc = libcamera;

namespace {

// libcamera allows one CameraManager per process: every source shares one, started once and
// stopped when the last source goes.
std::shared_ptr<lc::CameraManager> sharedManager(std::string *err)
{
	static std::mutex mutex;
	static std::weak_ptr<lc::CameraManager> shared;
	std::lock_guard<std::mutex> lock(mutex);
	if (auto cm = shared.lock())
		return cm;
	auto *raw = new lc::CameraManager;
	const int r = raw->start();
	if (r != 0) {
		delete raw;
		*err =
		    std::string("libcamera: cannot start the camera manager: ") + std::strerror(-r);
		return nullptr;
	}
	std::shared_ptr<lc::CameraManager> cm(raw, [](lc::CameraManager *c) {
		c->stop();
		delete c;
	});
	shared = cm;
	return cm;
}

struct FormatMap {
	PixelFormat ours;
	lc::PixelFormat theirs;
};

// In order of preference: layouts the pipeline reads as they come, then RGB (converted).
const FormatMap kFormats[] = {
    {PixelFormat::kYuyv, lc::formats::YUYV},
    {PixelFormat::kUyvy, lc::formats::UYVY},
    {PixelFormat::kNv12, lc::formats::NV12},
    {PixelFormat::kNv21, lc::formats::NV21},
    {PixelFormat::kI420, lc::formats::YUV420},
    {PixelFormat::kI422, lc::formats::YUV422},
    // libcamera names packed RGB after DRM's little-endian words: RGB888 is B,G,R in memory.
    {PixelFormat::kBgr24, lc::formats::RGB888},
    {PixelFormat::kRgb24, lc::formats::BGR888},
};

bool aeAdjustable(const lc::ControlInfoMap &info)
{
#if MOCAPI_LIBCAMERA_EXPOSURE_MODES
	return info.count(&lc::controls::ExposureTimeMode) &&
	       info.count(&lc::controls::ExposureTime);
#else
	return info.count(&lc::controls::AeEnable) && info.count(&lc::controls::ExposureTime);
#endif
}

bool isRgb(PixelFormat f)
{
	return f == PixelFormat::kRgb24 || f == PixelFormat::kBgr24;
}

// BT.601 limited range, 8-bit coefficients scaled by 256 (the usual integer approximation):
// Y = 16 + (66 R + 129 G + 25 B) / 256, U = 128 + (-38 R - 74 G + 112 B) / 256,
// V = 128 + (112 R - 94 G - 18 B) / 256, chroma from the mean of each pixel pair. Sums stay
// within +-2 * 255 * 256, far inside int32.
void rgbToYuyv(const uint8_t *src, int srcStride, bool bgr, int width, int height, uint8_t *dst,
	       int dstStride)
{
	const int ri = bgr ? 2 : 0, bi = bgr ? 0 : 2;
	for (int y = 0; y < height; ++y) {
		const uint8_t *s = src + ptrdiff_t(y) * srcStride;
		uint8_t *d = dst + ptrdiff_t(y) * dstStride;
		for (int x = 0; x + 1 < width; x += 2, s += 6, d += 4) {
			const int r0 = s[ri], g0 = s[1], b0 = s[bi];
			const int r1 = s[3 + ri], g1 = s[4], b1 = s[3 + bi];
			const int r = r0 + r1, g = g0 + g1, b = b0 + b1; // pair sums
			d[0] = uint8_t(16 + ((66 * r0 + 129 * g0 + 25 * b0 + 128) >> 8));
			d[1] = uint8_t(128 + ((-38 * r - 74 * g + 112 * b + 256) >> 9));
			d[2] = uint8_t(16 + ((66 * r1 + 129 * g1 + 25 * b1 + 128) >> 8));
			d[3] = uint8_t(128 + ((112 * r - 94 * g - 18 * b + 256) >> 9));
		}
	}
}

// A camera is lost when libcamera says so (Camera::disconnected, CameraManager::cameraRemoved
// with its id), when a request cannot be queued or is cancelled while streaming, or when
// requests are in flight and none completes for kStallNs (a device unbound under libcamera
// without udev to tell it: its buffers never come back).
constexpr uint64_t kStallNs = 2'000'000'000;
constexpr uint64_t kFirstBackoffNs = 100'000'000; // 0.1 s after the loss
constexpr uint64_t kMaxBackoffNs = 5'000'000'000; // doubling up to 5 s

uint64_t nowNs()
{
	timespec t{};
	clock_gettime(CLOCK_MONOTONIC, &t);
	return uint64_t(t.tv_sec) * 1'000'000'000u + uint64_t(t.tv_nsec);
}

void sleepNs(uint64_t ns)
{
	timespec t{time_t(ns / 1'000'000'000u), long(ns % 1'000'000'000u)};
	while (nanosleep(&t, &t) != 0 && errno == EINTR) {
	}
}

class Source final : public LibcameraSource {
public:
	Source(std::string id)
	    : id_(std::move(id)), name_("libcamera:" + (id_.empty() ? "first" : id_))
	{
	}
	~Source() override { close(); }

	bool open(const FrameFormat &want, FrameFormat *got, std::string *err) override;
	bool start(std::string *err) override;
	SourceEvent next(int timeoutMs, Frame *frame, std::string *err) override;
	void release(const Frame &frame) override;
	void stop() override;
	int pollFd() const override { return eventFd_; }
	const SourceStats &stats() const override { return stats_; }
	const std::string &name() const override { return name_; }
	ExposureState exposureState() const override { return exposure_; }
	const std::string &reconnectError() const override { return reconnectError_; }

private:
	struct Slot {
		std::unique_ptr<lc::Request> request;
		lc::FrameBuffer *buffer = nullptr;
		const uint8_t *plane[3] = {nullptr, nullptr, nullptr};
		std::vector<uint8_t> converted; // YUYV of an RGB frame
		bool held = false;		// handed out by next(), not yet released
	};

	void close();
	bool openCamera(std::string *err);
	void closeCamera();
	bool startCamera(std::string *err);
	void stopCamera();
	bool fail(std::string *err, const std::string &what)
	{
		*err = name_ + ": " + what;
		return false;
	}
	SourceEvent lost(const std::string &why, std::string *err);
	SourceEvent reconnect(uint64_t deadline);
	bool anyHeld() const;
	void onRequestCompleted(lc::Request *request);
	void onDisconnected();
	void onCameraRemoved(std::shared_ptr<lc::Camera> camera);
	void queue(Slot &slot);
	void learnExposure(const lc::ControlList &metadata);

	std::string id_;
	std::string name_;
	FrameFormat want_;
	std::shared_ptr<lc::CameraManager> cm_;
	std::shared_ptr<lc::Camera> camera_;
	bool acquired_ = false;
	std::unique_ptr<lc::CameraConfiguration> config_;
	lc::Stream *stream_ = nullptr;
	std::unique_ptr<lc::FrameBufferAllocator> allocator_;
	std::vector<Slot> slots_;
	std::vector<std::pair<void *, size_t>> maps_;
	FrameFormat got_;
	PixelFormat wire_ = PixelFormat::kYuyv;
	int stride_[3] = {0, 0, 0};
	int64_t frameDurationUs_ = 0;
	int eventFd_ = -1;
	bool started_ = false;	     // between start() and stop(), also while the camera is away
	bool cameraRunning_ = false; // camera_->start() done

	// Completed requests: written by libcamera's thread (the only producer), read by next()
	// (the only consumer). A request is in flight at most once, so slots_.size() entries
	// never overflow.
	std::vector<uint32_t> ring_;
	std::atomic<uint32_t> ringHead_{0}; // producer
	std::atomic<uint32_t> ringTail_{0}; // consumer
	std::atomic<bool> disconnected_{false}; // libcamera said the camera went away
	bool queueFailed_ = false;
	int inFlight_ = 0;	     // requests queued and not yet taken from the ring
	uint64_t lastProgressNs_ = 0; // the last completion taken (or the last queue from idle)

	// Away: reopened by id with back-off once every held frame is released.
	bool gone_ = false;
	bool zombie_ = false; // lost without libcamera knowing: never stopped (see lost())
	uint64_t backoffNs_ = kFirstBackoffNs;
	uint64_t nextAttemptNs_ = 0;
	std::string reconnectError_;
	bool rebase_ = false;	  // the next frame continues the sequence
	uint32_t seqOffset_ = 0; // added to the camera's own sequence numbers

	SourceStats stats_;
	bool haveLast_ = false;
	uint32_t lastSequence_ = 0;
	uint64_t lastNs_ = 0;

	ExposureState exposure_ = ExposureState::kSettling;
	bool lockPending_ = false;
	int settled_ = 0;
	int32_t exposureUs_ = 0;
	float gain_ = 0;
	float colourGains_[2] = {0, 0};
	bool haveExposure_ = false, haveGain_ = false, haveColour_ = false;
};

bool Source::open(const FrameFormat &want, FrameFormat *got, std::string *err)
{
	close();
	want_ = want;
	eventFd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK | EFD_SEMAPHORE);
	if (eventFd_ < 0)
		return fail(err, std::string("eventfd: ") + std::strerror(errno));
	if (!openCamera(err)) {
		close();
		return false;
	}
	*got = got_;
	return true;
}

// Finds the camera by id, acquires, configures it and makes its buffers and requests.
bool Source::openCamera(std::string *err)
{
	const FrameFormat &want = want_;
	if (!cm_)
		cm_ = sharedManager(err);
	if (!cm_)
		return false;
	const auto cameras = cm_->cameras();
	if (cameras.empty())
		return fail(err,
			    "libcamera found no camera (is it connected, enabled in the firmware "
			    "configuration, and is udev running?)");
	camera_ = id_.empty() ? cameras.front() : cm_->get(id_);
	if (!camera_) {
		std::string ids;
		for (const auto &c : cameras)
			ids += (ids.empty() ? "" : ", ") + c->id();
		return fail(err, "libcamera has no camera of that id (found: " + ids + ")");
	}
	if (id_.empty()) {
		// The first camera: from now on the same one, also when it is reopened.
		id_ = camera_->id();
		name_ = "libcamera:" + id_;
	}
	if (camera_->acquire() != 0)
		return fail(err, "the camera is in use by another program");
	acquired_ = true;

	const std::vector<lc::StreamRole> roles{lc::StreamRole::VideoRecording};
	config_ = camera_->generateConfiguration(roles);
	if (!config_ || config_->size() != 1)
		return fail(err, "the camera gives no video stream");
	lc::StreamConfiguration &sc = config_->at(0);
	if (want.width > 0 && want.height > 0)
		sc.size = lc::Size(unsigned(want.width), unsigned(want.height));

	// The wanted layout if the camera has it, else the first of kFormats it has.
	const std::vector<lc::PixelFormat> offered = sc.formats().pixelformats();
	auto has = [&](const lc::PixelFormat &f) {
		return std::find(offered.begin(), offered.end(), f) != offered.end();
	};
	const FormatMap *pick = nullptr;
	for (const FormatMap &m : kFormats)
		if (m.ours == want.format && has(m.theirs))
			pick = &m;
	for (const FormatMap &m : kFormats)
		if (!pick && has(m.theirs))
			pick = &m;
	if (!pick) {
		std::string list;
		for (const auto &f : offered)
			list += (list.empty() ? "" : ", ") + f.toString();
		return fail(err, "no pixel layout mocapi reads (the camera offers: " + list + ")");
	}
	sc.pixelFormat = pick->theirs;
	sc.bufferCount = std::max(sc.bufferCount, 4u);
	if (config_->validate() == lc::CameraConfiguration::Invalid)
		return fail(err, "the camera refused the configuration " + sc.toString());
	if (sc.pixelFormat != pick->theirs)
		return fail(err,
			    "the camera changed the pixel layout to " + sc.pixelFormat.toString());
	if (const int r = camera_->configure(config_.get()); r != 0)
		return fail(err, std::string("configure failed: ") + std::strerror(-r));
	stream_ = sc.stream();
	wire_ = pick->ours;

	got_ = {};
	got_.width = int32_t(sc.size.width);
	got_.height = int32_t(sc.size.height);
	got_.wire = wire_;
	got_.format = isRgb(wire_) ? PixelFormat::kYuyv : wire_;
	got_.stride = isRgb(wire_) ? got_.width * 2 : int32_t(sc.stride);
	got_.wireBytes = sc.frameSize;
	stride_[0] = int(sc.stride);
	const bool halfChroma = wire_ == PixelFormat::kI420 || wire_ == PixelFormat::kI422;
	stride_[1] = stride_[2] = halfChroma ? int(sc.stride) / 2 : int(sc.stride);

	// Frame rate: asked through FrameDurationLimits where the camera has it.
	frameDurationUs_ = 0;
	if (want.fpsNum > 0 && want.fpsDen > 0 &&
	    camera_->controls().count(&lc::controls::FrameDurationLimits)) {
		frameDurationUs_ = int64_t(1'000'000) * want.fpsDen / want.fpsNum;
		got_.fpsNum = want.fpsNum;
		got_.fpsDen = want.fpsDen;
	}

	allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
	if (allocator_->allocate(stream_) < 0)
		return fail(err, "cannot allocate frame buffers");
	const auto &buffers = allocator_->buffers(stream_);
	slots_.resize(buffers.size());
	ring_.assign(buffers.size(), 0);
	for (size_t i = 0; i < buffers.size(); ++i) {
		Slot &slot = slots_[i];
		slot.buffer = buffers[i].get();
		// Colour planes may share one dma-buf at different offsets: map each fd once.
		std::map<int, std::pair<const uint8_t *, size_t>> mapped;
		const auto &planes = slot.buffer->planes();
		for (const auto &p : planes) {
			size_t &len = mapped[p.fd.get()].second;
			len = std::max(len, size_t(p.offset) + p.length);
		}
		for (auto &[fd, m] : mapped) {
			void *addr = mmap(nullptr, m.second, PROT_READ, MAP_SHARED, fd, 0);
			if (addr == MAP_FAILED)
				return fail(err, std::string("cannot map a frame buffer: ") +
						     std::strerror(errno));
			maps_.emplace_back(addr, m.second);
			m.first = static_cast<const uint8_t *>(addr);
		}
		for (size_t p = 0; p < planes.size() && p < 3; ++p)
			slot.plane[p] = mapped[planes[p].fd.get()].first + planes[p].offset;
		if (isRgb(wire_))
			slot.converted.resize(size_t(got_.width) * size_t(got_.height) * 2);
		slot.request = camera_->createRequest(i);
		if (!slot.request || slot.request->addBuffer(stream_, slot.buffer) != 0)
			return fail(err, "cannot make a capture request");
	}

	ringHead_.store(0, std::memory_order_relaxed);
	ringTail_.store(0, std::memory_order_relaxed);
	disconnected_.store(false, std::memory_order_release);
	queueFailed_ = false;
	inFlight_ = 0;
	camera_->requestCompleted.connect(this, &Source::onRequestCompleted);
	camera_->disconnected.connect(this, &Source::onDisconnected);
	cm_->cameraRemoved.connect(this, &Source::onCameraRemoved);
	return true;
}

bool Source::start(std::string *err)
{
	if (!camera_ && !gone_)
		return fail(err, "start before open");
	if (started_)
		return true;
	started_ = true;
	if (gone_)
		return true; // streams once the camera is back
	if (!startCamera(err)) {
		started_ = false;
		return false;
	}
	return true;
}

// Starts streaming with the frame rate asked for and every request queued; a locked exposure
// (from before a reconnection) goes into the first requests again.
bool Source::startCamera(std::string *err)
{
	lc::ControlList controls(lc::controls::controls);
	if (frameDurationUs_ > 0) {
		const int64_t limits[2] = {frameDurationUs_, frameDurationUs_};
		controls.set(lc::controls::FrameDurationLimits, lc::Span<const int64_t, 2>(limits));
	}
	if (const int r = camera_->start(&controls); r != 0)
		return fail(err, std::string("start failed: ") + std::strerror(-r));
	cameraRunning_ = true;
	if (exposure_ == ExposureState::kLocked)
		lockPending_ = true;
	lastProgressNs_ = nowNs();
	for (Slot &slot : slots_)
		if (!slot.held)
			queue(slot);
	return true;
}

void Source::queue(Slot &slot)
{
	slot.request->reuse(lc::Request::ReuseBuffers);
	if (lockPending_) {
		// Once set, libcamera keeps controls for the requests that follow.
		lc::ControlList &c = slot.request->controls();
		const lc::ControlInfoMap &info = camera_->controls();
		if (aeAdjustable(info) && haveExposure_) {
#if MOCAPI_LIBCAMERA_EXPOSURE_MODES
			c.set(lc::controls::ExposureTimeMode, lc::controls::ExposureTimeModeManual);
			if (info.count(&lc::controls::AnalogueGainMode))
				c.set(lc::controls::AnalogueGainMode,
				      lc::controls::AnalogueGainModeManual);
#else
			c.set(lc::controls::AeEnable, false);
#endif
			c.set(lc::controls::ExposureTime, exposureUs_);
			if (haveGain_ && info.count(&lc::controls::AnalogueGain))
				c.set(lc::controls::AnalogueGain, gain_);
		}
		if (info.count(&lc::controls::AwbEnable) && haveColour_) {
			c.set(lc::controls::AwbEnable, false);
			if (info.count(&lc::controls::ColourGains))
				c.set(lc::controls::ColourGains,
				      lc::Span<const float, 2>(colourGains_));
		}
		lockPending_ = false;
		exposure_ = ExposureState::kLocked;
	}
	if (inFlight_ == 0)
		lastProgressNs_ = nowNs(); // the stall clock runs from here
	if (camera_->queueRequest(slot.request.get()) != 0) {
		// A camera that cannot take requests is gone (ENODEV) or broken: next() says so.
		queueFailed_ = true;
		return;
	}
	++inFlight_;
}

void Source::onRequestCompleted(lc::Request *request)
{
	// libcamera's thread: no work here beyond handing the request over.
	const uint32_t head = ringHead_.load(std::memory_order_relaxed);
	ring_[head % ring_.size()] = uint32_t(request->cookie());
	ringHead_.store(head + 1, std::memory_order_release);
	const uint64_t one = 1;
	(void)!write(eventFd_, &one, sizeof one);
}

void Source::onDisconnected()
{
	disconnected_.store(true, std::memory_order_release);
	const uint64_t one = 1;
	(void)!write(eventFd_, &one, sizeof one);
}

void Source::onCameraRemoved(std::shared_ptr<lc::Camera> camera)
{
	if (camera && camera->id() == id_)
		onDisconnected();
}

void Source::learnExposure(const lc::ControlList &md)
{
	if (exposure_ != ExposureState::kSettling || lockPending_)
		return;
	const lc::ControlInfoMap &info = camera_->controls();
	if (!aeAdjustable(info) && !info.count(&lc::controls::AwbEnable)) {
		exposure_ = ExposureState::kNotAdjustable;
		return;
	}
	if (auto v = md.get(lc::controls::ExposureTime)) {
		exposureUs_ = *v;
		haveExposure_ = true;
	}
	if (auto v = md.get(lc::controls::AnalogueGain)) {
		gain_ = *v;
		haveGain_ = true;
	}
	if (auto v = md.get(lc::controls::ColourGains)) {
		colourGains_[0] = (*v)[0];
		colourGains_[1] = (*v)[1];
		haveColour_ = true;
	}
	++settled_;
#if MOCAPI_LIBCAMERA_EXPOSURE_MODES
	const auto state = md.get(lc::controls::AeState);
	const bool converged = state && *state == lc::controls::AeStateConverged;
#else
	const auto locked = md.get(lc::controls::AeLocked);
	const bool converged = locked && *locked;
#endif
	if (settled_ >= kSettleFrames || (settled_ >= kMinSettleFrames && converged))
		lockPending_ = true;
}

bool Source::anyHeld() const
{
	for (const Slot &slot : slots_)
		if (slot.held)
			return true;
	return false;
}

// The camera went away: reported once; it streams no more, its buffers stay mapped until the
// frames handed out are released, then reconnect() reopens it.
SourceEvent Source::lost(const std::string &why, std::string *err)
{
	// libcamera 0.0.3 aborts in Camera::stop() when requests stay queued in a pipeline whose
	// device died (its stop cannot take them back): a camera libcamera has not marked as
	// disconnected is left running, untouched, until it does (udev tells it).
	zombie_ = !disconnected_.load(std::memory_order_acquire);
	if (!zombie_)
		stopCamera();
	gone_ = true;
	backoffNs_ = kFirstBackoffNs;
	nextAttemptNs_ = nowNs() + backoffNs_;
	reconnectError_.clear();
	++stats_.disconnects;
	fail(err, why);
	return SourceEvent::kDisconnected;
}

// One attempt when its time has come (kFrame: the camera streams again).
SourceEvent Source::reconnect(uint64_t deadline)
{
	uint64_t now = nowNs();
	const bool held = anyHeld();
	if (held || now < nextAttemptNs_) {
		const uint64_t until = held ? deadline : std::min(deadline, nextAttemptNs_);
		if (until > now)
			sleepNs(until - now);
		now = nowNs();
		if (anyHeld() || now < nextAttemptNs_) {
			++stats_.timeouts;
			return SourceEvent::kTimeout;
		}
	}
	if (zombie_ && !disconnected_.load(std::memory_order_acquire)) {
		reconnectError_ = name_ +
				  ": waiting for libcamera to report the camera removed (it learns "
				  "of removed and added devices from udev)";
		nextAttemptNs_ = nowNs() + kMaxBackoffNs / 10;
		++stats_.timeouts;
		return SourceEvent::kTimeout;
	}
	zombie_ = false;
	closeCamera();
	// A manager only this source holds is made anew, so it enumerates the devices again
	// (without udev, libcamera learns of no device coming back); one another source shares
	// keeps its cameras, and hot-plug (udev) brings this one back into it.
	if (cm_.use_count() == 1)
		cm_.reset();
	std::string why;
	if (!openCamera(&why) || !startCamera(&why)) {
		closeCamera();
		reconnectError_ = why;
		backoffNs_ = std::min(backoffNs_ * 2, kMaxBackoffNs);
		nextAttemptNs_ = nowNs() + backoffNs_;
		++stats_.timeouts;
		return SourceEvent::kTimeout;
	}
	gone_ = false;
	rebase_ = true;
	reconnectError_.clear();
	++stats_.reconnects;
	return SourceEvent::kFrame;
}

SourceEvent Source::next(int timeoutMs, Frame *frame, std::string *err)
{
	if (!started_) {
		fail(err, "next() before start()");
		return SourceEvent::kError;
	}
	const uint64_t deadline = nowNs() + uint64_t(std::max(timeoutMs, 0)) * 1'000'000u;
	if (gone_) {
		const SourceEvent e = reconnect(deadline);
		if (e != SourceEvent::kFrame)
			return e;
	}
	for (;;) {
		if (disconnected_.load(std::memory_order_acquire))
			return lost("the camera was disconnected", err);
		if (queueFailed_)
			return lost("the camera refused a request", err);
		const uint32_t tail = ringTail_.load(std::memory_order_relaxed);
		if (tail == ringHead_.load(std::memory_order_acquire)) {
			const uint64_t now = nowNs();
			if (inFlight_ > 0 && now - lastProgressNs_ > kStallNs)
				return lost("the camera stopped delivering (no request completed in " +
						std::to_string(kStallNs / 1'000'000u) + " ms)",
					    err);
			int waitMs = now >= deadline ? 0 : int((deadline - now + 999'999u) / 1'000'000u);
			if (inFlight_ > 0) {
				const uint64_t stallAt = lastProgressNs_ + kStallNs + 1'000'000u;
				if (stallAt > now)
					waitMs = std::min(waitMs,
							  int((stallAt - now + 999'999u) / 1'000'000u));
			}
			pollfd p{eventFd_, POLLIN, 0};
			const int n = poll(&p, 1, waitMs);
			if (n < 0 && errno != EINTR) {
				fail(err, std::string("poll: ") + std::strerror(errno));
				return SourceEvent::kError;
			}
			if (n <= 0) {
				if (nowNs() < deadline)
					continue; // woke for the stall check
				++stats_.timeouts;
				return SourceEvent::kTimeout;
			}
			// The callback fills the ring before it counts, so a count seen here has
			// its entry (or is the disconnect's); the count is taken with the entry
			// below. A count with neither (none is expected) is dropped so the wait
			// cannot spin.
			if (ringTail_.load(std::memory_order_relaxed) ==
				ringHead_.load(std::memory_order_acquire) &&
			    !disconnected_.load(std::memory_order_acquire)) {
				uint64_t count;
				(void)!read(eventFd_, &count, sizeof count);
			}
			continue;
		}
		const uint32_t index = ring_[tail % ring_.size()];
		ringTail_.store(tail + 1, std::memory_order_release);
		uint64_t count;
		(void)!read(eventFd_, &count, sizeof count); // one count per ring entry (semaphore)
		--inFlight_;
		lastProgressNs_ = nowNs();

		Slot &slot = slots_[index];
		lc::Request *request = slot.request.get();
		if (request->status() == lc::Request::RequestCancelled)
			// Only stop() cancels requests; one cancelled while streaming means the
			// pipeline gave up on the device.
			return lost("the camera cancelled a request while streaming", err);
		const lc::FrameMetadata &md = slot.buffer->metadata();
		if (md.status != lc::FrameMetadata::FrameSuccess) {
			++stats_.corrupt;
			queue(slot);
			continue;
		}
		learnExposure(request->metadata());
		uint64_t t = md.timestamp;
		if (auto ts = request->metadata().get(lc::controls::SensorTimestamp))
			t = uint64_t(*ts);
		if (rebase_) {
			// Reopened: the camera counts from 0 again; the sequence goes on from the
			// last frame before the loss (the frames missed meanwhile are not known).
			seqOffset_ = haveLast_ ? lastSequence_ + 1 - md.sequence : 0;
			rebase_ = false;
		}
		const uint32_t seq = md.sequence + seqOffset_;
		if (haveLast_) {
			if (seq > lastSequence_ + 1)
				stats_.sequenceGaps += seq - lastSequence_ - 1;
			if (t <= lastNs_)
				++stats_.backwardsTime;
		}
		haveLast_ = true;
		lastSequence_ = seq;
		lastNs_ = t;

		*frame = {};
		frame->format = got_.format;
		frame->width = got_.width;
		frame->height = got_.height;
		frame->captureNs = t;
		frame->sequence = seq;
		frame->slot = int32_t(index);
		if (isRgb(wire_)) {
			rgbToYuyv(slot.plane[0], stride_[0], wire_ == PixelFormat::kBgr24,
				  got_.width, got_.height, slot.converted.data(), got_.width * 2);
			frame->plane[0] = slot.converted.data();
			frame->stride[0] = got_.width * 2;
		} else {
			for (int p = 0; p < 3; ++p) {
				frame->plane[p] = slot.plane[p];
				frame->stride[p] = slot.plane[p] ? stride_[p] : 0;
			}
		}
		slot.held = true;
		++stats_.frames;
		return SourceEvent::kFrame;
	}
}

void Source::release(const Frame &frame)
{
	if (frame.slot < 0 || size_t(frame.slot) >= slots_.size())
		return;
	Slot &slot = slots_[size_t(frame.slot)];
	if (!slot.held)
		return;
	slot.held = false;
	if (started_ && cameraRunning_ && !gone_)
		queue(slot); // a lost camera takes no more requests
}

// Stops streaming: libcamera completes what is queued as cancelled, through the callback;
// those completions are dropped here.
void Source::stopCamera()
{
	if (!cameraRunning_)
		return;
	cameraRunning_ = false;
	if (!zombie_ || disconnected_.load(std::memory_order_acquire))
		camera_->stop(); // a disconnected camera's stop() does nothing
	ringTail_.store(ringHead_.load(std::memory_order_acquire), std::memory_order_relaxed);
	inFlight_ = 0;
	lockPending_ = false;
	uint64_t count;
	while (read(eventFd_, &count, sizeof count) > 0) {
	}
}

void Source::stop()
{
	if (!started_)
		return;
	started_ = false;
	stopCamera();
}

// Frees what openCamera() made and lets the camera go (the manager stays).
void Source::closeCamera()
{
	if (zombie_ && !disconnected_.load(std::memory_order_acquire)) {
		// A camera lost without libcamera knowing is still running in its pipeline, which
		// libcamera 0.0.3 can neither stop nor tear down (it aborts): its objects are kept
		// for the life of the process, and so is the camera manager.
		static std::mutex graveMutex;
		static std::vector<std::shared_ptr<void>> grave;
		std::lock_guard<std::mutex> lock(graveMutex);
		camera_->requestCompleted.disconnect(this);
		camera_->disconnected.disconnect(this);
		if (cm_)
			cm_->cameraRemoved.disconnect(this);
		for (Slot &slot : slots_)
			(void)slot.request.release();
		slots_.clear();
		(void)allocator_.release();
		(void)config_.release();
		grave.push_back(camera_);
		grave.push_back(cm_);
		camera_.reset();
		stream_ = nullptr;
		acquired_ = false;
		cameraRunning_ = false;
		zombie_ = false;
		return; // the buffers stay mapped: the pipeline may still write them
	}
	stopCamera();
	if (camera_) {
		camera_->requestCompleted.disconnect(this);
		camera_->disconnected.disconnect(this);
	}
	if (cm_)
		cm_->cameraRemoved.disconnect(this);
	for (Slot &slot : slots_)
		slot.request.reset();
	slots_.clear();
	for (auto &[addr, len] : maps_)
		munmap(addr, len);
	maps_.clear();
	allocator_.reset();
	config_.reset();
	if (acquired_ && !zombie_)
		camera_->release();
	acquired_ = false;
	zombie_ = false;
	camera_.reset();
	stream_ = nullptr;
}

void Source::close()
{
	stop();
	closeCamera();
	gone_ = false;
	if (eventFd_ >= 0)
		::close(eventFd_);
	eventFd_ = -1;
	cm_.reset();
}

} // namespace

std::unique_ptr<LibcameraSource> makeLibcameraSource(const std::string &cameraId, std::string *)
{
	return std::make_unique<Source>(cameraId);
}

bool listLibcameraCameras(std::vector<std::string> *ids, std::string *err)
{
	auto cm = sharedManager(err);
	if (!cm)
		return false;
	ids->clear();
	for (const auto &c : cm->cameras())
		ids->push_back(c->id());
	return true;
}

bool describeLibcameraCameras(std::vector<LibcameraCameraInfo> *out, std::string *err)
{
	auto cm = sharedManager(err);
	if (!cm)
		return false;
	out->clear();
	for (const auto &c : cm->cameras()) {
		LibcameraCameraInfo info;
		info.id = c->id();
		const lc::ControlList &props = c->properties();
		if (auto m = props.get(lc::properties::Model))
			info.model = *m;
		if (auto l = props.get(lc::properties::Location))
			info.location = *l == lc::properties::CameraLocationFront  ? "front"
					: *l == lc::properties::CameraLocationBack ? "back"
										   : "external";
		// The stream's formats, as open() sees them (no need to acquire the camera).
		const std::vector<lc::StreamRole> roles{lc::StreamRole::VideoRecording};
		std::unique_ptr<lc::CameraConfiguration> config = c->generateConfiguration(roles);
		if (!config || config->size() != 1) {
			info.error = "the camera gives no video stream";
		} else {
			const lc::StreamFormats &formats = config->at(0).formats();
			for (const lc::PixelFormat &pf : formats.pixelformats()) {
				LibcameraCameraInfo::Format f;
				f.name = pf.toString();
				for (const FormatMap &m : kFormats)
					f.read = f.read || m.theirs == pf;
				const lc::SizeRange r = formats.range(pf);
				f.min = {int32_t(r.min.width), int32_t(r.min.height)};
				f.max = {int32_t(r.max.width), int32_t(r.max.height)};
				for (const lc::Size &sz : formats.sizes(pf))
					f.sizes.push_back({int32_t(sz.width), int32_t(sz.height)});
				info.formats.push_back(std::move(f));
			}
		}
		out->push_back(std::move(info));
	}
	return true;
}

std::string libcameraBackend()
{
	return "libcamera " + lc::CameraManager::version();
}

} // namespace mocapi::hal

#else // !MOCAPI_HAVE_LIBCAMERA

namespace mocapi::hal {

std::unique_ptr<LibcameraSource> makeLibcameraSource(const std::string &, std::string *err)
{
	*err =
	    "libcamera: mocapi was built without libcamera (install libcamera-dev and reconfigure)";
	return nullptr;
}

bool listLibcameraCameras(std::vector<std::string> *ids, std::string *err)
{
	ids->clear();
	*err =
	    "libcamera: mocapi was built without libcamera (install libcamera-dev and reconfigure)";
	return false;
}

bool describeLibcameraCameras(std::vector<LibcameraCameraInfo> *cameras, std::string *err)
{
	cameras->clear();
	*err =
	    "libcamera: mocapi was built without libcamera (install libcamera-dev and reconfigure)";
	return false;
}

std::string libcameraBackend()
{
	return "none (built without libcamera)";
}

} // namespace mocapi::hal

#endif
