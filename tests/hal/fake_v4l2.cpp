#include "fake_v4l2.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <poll.h>

namespace mocapi::test {

namespace {

uint32_t strideOf(uint32_t fourcc, uint32_t w)
{
	return fourcc == V4L2_PIX_FMT_NV12 || fourcc == V4L2_PIX_FMT_NV21 ? w : fourcc ==
	       V4L2_PIX_FMT_MJPEG ? 0 : 2 * w;
}

uint32_t sizeOf(uint32_t fourcc, uint32_t stride, uint32_t w, uint32_t h)
{
	if (fourcc == V4L2_PIX_FMT_MJPEG)
		return w * h; // the largest compressed frame the fake accepts
	if (fourcc == V4L2_PIX_FMT_NV12 || fourcc == V4L2_PIX_FMT_NV21)
		return stride * h * 3 / 2;
	return stride * h;
}

} // namespace

FakeV4l2::FakeV4l2()
{
	modes = {{V4L2_PIX_FMT_YUYV, 640, 480, {30, 15}}, {V4L2_PIX_FMT_YUYV, 320, 240, {60, 30}}};
}

void FakeV4l2::changeFormat(uint32_t w, uint32_t h, bool sticky)
{
	changed_ = true;
	sticky_ = sticky;
	changedW_ = w;
	changedH_ = h;
	script.push_front(Step{Step::kSourceChange});
}

void FakeV4l2::resetControls()
{
	for (auto &[id, c] : controls)
		c.value = c.def;
}

void FakeV4l2::updatePresence()
{
	if (!present_ && replugAt_ && now >= replugAt_) {
		present_ = true;
		replugAt_ = 0;
	}
}

bool FakeV4l2::alive(int fd) const
{
	auto it = openFds_.find(fd);
	return it != openFds_.end() && it->second == generation_ && present_;
}

int FakeV4l2::open(const char *path)
{
	updatePresence();
	if (!paths.count(path))
		return -ENOENT;
	if (!present_)
		return -ENOENT;
	++opens;
	openTimes.push_back(now);
	const int fd = nextFd_++;
	openFds_[fd] = generation_;
	if (fmt_.pixelformat == 0) {
		fmt_.pixelformat = modes.at(0).fourcc;
		fmt_.width = modes[0].width;
		fmt_.height = modes[0].height;
		setFormat(&fmt_);
	}
	return fd;
}

void FakeV4l2::close(int fd)
{
	if (openFds_.erase(fd) && openFds_.empty()) {
		// Last user gone: the driver frees its buffers (mappings stay until munmap).
		buffers_.clear();
		queue_.clear();
		streaming_ = false;
	}
}

void FakeV4l2::setFormat(v4l2_pix_format *p)
{
	// The listed size of that format, else its first one (the driver's nearest).
	const Mode *best = nullptr;
	for (const Mode &m : modes)
		if (m.fourcc == p->pixelformat &&
		    (!best || (m.width == p->width && m.height == p->height)))
			if (!best || !(best->width == p->width && best->height == p->height))
				best = &m;
	if (!best)
		best = &modes.at(0); // like drivers: an unknown fourcc becomes the default one
	fmt_ = {};
	fmt_.pixelformat = best->fourcc;
	fmt_.width = best->width;
	fmt_.height = best->height;
	fmt_.field = V4L2_FIELD_NONE;
	fmt_.bytesperline = strideOf(best->fourcc, best->width);
	if (fmt_.bytesperline)
		fmt_.bytesperline += strideExtra;
	fmt_.sizeimage = sizeOf(best->fourcc, fmt_.bytesperline, best->width, best->height);
	fpsNow_ = best->fps.empty() ? 0 : best->fps.front();
	*p = fmt_;
}

int FakeV4l2::dqbuf(v4l2_buffer *b)
{
	if (eagainLeft_ > 0) {
		--eagainLeft_;
		return -EAGAIN;
	}
	if (script.empty() || queue_.empty())
		return -EAGAIN;
	Step &s = script.front();
	if (s.kind == Step::kEagain) {
		eagainLeft_ = s.count - 1;
		script.pop_front();
		return -EAGAIN;
	}
	if (s.kind != Step::kFrame)
		return -EAGAIN;
	const int index = queue_.front();
	queue_.pop_front();
	Buffer &buf = buffers_[size_t(index)];
	buf.queued = false;
	const size_t n = std::min(s.data.size(), buf.mem->size());
	if (n)
		std::memcpy(buf.mem->data(), s.data.data(), n);
	*b = {};
	b->index = uint32_t(index);
	b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	b->memory = V4L2_MEMORY_MMAP;
	b->bytesused = s.bytesUsed >= 0 ? uint32_t(s.bytesUsed) : uint32_t(n);
	b->length = uint32_t(buf.mem->size());
	b->flags = s.flags;
	const uint64_t ts = s.timestampNs ? s.timestampNs : now;
	b->timestamp.tv_sec = time_t(ts / 1'000'000'000);
	b->timestamp.tv_usec = suseconds_t(ts % 1'000'000'000 / 1000);
	if (s.sequence >= 0)
		sequence_ = uint32_t(s.sequence);
	b->sequence = sequence_++;
	script.pop_front();
	return 0;
}

int FakeV4l2::poll(int fd, short events, int timeoutMs, short *revents)
{
	updatePresence();
	*revents = 0;
	if (!alive(fd)) {
		*revents = POLLERR | POLLHUP | POLLPRI;
		return 1;
	}
	if (!script.empty() && script.front().kind == Step::kUnplug) {
		const Step s = script.front();
		script.pop_front();
		present_ = false;
		++generation_;
		replugAt_ = s.absentNs ? now + s.absentNs : 0;
		// A new device comes back: default controls and format, no buffers.
		resetControls();
		fmt_ = {};
		streaming_ = false;
		buffers_.clear();
		queue_.clear();
		*revents = POLLERR | POLLHUP | POLLPRI;
		return 1;
	}
	if (!script.empty() && script.front().kind == Step::kSourceChange) {
		script.pop_front();
		eventPending_ = true;
		if (changed_) {
			fmt_.width = changedW_;
			fmt_.height = changedH_;
			fmt_.bytesperline = strideOf(fmt_.pixelformat, changedW_);
			fmt_.sizeimage = sizeOf(fmt_.pixelformat, fmt_.bytesperline, changedW_, changedH_);
		}
	}
	if (eventPending_ && (events & POLLPRI))
		*revents |= POLLPRI;
	const bool frameReady = streaming_ && !queue_.empty() &&
				(eagainLeft_ > 0 || (!script.empty() && (script.front().kind == Step::kFrame ||
									 script.front().kind == Step::kEagain)));
	if (frameReady && (events & POLLIN))
		*revents |= POLLIN;
	if (*revents)
		return 1;
	now += uint64_t(timeoutMs > 0 ? timeoutMs : 0) * 1'000'000;
	return 0;
}

void *FakeV4l2::mmap(int fd, size_t length, int64_t offset)
{
	if (!alive(fd))
		return nullptr;
	const size_t index = size_t(offset) >> 20;
	if (index >= buffers_.size() || length != buffers_[index].mem->size())
		return nullptr;
	void *p = buffers_[index].mem->data();
	maps_[p] = buffers_[index].mem;
	return p;
}

void FakeV4l2::munmap(void *addr, size_t)
{
	maps_.erase(addr);
}

int FakeV4l2::ioctl(int fd, unsigned long request, void *arg)
{
	updatePresence();
	if (!alive(fd))
		return -ENODEV;
	switch (request) {
	case VIDIOC_QUERYCAP: {
		auto *c = static_cast<v4l2_capability *>(arg);
		*c = {};
		std::strcpy(reinterpret_cast<char *>(c->driver), "fake");
		std::strcpy(reinterpret_cast<char *>(c->card), "Fake Camera");
		std::strcpy(reinterpret_cast<char *>(c->bus_info), "platform:fake");
		c->capabilities = caps | V4L2_CAP_DEVICE_CAPS;
		c->device_caps = caps;
		return 0;
	}
	case VIDIOC_G_INPUT:
		*static_cast<int *>(arg) = 0;
		return 0;
	case VIDIOC_S_INPUT:
		return *static_cast<int *>(arg) == 0 ? 0 : -EINVAL;
	case VIDIOC_ENUMINPUT: {
		auto *in = static_cast<v4l2_input *>(arg);
		if (in->index != 0)
			return -EINVAL;
		std::strcpy(reinterpret_cast<char *>(in->name), "Camera 0");
		in->type = V4L2_INPUT_TYPE_CAMERA;
		return 0;
	}
	case VIDIOC_ENUM_FMT: {
		auto *d = static_cast<v4l2_fmtdesc *>(arg);
		std::vector<uint32_t> seen;
		for (const Mode &m : modes)
			if (std::find(seen.begin(), seen.end(), m.fourcc) == seen.end())
				seen.push_back(m.fourcc);
		if (d->index >= seen.size())
			return -EINVAL;
		d->pixelformat = seen[d->index];
		d->flags = d->pixelformat == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
		std::strcpy(reinterpret_cast<char *>(d->description), "fake format");
		return 0;
	}
	case VIDIOC_ENUM_FRAMESIZES: {
		auto *s = static_cast<v4l2_frmsizeenum *>(arg);
		uint32_t k = 0;
		for (const Mode &m : modes)
			if (m.fourcc == s->pixel_format && k++ == s->index) {
				s->type = V4L2_FRMSIZE_TYPE_DISCRETE;
				s->discrete = {m.width, m.height};
				return 0;
			}
		return -EINVAL;
	}
	case VIDIOC_ENUM_FRAMEINTERVALS: {
		auto *f = static_cast<v4l2_frmivalenum *>(arg);
		for (const Mode &m : modes)
			if (m.fourcc == f->pixel_format && m.width == f->width && m.height == f->height) {
				if (f->index >= m.fps.size())
					return -EINVAL;
				f->type = V4L2_FRMIVAL_TYPE_DISCRETE;
				f->discrete = {1, m.fps[f->index]};
				return 0;
			}
		return -EINVAL;
	}
	case VIDIOC_G_FMT: {
		auto *f = static_cast<v4l2_format *>(arg);
		f->fmt.pix = fmt_;
		return 0;
	}
	case VIDIOC_S_FMT: {
		if (streaming_ || !buffers_.empty())
			return -EBUSY;
		auto *f = static_cast<v4l2_format *>(arg);
		++sformats;
		if (changed_ && sticky_) {
			f->fmt.pix = fmt_; // the driver keeps the size the source dictates
			return 0;
		}
		changed_ = false;
		setFormat(&f->fmt.pix);
		return 0;
	}
	case VIDIOC_G_PARM:
	case VIDIOC_S_PARM: {
		auto *p = static_cast<v4l2_streamparm *>(arg);
		if (request == VIDIOC_S_PARM && p->parm.capture.timeperframe.numerator > 0) {
			const double want = double(p->parm.capture.timeperframe.denominator) /
					    p->parm.capture.timeperframe.numerator;
			for (const Mode &m : modes)
				if (m.fourcc == fmt_.pixelformat && m.width == fmt_.width &&
				    m.height == fmt_.height) {
					uint32_t best = m.fps.empty() ? 0 : m.fps.front();
					for (uint32_t r : m.fps)
						if (std::abs(r - want) < std::abs(best - want))
							best = r;
					fpsNow_ = best;
				}
		}
		p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
		p->parm.capture.timeperframe = {1, fpsNow_};
		return 0;
	}
	case VIDIOC_QUERYCTRL: {
		auto *q = static_cast<v4l2_queryctrl *>(arg);
		auto it = controls.find(q->id);
		if (it == controls.end())
			return -EINVAL;
		const Control &c = it->second;
		q->type = c.type;
		q->minimum = c.minimum;
		q->maximum = c.maximum;
		q->step = c.step;
		q->default_value = c.def;
		q->flags = c.readOnly ? V4L2_CTRL_FLAG_READ_ONLY : 0;
		std::strcpy(reinterpret_cast<char *>(q->name), "fake control");
		return 0;
	}
	case VIDIOC_QUERYMENU: {
		auto *m = static_cast<v4l2_querymenu *>(arg);
		auto it = controls.find(m->id);
		if (it == controls.end() || int32_t(m->index) < it->second.minimum ||
		    int32_t(m->index) > it->second.maximum)
			return -EINVAL;
		std::snprintf(reinterpret_cast<char *>(m->name), sizeof m->name, "item %u", m->index);
		return 0;
	}
	case VIDIOC_G_CTRL: {
		auto *c = static_cast<v4l2_control *>(arg);
		auto it = controls.find(c->id);
		if (it == controls.end())
			return -EINVAL;
		c->value = it->second.value;
		return 0;
	}
	case VIDIOC_S_CTRL: {
		auto *c = static_cast<v4l2_control *>(arg);
		auto it = controls.find(c->id);
		if (it == controls.end())
			return -EINVAL;
		Control &k = it->second;
		if (k.readOnly)
			return -EACCES;
		if (exposureNeedsManual && c->id == V4L2_CID_EXPOSURE_ABSOLUTE) {
			auto ae = controls.find(V4L2_CID_EXPOSURE_AUTO);
			if (ae != controls.end() && ae->second.value != V4L2_EXPOSURE_MANUAL)
				return -EACCES;
		}
		if (c->value < k.minimum || c->value > k.maximum)
			return -ERANGE;
		if (!k.ignoresWrites)
			k.value = c->value;
		return 0;
	}
	case VIDIOC_SUBSCRIBE_EVENT:
		return 0;
	case VIDIOC_DQEVENT: {
		if (!eventPending_)
			return -ENOENT;
		auto *e = static_cast<v4l2_event *>(arg);
		*e = {};
		e->type = V4L2_EVENT_SOURCE_CHANGE;
		e->u.src_change.changes = V4L2_EVENT_SRC_CH_RESOLUTION;
		eventPending_ = false;
		return 0;
	}
	case VIDIOC_REQBUFS: {
		auto *r = static_cast<v4l2_requestbuffers *>(arg);
		if (streaming_)
			return -EBUSY;
		++reqbufs;
		buffers_.clear();
		queue_.clear();
		r->count = std::min(r->count, maxBuffers);
		for (uint32_t i = 0; i < r->count; ++i)
			buffers_.push_back(
			    {std::make_shared<std::vector<uint8_t>>(fmt_.sizeimage, uint8_t(0)), false});
		return 0;
	}
	case VIDIOC_QUERYBUF: {
		auto *b = static_cast<v4l2_buffer *>(arg);
		if (b->index >= buffers_.size())
			return -EINVAL;
		b->length = uint32_t(buffers_[b->index].mem->size());
		b->m.offset = b->index << 20;
		return 0;
	}
	case VIDIOC_QBUF: {
		auto *b = static_cast<v4l2_buffer *>(arg);
		if (b->index >= buffers_.size() || buffers_[b->index].queued)
			return -EINVAL;
		buffers_[b->index].queued = true;
		queue_.push_back(int(b->index));
		return 0;
	}
	case VIDIOC_DQBUF:
		return dqbuf(static_cast<v4l2_buffer *>(arg));
	case VIDIOC_STREAMON:
		if (buffers_.empty())
			return -EINVAL;
		streaming_ = true;
		sequence_ = 0;
		++streamons;
		return 0;
	case VIDIOC_STREAMOFF:
		streaming_ = false;
		queue_.clear();
		for (Buffer &b : buffers_)
			b.queued = false;
		return 0;
	default:
		return -ENOTTY;
	}
}

} // namespace mocapi::test
