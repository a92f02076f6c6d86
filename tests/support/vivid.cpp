#include "support/vivid.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "take/y4m.hpp"

namespace mocapi::test {

std::string vividNode(int instance, int index)
{
	return "/dev/v4l/by-id/vivid-00" + std::to_string(instance) + "-video-index" + std::to_string(index);
}

VividOutput::~VividOutput()
{
	if (fd_ < 0)
		return;
	int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	(void)::ioctl(fd_, VIDIOC_STREAMOFF, &type);
	for (auto &b : maps_)
		::munmap(b.first, b.second);
	::close(fd_);
}

bool VividOutput::fail(const std::string &what, std::string *err)
{
	*err = what + ": " + std::strerror(errno);
	return false;
}

bool VividOutput::open(int instance, uint32_t buffers, std::string *err)
{
	const std::string out = vividNode(instance, 1), in = vividNode(instance, 0);
	fd_ = ::open(out.c_str(), O_RDWR | O_NONBLOCK);
	if (fd_ < 0)
		return fail("open " + out, err);
	const int cap = ::open(in.c_str(), O_RDWR | O_NONBLOCK);
	if (cap < 0)
		return fail("open " + in, err);
	v4l2_dv_timings t{};
	v4l2_format cf{};
	cf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	const bool ok = ::ioctl(cap, VIDIOC_G_DV_TIMINGS, &t) == 0 && ::ioctl(cap, VIDIOC_G_FMT, &cf) == 0;
	::close(cap);
	if (!ok)
		return fail("the capture's timings and format", err);
	int output = 0;
	if (::ioctl(fd_, VIDIOC_S_OUTPUT, &output) < 0)
		return fail("VIDIOC_S_OUTPUT", err);
	if (::ioctl(fd_, VIDIOC_S_DV_TIMINGS, &t) < 0)
		return fail("VIDIOC_S_DV_TIMINGS (output)", err);
	v4l2_format f{};
	f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	f.fmt.pix = cf.fmt.pix;
	if (::ioctl(fd_, VIDIOC_S_FMT, &f) < 0)
		return fail("VIDIOC_S_FMT (output)", err);
	size_ = f.fmt.pix.sizeimage;
	if (f.fmt.pix.width != cf.fmt.pix.width || f.fmt.pix.bytesperline != cf.fmt.pix.bytesperline)
		return fail("output format differs from the capture's", err);
	v4l2_requestbuffers rb{};
	rb.count = buffers;
	rb.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	rb.memory = V4L2_MEMORY_MMAP;
	if (::ioctl(fd_, VIDIOC_REQBUFS, &rb) < 0 || rb.count < 2)
		return fail("VIDIOC_REQBUFS (output)", err);
	if (rb.count > buffers)
		return fail("VIDIOC_REQBUFS gave more buffers than asked", err);
	for (uint32_t i = 0; i < rb.count; ++i) {
		v4l2_buffer b{};
		b.index = i;
		b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		b.memory = V4L2_MEMORY_MMAP;
		if (::ioctl(fd_, VIDIOC_QUERYBUF, &b) < 0)
			return fail("VIDIOC_QUERYBUF (output)", err);
		void *p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
		if (p == MAP_FAILED)
			return fail("mmap (output)", err);
		maps_.emplace_back(static_cast<uint8_t *>(p), b.length);
		free_.push_back(int(i));
	}
	return true;
}

bool VividOutput::ready()
{
	for (;;) {
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		b.memory = V4L2_MEMORY_MMAP;
		if (::ioctl(fd_, VIDIOC_DQBUF, &b) < 0)
			break;
		free_.push_back(int(b.index));
	}
	return !free_.empty();
}

bool VividOutput::push(const std::vector<uint8_t> &frame, std::string *err)
{
	if (free_.empty())
		return false;
	const int i = free_.front();
	free_.erase(free_.begin());
	std::memcpy(maps_[size_t(i)].first, frame.data(), std::min(frame.size(), size_t(size_)));
	v4l2_buffer b{};
	b.index = uint32_t(i);
	b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	b.memory = V4L2_MEMORY_MMAP;
	b.bytesused = size_;
	b.field = V4L2_FIELD_NONE;
	if (::ioctl(fd_, VIDIOC_QBUF, &b) < 0)
		return fail("VIDIOC_QBUF (output)", err);
	if (!streaming_) {
		int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		if (::ioctl(fd_, VIDIOC_STREAMON, &type) < 0)
			return fail("VIDIOC_STREAMON (output)", err);
		streaming_ = true;
	}
	return true;
}

std::vector<std::vector<uint8_t>> yuyvFrames(const std::string &y4m, int *width, int *height)
{
	fw::Y4mReader r;
	std::string err;
	std::vector<std::vector<uint8_t>> out;
	if (!r.open(y4m, &err) || r.format() != dsp::PixelFormat::kI422)
		return out;
	const int w = r.width(), h = r.height();
	if (width)
		*width = w;
	if (height)
		*height = h;
	dsp::ImageView v;
	while (r.next(&v, &err) == fw::FrameReader::Result::kFrame) {
		std::vector<uint8_t> f(size_t(w) * size_t(h) * 2);
		for (int y = 0; y < h; ++y)
			for (int x = 0; x < w; x += 2) {
				uint8_t *p = &f[(size_t(y) * size_t(w) + size_t(x)) * 2];
				p[0] = v.plane0[y * v.stride0 + x];
				p[1] = v.plane1[y * v.stride1 + x / 2];
				p[2] = v.plane0[y * v.stride0 + x + 1];
				p[3] = v.plane2[y * v.stride2 + x / 2];
			}
		out.push_back(std::move(f));
	}
	return out;
}

} // namespace mocapi::test
