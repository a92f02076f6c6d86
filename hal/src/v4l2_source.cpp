#include "hal/v4l2_source.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <linux/videodev2.h>
#include <poll.h>

#include "v4l2_mjpeg.hpp"

namespace mocapi::hal {

namespace {

constexpr uint64_t kFirstBackoffNs = 100'000'000;  // 0.1 s after the loss
constexpr uint64_t kMaxBackoffNs = 5'000'000'000;  // doubling up to 5 s
constexpr int kEagainBeforeSleep = 8;		   // spurious wake-ups tolerated back to back
constexpr uint64_t kEagainSleepNs = 1'000'000;	   // then 1 ms pauses, within the timeout

std::string sysText(int negErrno)
{
	return std::strerror(-negErrno);
}

std::string sizeText(int32_t w, int32_t h)
{
	return std::to_string(w) + "x" + std::to_string(h);
}

struct Layout {
	PixelFormat format;
	uint32_t fourcc;
};

constexpr Layout kUncompressed[] = {
    {PixelFormat::kYuyv, V4L2_PIX_FMT_YUYV},
    {PixelFormat::kUyvy, V4L2_PIX_FMT_UYVY},
    {PixelFormat::kNv12, V4L2_PIX_FMT_NV12},
    {PixelFormat::kNv21, V4L2_PIX_FMT_NV21},
};

bool isMjpeg(uint32_t fourcc)
{
	return fourcc == V4L2_PIX_FMT_MJPEG || fourcc == V4L2_PIX_FMT_JPEG;
}

PixelFormat layoutOf(uint32_t fourcc)
{
	for (const Layout &l : kUncompressed)
		if (l.fourcc == fourcc)
			return l.format;
	return PixelFormat::kMjpeg;
}

uint32_t fourccOf(PixelFormat f)
{
	for (const Layout &l : kUncompressed)
		if (l.format == f)
			return l.fourcc;
	return 0;
}

// Bytes of one uncompressed image of stride `stride` (plane 0).
uint64_t imageBytes(uint32_t fourcc, uint32_t stride, int32_t h)
{
	const uint64_t luma = uint64_t(stride) * uint64_t(h);
	return fourcc == V4L2_PIX_FMT_NV12 || fourcc == V4L2_PIX_FMT_NV21 ? luma + luma / 2 : luma;
}

uint32_t minStride(uint32_t fourcc, int32_t w)
{
	return fourcc == V4L2_PIX_FMT_NV12 || fourcc == V4L2_PIX_FMT_NV21 ? uint32_t(w)
									  : uint32_t(w) * 2;
}

// Frame rates compared as fractions: a/b >= c/d.
bool fpsAtLeast(uint64_t a, uint64_t b, uint64_t c, uint64_t d)
{
	return a * d >= c * b;
}

const char *extraName(uint32_t id)
{
	switch (id) {
	case V4L2_CID_BRIGHTNESS:
		return "brightness";
	case V4L2_CID_CONTRAST:
		return "contrast";
	case V4L2_CID_SATURATION:
		return "saturation";
	case V4L2_CID_HUE:
		return "hue";
	case V4L2_CID_GAMMA:
		return "gamma";
	case V4L2_CID_SHARPNESS:
		return "sharpness";
	case V4L2_CID_BACKLIGHT_COMPENSATION:
		return "backlight compensation";
	case V4L2_CID_FOCUS_ABSOLUTE:
		return "focus";
	default:
		return "control";
	}
}

} // namespace

const char *controlStatusName(ControlStatus s)
{
	switch (s) {
	case ControlStatus::kSet:
		return "set";
	case ControlStatus::kAdjusted:
		return "adjusted";
	case ControlStatus::kMissing:
		return "missing";
	case ControlStatus::kRefused:
		return "refused";
	}
	return "?";
}

V4l2Source::V4l2Source(V4l2Options options)
    : opt_(std::move(options)), io_(opt_.io ? opt_.io : &systemV4l2Io()), name_(opt_.path)
{
}

V4l2Source::~V4l2Source()
{
	stop();
	for (Slot &s : slots_)
		s.held = false;
	closeDevice();
	delete mjpeg_;
}

bool V4l2Source::decodes() const
{
	return isMjpeg(geo_.fourcc);
}

bool V4l2Source::anyStale() const
{
	return std::any_of(slots_.begin(), slots_.end(), [](const Slot &s) { return s.stale; });
}

bool V4l2Source::open(const FrameFormat &want, FrameFormat *got, std::string *err)
{
	if (opened_) {
		*err = name_ + ": already open";
		return false;
	}
	// Reopen by a stable link (by-path, else by-id) when the caller named the node itself;
	// a link the caller named (/dev/v4l/..., a udev rule's /dev/mocapi/cam-left) is kept.
	stablePath_ = opt_.path;
	std::error_code ec;
	if (opt_.path.rfind(opt_.v4lDir + "/", 0) != 0 && !std::filesystem::is_symlink(opt_.path, ec)) {
		const std::vector<std::string> links = stableNames(opt_.path, opt_.v4lDir);
		if (!links.empty())
			stablePath_ = links.front();
	}
	got_ = want;
	if (!openDevice(false, err)) {
		closeDevice();
		return false;
	}
	opened_ = true;
	*got = got_;
	return true;
}

bool V4l2Source::openDevice(bool reopen, std::string *err)
{
	const int fd = io_->open(stablePath_.c_str());
	if (fd < 0) {
		*err = stablePath_ + ": " + sysText(fd);
		return false;
	}
	fd_ = fd;
	v4l2_capability cap{};
	if (int r = io_->ioctl(fd_, VIDIOC_QUERYCAP, &cap); r < 0) {
		*err = name_ + ": not a V4L2 device (VIDIOC_QUERYCAP: " + sysText(r) + ")";
		return false;
	}
	const uint32_t caps =
	    (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
	card_.assign(reinterpret_cast<const char *>(cap.card),
		     strnlen(reinterpret_cast<const char *>(cap.card), sizeof cap.card));
	if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
		*err = name_ + " (" + card_ + "): not a video capture node" +
		       ((caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) ? " (multi-planar only)" : "") +
		       ((caps & V4L2_CAP_META_CAPTURE) ? " (a metadata node)" : "");
		return false;
	}
	if (!(caps & V4L2_CAP_STREAMING)) {
		*err = name_ + " (" + card_ + "): no streaming I/O";
		return false;
	}
	if (!selectInput(err))
		return false;
	FrameFormat want = got_;
	if (reopen) {
		want.wire = decodes() ? PixelFormat::kMjpeg : got_.format;
		want.format = got_.format;
	}
	const Geometry before = geo_;
	const FrameFormat gotBefore = got_;
	if (dv_ && !chooseDvTimings(want, err))
		return false;
	if (!negotiate(want, err))
		return false;
	if (reopen && (geo_.fourcc != before.fourcc || geo_.width != before.width ||
		       geo_.height != before.height || geo_.stride != before.stride ||
		       geo_.sizeImage > before.sizeImage || geo_.fpsNum != before.fpsNum ||
		       geo_.fpsDen != before.fpsDen)) {
		*err = name_ + ": after reopening the driver set " + fourccName(geo_.fourcc) + " " +
		       sizeText(geo_.width, geo_.height) + ", not " + fourccName(before.fourcc) +
		       " " + sizeText(before.width, before.height) + " as before";
		geo_ = before;
		got_ = gotBefore;
		return false;
	}
	applyControls();
	v4l2_event_subscription sub{};
	sub.type = V4L2_EVENT_SOURCE_CHANGE;
	(void)io_->ioctl(fd_, VIDIOC_SUBSCRIBE_EVENT, &sub); // optional: most webcams have none
	return mapBuffers(err);
}

bool V4l2Source::selectInput(std::string *err)
{
	if (opt_.input >= 0) {
		int index = opt_.input;
		if (int r = io_->ioctl(fd_, VIDIOC_S_INPUT, &index); r < 0) {
			*err = name_ + ": input " + std::to_string(opt_.input) + ": " + sysText(r);
			return false;
		}
	}
	dv_ = false;
	int index = 0;
	if (io_->ioctl(fd_, VIDIOC_G_INPUT, &index) < 0)
		return true; // drivers without inputs (many UVC ones answer ENOTTY)
	v4l2_input in{};
	in.index = uint32_t(index);
	if (io_->ioctl(fd_, VIDIOC_ENUMINPUT, &in) == 0)
		dv_ = (in.capabilities & V4L2_IN_CAP_DV_TIMINGS) != 0;
	return true;
}

// HDMI-style inputs: the picture size and rate are the DV timings', chosen from the ones the
// receiver lists (VIDIOC_ENUM_DV_TIMINGS): the wanted size, progressive, the rate nearest to
// the wanted one (the fastest when none is wanted).
bool V4l2Source::chooseDvTimings(const FrameFormat &want, std::string *err)
{
	v4l2_dv_timings cur{};
	if (want.width <= 0 || want.height <= 0) {
		if (int r = io_->ioctl(fd_, VIDIOC_G_DV_TIMINGS, &cur); r < 0) {
			*err = name_ + ": VIDIOC_G_DV_TIMINGS: " + sysText(r);
			return false;
		}
	} else {
		bool found = false;
		uint64_t bestScore = ~uint64_t(0);
		for (uint32_t i = 0; i < 512; ++i) {
			v4l2_enum_dv_timings e{};
			e.index = i;
			if (io_->ioctl(fd_, VIDIOC_ENUM_DV_TIMINGS, &e) < 0)
				break;
			const v4l2_bt_timings &bt = e.timings.bt;
			if (e.timings.type != V4L2_DV_BT_656_1120 || bt.interlaced ||
			    int32_t(bt.width) != want.width || int32_t(bt.height) != want.height)
				continue;
			const uint64_t total = uint64_t(V4L2_DV_BT_FRAME_WIDTH(&bt)) *
					       uint64_t(V4L2_DV_BT_FRAME_HEIGHT(&bt));
			if (total == 0)
				continue;
			// Rate in mHz, compared with the wanted one (0: prefer the fastest).
			const uint64_t mhz = bt.pixelclock * 1000 / total;
			const uint64_t wantMhz = want.fpsNum > 0 && want.fpsDen > 0
						     ? uint64_t(want.fpsNum) * 1000 / uint64_t(want.fpsDen)
						     : 0;
			const uint64_t score = wantMhz ? (mhz > wantMhz ? mhz - wantMhz : wantMhz - mhz)
						       : ~uint64_t(0) - mhz;
			if (score < bestScore) {
				bestScore = score;
				cur = e.timings;
				found = true;
			}
		}
		if (!found) {
			*err = name_ + ": the input lists no progressive DV timings of " +
			       sizeText(want.width, want.height);
			return false;
		}
		if (int r = io_->ioctl(fd_, VIDIOC_S_DV_TIMINGS, &cur); r < 0) {
			*err = name_ + ": VIDIOC_S_DV_TIMINGS " + sizeText(want.width, want.height) +
			       ": " + sysText(r);
			return false;
		}
	}
	dvWidth_ = cur.bt.width;
	dvHeight_ = cur.bt.height;
	dvPixelClock_ = cur.bt.pixelclock;
	// A receiver that can say what the source sends must agree, or the frames are garbage.
	v4l2_dv_timings sig{};
	const int r = io_->ioctl(fd_, VIDIOC_QUERY_DV_TIMINGS, &sig);
	if (r < 0 && r != -ENOTTY && r != -EINVAL) {
		*err = name_ + ": the input has no usable signal (" + sysText(r) + ")";
		return false;
	}
	if (r == 0 && (sig.bt.width != dvWidth_ || sig.bt.height != dvHeight_)) {
		*err = name_ + ": the input's signal is " +
		       sizeText(int32_t(sig.bt.width), int32_t(sig.bt.height)) + ", not " +
		       sizeText(int32_t(dvWidth_), int32_t(dvHeight_));
		return false;
	}
	return true;
}

bool V4l2Source::trySetFormat(uint32_t fourcc, int32_t w, int32_t h, Geometry *g,
			      std::string *err)
{
	v4l2_format f{};
	f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	f.fmt.pix.pixelformat = fourcc;
	f.fmt.pix.width = uint32_t(w);
	f.fmt.pix.height = uint32_t(h);
	f.fmt.pix.field = V4L2_FIELD_NONE;
	if (int r = io_->ioctl(fd_, VIDIOC_S_FMT, &f); r < 0) {
		*err = name_ + ": VIDIOC_S_FMT " + fourccName(fourcc) + " " + sizeText(w, h) + ": " +
		       sysText(r);
		return false;
	}
	// What the driver really set.
	const v4l2_pix_format &p = f.fmt.pix;
	const std::string set = fourccName(p.pixelformat) + " " +
				sizeText(int32_t(p.width), int32_t(p.height));
	if (p.pixelformat != fourcc) {
		*err = name_ + ": asked for " + fourccName(fourcc) + ", the driver set " + set;
		return false;
	}
	if (p.field != V4L2_FIELD_NONE && p.field != V4L2_FIELD_ANY) {
		*err = name_ + ": " + set + " is interlaced (field " + std::to_string(p.field) +
		       "); mocapi needs progressive frames";
		return false;
	}
	if (p.width == 0 || p.height == 0 || p.width > 8192 || p.height > 8192 ||
	    (p.width | p.height) & 1) {
		*err = name_ + ": the driver set " + set + " (mocapi needs an even size up to 8192)";
		return false;
	}
	g->fourcc = p.pixelformat;
	g->width = int32_t(p.width);
	g->height = int32_t(p.height);
	g->stride = p.bytesperline;
	g->sizeImage = p.sizeimage;
	if (isMjpeg(fourcc)) {
		if (p.sizeimage == 0) {
			*err = name_ + ": the driver set " + set + " with a zero image size";
			return false;
		}
		return true;
	}
	if (g->stride < minStride(fourcc, g->width)) {
		*err = name_ + ": the driver set " + set + " with " +
		       std::to_string(g->stride) + " bytes per line, fewer than one row";
		return false;
	}
	if (uint64_t(g->sizeImage) < imageBytes(fourcc, g->stride, g->height)) {
		*err = name_ + ": the driver set " + set + " with an image size of " +
		       std::to_string(g->sizeImage) + " bytes, short of " +
		       std::to_string(imageBytes(fourcc, g->stride, g->height));
		return false;
	}
	return true;
}

void V4l2Source::setFrameRate(const FrameFormat &want, Geometry *g)
{
	g->fpsNum = 0;
	g->fpsDen = 1;
	v4l2_streamparm parm{};
	parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	const bool canSet = io_->ioctl(fd_, VIDIOC_G_PARM, &parm) == 0 &&
			    (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME);
	if (canSet && want.fpsNum > 0 && want.fpsDen > 0) {
		v4l2_streamparm s{};
		s.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		s.parm.capture.timeperframe.numerator = uint32_t(want.fpsDen);
		s.parm.capture.timeperframe.denominator = uint32_t(want.fpsNum);
		(void)io_->ioctl(fd_, VIDIOC_S_PARM, &s); // the read-back below says what stuck
	}
	parm = {};
	parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (io_->ioctl(fd_, VIDIOC_G_PARM, &parm) == 0) {
		const v4l2_fract &t = parm.parm.capture.timeperframe;
		if (t.numerator > 0 && t.denominator > 0) {
			g->fpsNum = t.denominator;
			g->fpsDen = t.numerator;
			return;
		}
	}
	if (dv_ && dvWidth_ > 0) {
		// The DV timings' rate: pixel clock / (total width x total height), in mHz.
		v4l2_dv_timings cur{};
		if (io_->ioctl(fd_, VIDIOC_G_DV_TIMINGS, &cur) == 0) {
			const uint64_t total = uint64_t(V4L2_DV_BT_FRAME_WIDTH(&cur.bt)) *
					       uint64_t(V4L2_DV_BT_FRAME_HEIGHT(&cur.bt));
			if (total > 0) {
				g->fpsNum = uint32_t(cur.bt.pixelclock * 1000 / total);
				g->fpsDen = 1000;
			}
		}
	}
}

namespace {

struct Support {
	bool known = false; // the driver enumerates sizes
	bool size = false;  // the wanted size is listed
	bool fps = false;   // ... with the wanted rate (or faster)
};

Support probe(V4l2Io &io, int fd, uint32_t fourcc, const FrameFormat &want)
{
	Support s;
	for (uint32_t i = 0; i < 256; ++i) {
		v4l2_frmsizeenum fs{};
		fs.index = i;
		fs.pixel_format = fourcc;
		if (io.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &fs) < 0)
			break;
		s.known = true;
		bool match = false;
		if (fs.type == V4L2_FRMSIZE_TYPE_DISCRETE)
			match = int32_t(fs.discrete.width) == want.width &&
				int32_t(fs.discrete.height) == want.height;
		else {
			const v4l2_frmsize_stepwise &w = fs.stepwise;
			const auto in = [](int32_t v, uint32_t lo, uint32_t hi, uint32_t step) {
				return v >= int32_t(lo) && v <= int32_t(hi) &&
				       (step <= 1 || (uint32_t(v) - lo) % step == 0);
			};
			match = in(want.width, w.min_width, w.max_width, w.step_width) &&
				in(want.height, w.min_height, w.max_height, w.step_height);
		}
		if (!match)
			continue;
		s.size = true;
		if (want.fpsNum <= 0 || want.fpsDen <= 0) {
			s.fps = true;
			return s;
		}
		bool anyInterval = false;
		for (uint32_t k = 0; k < 256; ++k) {
			v4l2_frmivalenum fi{};
			fi.index = k;
			fi.pixel_format = fourcc;
			fi.width = uint32_t(want.width);
			fi.height = uint32_t(want.height);
			if (io.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &fi) < 0)
				break;
			anyInterval = true;
			// The fastest rate this entry allows: 1 / shortest interval.
			const v4l2_fract t =
			    fi.type == V4L2_FRMIVAL_TYPE_DISCRETE ? fi.discrete : fi.stepwise.min;
			if (t.numerator > 0 &&
			    fpsAtLeast(t.denominator, t.numerator, uint64_t(want.fpsNum),
				       uint64_t(want.fpsDen)))
				s.fps = true;
			if (fi.type != V4L2_FRMIVAL_TYPE_DISCRETE)
				break;
		}
		if (!anyInterval)
			s.fps = true; // rates not listed: S_PARM will tell
		return s;
	}
	return s;
}

} // namespace

// Candidates in order: the wanted layout, the other uncompressed ones, MJPEG last (or only
// MJPEG when asked for). The first the device lists with the wanted size and rate wins; else
// the first with the size (a slower rate); else the first it lists at all (the driver's
// nearest size).
bool V4l2Source::negotiate(const FrameFormat &want, std::string *err)
{
	std::array<uint32_t, 16> listed{};
	int nListed = 0;
	for (uint32_t i = 0; i < 64 && nListed < int(listed.size()); ++i) {
		v4l2_fmtdesc d{};
		d.index = i;
		d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		if (io_->ioctl(fd_, VIDIOC_ENUM_FMT, &d) < 0)
			break;
		listed[size_t(nListed++)] = d.pixelformat;
	}
	const auto lists = [&](uint32_t fourcc) {
		return std::find(listed.begin(), listed.begin() + nListed, fourcc) !=
		       listed.begin() + nListed;
	};
	const bool askMjpeg = want.wire == PixelFormat::kMjpeg || want.format == PixelFormat::kMjpeg;
	std::array<uint32_t, 6> order{};
	int nOrder = 0;
	const auto add = [&](uint32_t f) {
		if (f && lists(f) &&
		    std::find(order.begin(), order.begin() + nOrder, f) == order.begin() + nOrder)
			order[size_t(nOrder++)] = f;
	};
	if (!askMjpeg) {
		add(fourccOf(want.format));
		for (const Layout &l : kUncompressed)
			add(l.fourcc);
	}
	if (askMjpeg || opt_.allowMjpeg) {
		add(V4L2_PIX_FMT_MJPEG);
		add(V4L2_PIX_FMT_JPEG);
	}
	if (nOrder == 0) {
		std::string names;
		for (int i = 0; i < nListed; ++i)
			names += (i ? ", " : "") + fourccName(listed[size_t(i)]);
		*err = name_ + ": offers " + (names.empty() ? std::string("no formats") : names) +
		       "; mocapi reads YUYV, UYVY, NV12, NV21" +
		       (askMjpeg || opt_.allowMjpeg ? " or MJPEG" : "");
		return false;
	}
	int32_t w = want.width, h = want.height;
	if (dv_) {
		w = int32_t(dvWidth_);
		h = int32_t(dvHeight_);
	}
	if (w <= 0 || h <= 0) {
		v4l2_format f{};
		f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		if (io_->ioctl(fd_, VIDIOC_G_FMT, &f) == 0) {
			w = int32_t(f.fmt.pix.width);
			h = int32_t(f.fmt.pix.height);
		}
	}
	FrameFormat sized = want;
	sized.width = w;
	sized.height = h;
	int pick = -1, sizeOnly = -1;
	for (int i = 0; i < nOrder && pick < 0; ++i) {
		const Support s = probe(*io_, fd_, order[size_t(i)], sized);
		if (!s.known || (s.size && s.fps))
			pick = i;
		else if (s.size && sizeOnly < 0)
			sizeOnly = i;
	}
	if (pick < 0)
		pick = sizeOnly >= 0 ? sizeOnly : 0;
	// The pick first, then the others in order, should the driver refuse it.
	std::rotate(order.begin(), order.begin() + pick, order.begin() + pick + 1);
	Geometry g;
	uint32_t fourcc = 0;
	std::string firstErr;
	for (int i = 0; i < nOrder && !fourcc; ++i) {
		std::string why;
		const uint32_t f = order[size_t(i)];
		if (isMjpeg(f) && !MjpegDecoder::available()) {
			MjpegDecoder none;
			(void)none.init(2, 2, PixelFormat::kI422, &why);
			why = name_ + ": " + sizeText(w, h) + " needs MJPEG here; " + why;
		} else if (trySetFormat(f, w, h, &g, &why)) {
			fourcc = f;
			break;
		}
		if (firstErr.empty())
			firstErr = why;
	}
	if (!fourcc) {
		*err = firstErr;
		return false;
	}
	setFrameRate(want, &g);
	geo_ = g;
	got_.width = g.width;
	got_.height = g.height;
	got_.fpsNum = int32_t(g.fpsNum);
	got_.fpsDen = int32_t(g.fpsDen);
	got_.wireBytes = g.sizeImage;
	if (isMjpeg(fourcc)) {
		got_.wire = PixelFormat::kMjpeg;
		got_.format = want.format == PixelFormat::kI420 ? PixelFormat::kI420
								 : PixelFormat::kI422;
		got_.stride = g.width;
		if (!mjpeg_)
			mjpeg_ = new MjpegDecoder;
		if (!mjpeg_->init(g.width, g.height, got_.format, err)) {
			*err = name_ + ": " + *err;
			return false;
		}
	} else {
		got_.format = got_.wire = layoutOf(fourcc);
		got_.stride = int32_t(g.stride);
	}
	return true;
}

void V4l2Source::applyControl(uint32_t id, const char *name, int32_t value)
{
	if (controlCount_ >= kMaxControls)
		return;
	ControlResult &c = controls_[size_t(controlCount_++)];
	c = ControlResult{};
	c.id = id;
	c.name = name;
	c.want = value;
	v4l2_queryctrl q{};
	q.id = id;
	if (io_->ioctl(fd_, VIDIOC_QUERYCTRL, &q) < 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED)) {
		c.status = ControlStatus::kMissing;
		return;
	}
	if (q.flags & V4L2_CTRL_FLAG_READ_ONLY) {
		c.status = ControlStatus::kRefused;
		c.error = EACCES;
	} else {
		// Within the control's range and on its step, so a driver that rejects
		// out-of-range values still gets the nearest one.
		int32_t v = std::clamp(value, q.minimum, std::max(q.minimum, q.maximum));
		if (q.step > 1)
			v = q.minimum + (v - q.minimum) / q.step * q.step;
		v4l2_control s{id, v};
		if (int r = io_->ioctl(fd_, VIDIOC_S_CTRL, &s); r < 0) {
			c.status = ControlStatus::kRefused;
			c.error = -r;
		}
	}
	v4l2_control g{id, 0};
	if (int r = io_->ioctl(fd_, VIDIOC_G_CTRL, &g); r < 0) {
		if (c.status != ControlStatus::kRefused) {
			c.status = ControlStatus::kRefused;
			c.error = -r;
		}
		return;
	}
	c.got = g.value;
	if (c.status != ControlStatus::kRefused)
		c.status = g.value == value ? ControlStatus::kSet : ControlStatus::kAdjusted;
}

// Automatic modes off first: UVC cameras refuse manual values while they are on.
void V4l2Source::applyControls()
{
	const CameraSettings &s = opt_.settings;
	controlCount_ = 0;
	if (s.manual) {
		applyControl(V4L2_CID_EXPOSURE_AUTO, "auto exposure", V4L2_EXPOSURE_MANUAL);
		applyControl(V4L2_CID_EXPOSURE_AUTO_PRIORITY, "exposure auto-priority", 0);
		applyControl(V4L2_CID_AUTOGAIN, "auto gain", 0);
		applyControl(V4L2_CID_AUTO_WHITE_BALANCE, "auto white balance", 0);
		applyControl(V4L2_CID_FOCUS_AUTO, "auto focus", 0); // refocusing moves the image
	}
	if (s.exposure >= 0)
		applyControl(V4L2_CID_EXPOSURE_ABSOLUTE, "exposure (100 us)", s.exposure);
	if (s.gain >= 0)
		applyControl(V4L2_CID_GAIN, "gain", s.gain);
	if (s.whiteBalanceK >= 0)
		applyControl(V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white balance (K)",
			     s.whiteBalanceK);
	if (s.powerLineHz == 50 || s.powerLineHz == 60)
		applyControl(V4L2_CID_POWER_LINE_FREQUENCY, "power-line frequency",
			     s.powerLineHz == 50 ? V4L2_CID_POWER_LINE_FREQUENCY_50HZ
						 : V4L2_CID_POWER_LINE_FREQUENCY_60HZ);
	for (int i = 0; i < std::min<int>(s.extraCount, CameraSettings::kMaxExtra); ++i)
		applyControl(s.extra[size_t(i)].id, extraName(s.extra[size_t(i)].id),
			     s.extra[size_t(i)].value);
}

bool V4l2Source::mapBuffers(std::string *err)
{
	v4l2_requestbuffers rb{};
	rb.count = uint32_t(std::clamp(opt_.buffers, 2, kMaxBuffers));
	rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	rb.memory = V4L2_MEMORY_MMAP;
	if (int r = io_->ioctl(fd_, VIDIOC_REQBUFS, &rb); r < 0) {
		*err = name_ + ": VIDIOC_REQBUFS: " + sysText(r);
		return false;
	}
	if (rb.count < 2) {
		*err = name_ + ": the driver gave " + std::to_string(rb.count) +
		       " buffers; streaming needs at least 2";
		return false;
	}
	const int n = std::min<int>(int(rb.count), kMaxBuffers);
	for (int i = 0; i < n; ++i) {
		Slot &s = slots_[size_t(i)];
		if (s.stale) {
			*err = name_ + ": a frame of the lost device is still held";
			return false;
		}
		v4l2_buffer b{};
		b.index = uint32_t(i);
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		if (int r = io_->ioctl(fd_, VIDIOC_QUERYBUF, &b); r < 0) {
			*err = name_ + ": VIDIOC_QUERYBUF: " + sysText(r);
			return false;
		}
		if (!decodes() &&
		    uint64_t(b.length) < imageBytes(geo_.fourcc, geo_.stride, geo_.height)) {
			*err = name_ + ": buffer " + std::to_string(i) + " holds " +
			       std::to_string(b.length) + " bytes, less than one image";
			return false;
		}
		void *p = io_->mmap(fd_, b.length, int64_t(b.m.offset));
		if (!p) {
			*err = name_ + ": mmap of buffer " + std::to_string(i) + " failed";
			return false;
		}
		s = Slot{};
		s.map = static_cast<uint8_t *>(p);
		s.length = b.length;
	}
	bufferCount_ = n;
	if (decodes()) {
		planeBytes_ = mjpeg_->planeBytes();
		if (decoded_.size() < size_t(n) * planeBytes_)
			decoded_.assign(size_t(n) * planeBytes_, 0);
	}
	return true;
}

void V4l2Source::closeDevice()
{
	for (int i = 0; i < bufferCount_; ++i) {
		Slot &s = slots_[size_t(i)];
		if (!s.map)
			continue;
		if (s.held) {
			s.stale = true; // still read by the caller: unmapped on release()
			s.queued = false;
			continue;
		}
		io_->munmap(s.map, s.length);
		s = Slot{};
	}
	bufferCount_ = 0;
	if (fd_ >= 0)
		io_->close(fd_);
	fd_ = -1;
}

bool V4l2Source::queueAll(std::string *err)
{
	for (int i = 0; i < bufferCount_; ++i) {
		Slot &s = slots_[size_t(i)];
		if (s.queued || s.held)
			continue;
		v4l2_buffer b{};
		b.index = uint32_t(i);
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		if (int r = io_->ioctl(fd_, VIDIOC_QBUF, &b); r < 0) {
			*err = name_ + ": VIDIOC_QBUF: " + sysText(r);
			return false;
		}
		s.queued = true;
	}
	return true;
}

bool V4l2Source::streamOn(std::string *err)
{
	if (!queueAll(err))
		return false;
	int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (int r = io_->ioctl(fd_, VIDIOC_STREAMON, &type); r < 0) {
		*err = name_ + ": VIDIOC_STREAMON: " + sysText(r);
		return false;
	}
	haveLast_ = false;
	return true;
}

bool V4l2Source::start(std::string *err)
{
	if (!opened_) {
		*err = name_ + ": start() before open()";
		return false;
	}
	if (streaming_)
		return true;
	if (gone_) { // streams once it is back
		streaming_ = true;
		return true;
	}
	if (!streamOn(err))
		return false;
	streaming_ = true;
	return true;
}

void V4l2Source::stop()
{
	if (!streaming_)
		return;
	streaming_ = false;
	if (fd_ < 0)
		return;
	int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	(void)io_->ioctl(fd_, VIDIOC_STREAMOFF, &type); // returns every buffer to us
	for (int i = 0; i < bufferCount_; ++i)
		slots_[size_t(i)].queued = false;
}

void V4l2Source::requeue(int index)
{
	Slot &s = slots_[size_t(index)];
	if (!streaming_ || fd_ < 0 || s.queued)
		return;
	v4l2_buffer b{};
	b.index = uint32_t(index);
	b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	b.memory = V4L2_MEMORY_MMAP;
	if (io_->ioctl(fd_, VIDIOC_QBUF, &b) == 0)
		s.queued = true; // a failure shows up as a lost device on the next poll
}

void V4l2Source::release(const Frame &frame)
{
	if (frame.slot < 0 || frame.slot >= kMaxBuffers)
		return;
	Slot &s = slots_[size_t(frame.slot)];
	if (!s.held)
		return;
	s.held = false;
	if (s.stale) {
		io_->munmap(s.map, s.length);
		s = Slot{};
		return;
	}
	requeue(frame.slot);
}

// The device went away (disconnect) or changed its format by itself: reported once, then
// reopened on later next() calls.
SourceEvent V4l2Source::lost(bool disconnect, const std::string &why, std::string *err)
{
	closeDevice();
	gone_ = true;
	backoffNs_ = kFirstBackoffNs;
	nextAttemptNs_ = io_->nowNs() + backoffNs_;
	reconnectError_.clear();
	*err = why;
	if (disconnect) {
		++stats_.disconnects;
		return SourceEvent::kDisconnected;
	}
	return SourceEvent::kError;
}

SourceEvent V4l2Source::reconnect(int timeoutMs, uint64_t deadline)
{
	uint64_t now = io_->nowNs();
	if (anyStale() || now < nextAttemptNs_) {
		const uint64_t until = anyStale() ? deadline : std::min(deadline, nextAttemptNs_);
		if (until > now)
			io_->sleepNs(until - now);
		now = io_->nowNs();
		if (anyStale() || now < nextAttemptNs_) {
			++stats_.timeouts;
			return SourceEvent::kTimeout;
		}
	}
	std::string why;
	const bool ok = openDevice(true, &why) && (!streaming_ || streamOn(&why));
	if (!ok) {
		closeDevice();
		reconnectError_ = why;
		backoffNs_ = std::min(backoffNs_ * 2, kMaxBackoffNs);
		nextAttemptNs_ = io_->nowNs() + backoffNs_;
		++stats_.timeouts;
		return SourceEvent::kTimeout;
	}
	(void)timeoutMs;
	gone_ = false;
	reconnectError_.clear();
	rebase_ = true;
	++stats_.reconnects;
	return SourceEvent::kFrame; // not handed out: the caller goes on to poll
}

// After V4L2_EVENT_SOURCE_CHANGE: does the driver still deliver what open() reported?
bool V4l2Source::formatStillOurs(std::string *why)
{
	v4l2_format f{};
	f.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	if (int r = io_->ioctl(fd_, VIDIOC_G_FMT, &f); r < 0) {
		*why = name_ + ": VIDIOC_G_FMT: " + sysText(r);
		return false;
	}
	const v4l2_pix_format &p = f.fmt.pix;
	if (p.pixelformat != geo_.fourcc || int32_t(p.width) != geo_.width ||
	    int32_t(p.height) != geo_.height || p.bytesperline != geo_.stride) {
		*why = name_ + ": the driver changed the format from " + fourccName(geo_.fourcc) +
		       " " + sizeText(geo_.width, geo_.height) + " to " +
		       fourccName(p.pixelformat) + " " +
		       sizeText(int32_t(p.width), int32_t(p.height));
		return false;
	}
	if (dv_) {
		v4l2_dv_timings t{};
		const int r = io_->ioctl(fd_, VIDIOC_QUERY_DV_TIMINGS, &t);
		if (r < 0 && r != -ENOTTY && r != -EINVAL) {
			*why = name_ + ": the input lost its signal (" + sysText(r) + ")";
			return false;
		}
		if (r == 0 && (t.bt.width != dvWidth_ || t.bt.height != dvHeight_ ||
			       t.bt.pixelclock != dvPixelClock_)) {
			*why = name_ + ": the input's timings changed from " +
			       sizeText(int32_t(dvWidth_), int32_t(dvHeight_)) + " to " +
			       sizeText(int32_t(t.bt.width), int32_t(t.bt.height));
			return false;
		}
	}
	return true;
}

bool V4l2Source::fill(int index, uint32_t bytesUsed, Frame *frame)
{
	Slot &s = slots_[size_t(index)];
	const uint8_t *base = s.map;
	frame->width = geo_.width;
	frame->height = geo_.height;
	frame->format = got_.format;
	frame->plane[1] = frame->plane[2] = nullptr;
	frame->stride[1] = frame->stride[2] = 0;
	if (decodes()) {
		uint8_t *dst = decoded_.data() + size_t(index) * planeBytes_;
		if (!mjpeg_->decode(base, std::min<size_t>(bytesUsed, s.length), dst))
			return false;
		for (int p = 0; p < 3; ++p) {
			frame->plane[p] = dst + mjpeg_->planeOffset(p);
			frame->stride[p] = p == 0 ? geo_.width : geo_.width / 2;
		}
		return true;
	}
	if (uint64_t(bytesUsed) < imageBytes(geo_.fourcc, geo_.stride, geo_.height))
		return false;
	frame->plane[0] = base;
	frame->stride[0] = int32_t(geo_.stride);
	if (geo_.fourcc == V4L2_PIX_FMT_NV12 || geo_.fourcc == V4L2_PIX_FMT_NV21) {
		frame->plane[1] = base + size_t(geo_.stride) * size_t(geo_.height);
		frame->stride[1] = int32_t(geo_.stride);
	}
	return true;
}

SourceEvent V4l2Source::next(int timeoutMs, Frame *frame, std::string *err)
{
	if (!opened_) {
		*err = name_ + ": next() before open()";
		return SourceEvent::kError;
	}
	if (!streaming_) {
		*err = name_ + ": next() before start()";
		return SourceEvent::kError;
	}
	const uint64_t deadline = io_->nowNs() + uint64_t(std::max(timeoutMs, 0)) * 1'000'000;
	if (gone_) {
		const SourceEvent e = reconnect(timeoutMs, deadline);
		if (e != SourceEvent::kFrame)
			return e;
	}
	int eagain = 0;
	for (;;) {
		const uint64_t now = io_->nowNs();
		const int waitMs = now >= deadline ? 0 : int((deadline - now + 999'999) / 1'000'000);
		short rev = 0;
		const int pr = io_->poll(fd_, POLLIN | POLLPRI, waitMs, &rev);
		if (pr < 0) {
			*err = name_ + ": poll: " + sysText(pr);
			return SourceEvent::kError;
		}
		if (pr == 0) {
			if (io_->nowNs() < deadline)
				continue; // woke early (the clock is coarser than the poll)
			++stats_.timeouts;
			return SourceEvent::kTimeout;
		}
		if (rev & POLLPRI) {
			bool changed = false;
			v4l2_event ev{};
			while (io_->ioctl(fd_, VIDIOC_DQEVENT, &ev) == 0)
				changed = changed || ev.type == V4L2_EVENT_SOURCE_CHANGE;
			std::string why;
			if (changed && !formatStillOurs(&why))
				return lost(false, why, err);
		}
		if (!(rev & (POLLIN | POLLERR | POLLHUP)))
			continue;
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		const int r = io_->ioctl(fd_, VIDIOC_DQBUF, &b);
		if (r == -EAGAIN) {
			if (rev & (POLLERR | POLLHUP))
				return lost(true, name_ + ": the device reports an error or hang-up",
					    err);
			if (++eagain > kEagainBeforeSleep) {
				if (io_->nowNs() >= deadline) {
					++stats_.timeouts;
					return SourceEvent::kTimeout;
				}
				io_->sleepNs(kEagainSleepNs);
			}
			continue;
		}
		if (r < 0) {
			if (r == -ENODEV || r == -EIO || r == -EPIPE || r == -ENXIO)
				return lost(true, name_ + ": " + sysText(r), err);
			*err = name_ + ": VIDIOC_DQBUF: " + sysText(r);
			return SourceEvent::kError;
		}
		if (b.index >= uint32_t(bufferCount_)) {
			*err = name_ + ": the driver returned buffer " + std::to_string(b.index) +
			       " of " + std::to_string(bufferCount_);
			return SourceEvent::kError;
		}
		const int index = int(b.index);
		slots_[size_t(index)].queued = false;
		// Sequence: frames the driver counted but never delivered.
		if (haveLast_ && b.sequence > lastDriverSeq_ + 1)
			stats_.sequenceGaps += b.sequence - lastDriverSeq_ - 1;
		const uint32_t driverSeq = b.sequence;
		if (rebase_ || !haveLast_) {
			seqOffset_ = (stats_.frames + stats_.corrupt > 0 ? lastSeq_ + 1 : 0) - driverSeq;
			rebase_ = false;
		}
		lastDriverSeq_ = driverSeq;
		haveLast_ = true;
		lastSeq_ = driverSeq + seqOffset_;
		if ((b.flags & V4L2_BUF_FLAG_ERROR) || !fill(index, b.bytesused, frame)) {
			++stats_.corrupt;
			requeue(index);
			continue;
		}
		uint64_t ts = uint64_t(b.timestamp.tv_sec) * 1'000'000'000 +
			      uint64_t(b.timestamp.tv_usec) * 1'000;
		if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC ||
		    ts == 0)
			ts = io_->nowNs();
		if (stats_.frames > 0 && ts <= lastNs_)
			++stats_.backwardsTime;
		lastNs_ = ts;
		frame->captureNs = ts;
		frame->sequence = lastSeq_;
		frame->slot = index;
		slots_[size_t(index)].held = true;
		++stats_.frames;
		return SourceEvent::kFrame;
	}
}

} // namespace mocapi::hal
