// hal::LibcameraSource (hal/libcamera_source.hpp). MOCAPI_HAVE_LIBCAMERA comes from
// hal/CMakeLists.txt.
#include "hal/libcamera_source.hpp"

#if MOCAPI_HAVE_LIBCAMERA

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <libcamera/version.h>

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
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

private:
	struct Slot {
		std::unique_ptr<lc::Request> request;
		lc::FrameBuffer *buffer = nullptr;
		const uint8_t *plane[3] = {nullptr, nullptr, nullptr};
		std::vector<uint8_t> converted; // YUYV of an RGB frame
	};

	void close();
	bool fail(std::string *err, const std::string &what)
	{
		*err = name_ + ": " + what;
		return false;
	}
	void onRequestCompleted(lc::Request *request);
	void onDisconnected();
	void queue(Slot &slot);
	void learnExposure(const lc::ControlList &metadata);

	std::string id_;
	std::string name_;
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
	bool started_ = false;

	// Completed requests: written by libcamera's thread (the only producer), read by next()
	// (the only consumer). A request is in flight at most once, so slots_.size() entries
	// never overflow.
	std::vector<uint32_t> ring_;
	std::atomic<uint32_t> ringHead_{0}; // producer
	std::atomic<uint32_t> ringTail_{0}; // consumer
	std::atomic<bool> disconnected_{false};
	bool disconnectReported_ = false;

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
	if (id_.empty())
		name_ = "libcamera:" + camera_->id();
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

	eventFd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK | EFD_SEMAPHORE);
	if (eventFd_ < 0)
		return fail(err, std::string("eventfd: ") + std::strerror(errno));
	camera_->requestCompleted.connect(this, &Source::onRequestCompleted);
	camera_->disconnected.connect(this, &Source::onDisconnected);
	*got = got_;
	return true;
}

bool Source::start(std::string *err)
{
	if (!camera_ || !stream_)
		return fail(err, "start before open");
	if (started_)
		return true;
	lc::ControlList controls(lc::controls::controls);
	if (frameDurationUs_ > 0) {
		const int64_t limits[2] = {frameDurationUs_, frameDurationUs_};
		controls.set(lc::controls::FrameDurationLimits, lc::Span<const int64_t, 2>(limits));
	}
	if (const int r = camera_->start(&controls); r != 0)
		return fail(err, std::string("start failed: ") + std::strerror(-r));
	started_ = true;
	for (Slot &slot : slots_)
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
	if (camera_->queueRequest(slot.request.get()) != 0)
		++stats_.corrupt;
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

SourceEvent Source::next(int timeoutMs, Frame *frame, std::string *err)
{
	if (!started_) {
		fail(err, "next() before start()");
		return SourceEvent::kError;
	}
	for (;;) {
		if (disconnected_.load(std::memory_order_acquire)) {
			if (!disconnectReported_) {
				disconnectReported_ = true;
				++stats_.disconnects;
			}
			fail(err, "the camera was disconnected");
			return SourceEvent::kDisconnected;
		}
		const uint32_t tail = ringTail_.load(std::memory_order_relaxed);
		if (tail == ringHead_.load(std::memory_order_acquire)) {
			pollfd p{eventFd_, POLLIN, 0};
			const int n = poll(&p, 1, timeoutMs);
			if (n < 0 && errno != EINTR) {
				fail(err, std::string("poll: ") + std::strerror(errno));
				return SourceEvent::kError;
			}
			if (n <= 0) {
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

		Slot &slot = slots_[index];
		lc::Request *request = slot.request.get();
		if (request->status() == lc::Request::RequestCancelled) {
			if (started_)
				queue(slot);
			continue;
		}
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
		if (haveLast_) {
			if (md.sequence > lastSequence_ + 1)
				stats_.sequenceGaps += md.sequence - lastSequence_ - 1;
			if (t <= lastNs_)
				++stats_.backwardsTime;
		}
		haveLast_ = true;
		lastSequence_ = md.sequence;
		lastNs_ = t;

		*frame = {};
		frame->format = got_.format;
		frame->width = got_.width;
		frame->height = got_.height;
		frame->captureNs = t;
		frame->sequence = md.sequence;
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
		++stats_.frames;
		return SourceEvent::kFrame;
	}
}

void Source::release(const Frame &frame)
{
	if (frame.slot < 0 || size_t(frame.slot) >= slots_.size() || !started_)
		return;
	queue(slots_[size_t(frame.slot)]);
}

void Source::stop()
{
	if (!started_)
		return;
	started_ = false;
	camera_->stop(); // completes what is queued as cancelled, through the callback
	ringTail_.store(ringHead_.load(std::memory_order_acquire), std::memory_order_relaxed);
	uint64_t count;
	while (read(eventFd_, &count, sizeof count) > 0) {
	}
}

void Source::close()
{
	stop();
	if (camera_) {
		camera_->requestCompleted.disconnect(this);
		camera_->disconnected.disconnect(this);
	}
	for (Slot &slot : slots_)
		slot.request.reset();
	slots_.clear();
	for (auto &[addr, len] : maps_)
		munmap(addr, len);
	maps_.clear();
	allocator_.reset();
	config_.reset();
	if (acquired_)
		camera_->release();
	acquired_ = false;
	camera_.reset();
	stream_ = nullptr;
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

std::string libcameraBackend()
{
	return "none (built without libcamera)";
}

} // namespace mocapi::hal

#endif
