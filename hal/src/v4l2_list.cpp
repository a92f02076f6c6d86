// Device discovery for `mocapi cameras`: capture nodes, their stable names, formats, sizes,
// rates and the controls mocapi sets.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <linux/videodev2.h>
#include <system_error>

#include "hal/v4l2_source.hpp"

namespace mocapi::hal {

namespace fs = std::filesystem;

std::string fourccName(uint32_t fourcc)
{
	std::string s;
	for (int i = 0; i < 4; ++i) {
		const char c = char((fourcc >> (8 * i)) & (i == 3 ? 0x7f : 0xff));
		s += (c >= 0x20 && c < 0x7f) ? c : '.';
	}
	while (!s.empty() && s.back() == ' ')
		s.pop_back();
	if (fourcc & (1u << 31))
		s += "-BE";
	return s;
}

std::vector<std::string> stableNames(const std::string &node, const std::string &v4lDir)
{
	std::vector<std::string> out;
	std::error_code ec;
	const fs::path target = fs::canonical(node, ec);
	if (ec)
		return out;
	for (const char *sub : {"by-path", "by-id"}) {
		std::vector<std::string> here;
		for (const auto &e : fs::directory_iterator(fs::path(v4lDir) / sub, ec)) {
			std::error_code ec2;
			if (fs::canonical(e.path(), ec2) == target && !ec2)
				here.push_back(e.path().string());
		}
		std::sort(here.begin(), here.end());
		out.insert(out.end(), here.begin(), here.end());
	}
	return out;
}

namespace {

std::string text(const uint8_t *s, size_t n)
{
	return std::string(reinterpret_cast<const char *>(s),
			   strnlen(reinterpret_cast<const char *>(s), n));
}

struct Known {
	uint32_t id;
	const char *name;
};

// The controls V4l2Source sets (see CameraSettings).
constexpr Known kControls[] = {
    {V4L2_CID_EXPOSURE_AUTO, "auto exposure"},
    {V4L2_CID_EXPOSURE_AUTO_PRIORITY, "exposure auto-priority"},
    {V4L2_CID_EXPOSURE_ABSOLUTE, "exposure (100 us)"},
    {V4L2_CID_AUTOGAIN, "auto gain"},
    {V4L2_CID_GAIN, "gain"},
    {V4L2_CID_AUTO_WHITE_BALANCE, "auto white balance"},
    {V4L2_CID_WHITE_BALANCE_TEMPERATURE, "white balance (K)"},
    {V4L2_CID_POWER_LINE_FREQUENCY, "power-line frequency"},
    {V4L2_CID_FOCUS_AUTO, "auto focus"},
    {V4L2_CID_BRIGHTNESS, "brightness"},
    {V4L2_CID_CONTRAST, "contrast"},
    {V4L2_CID_SATURATION, "saturation"},
};

void listSizes(V4l2Io &io, int fd, CameraPixelFormat *pf)
{
	for (uint32_t i = 0; i < 256; ++i) {
		v4l2_frmsizeenum s{};
		s.index = i;
		s.pixel_format = pf->fourcc;
		if (io.ioctl(fd, VIDIOC_ENUM_FRAMESIZES, &s) < 0)
			break;
		CameraFrameSize fsz;
		if (s.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
			fsz.width = int32_t(s.discrete.width);
			fsz.height = int32_t(s.discrete.height);
		} else {
			fsz.stepwise = true;
			fsz.width = int32_t(s.stepwise.max_width);
			fsz.height = int32_t(s.stepwise.max_height);
			fsz.minWidth = int32_t(s.stepwise.min_width);
			fsz.minHeight = int32_t(s.stepwise.min_height);
		}
		for (uint32_t k = 0; k < 64; ++k) {
			v4l2_frmivalenum f{};
			f.index = k;
			f.pixel_format = pf->fourcc;
			f.width = uint32_t(fsz.width);
			f.height = uint32_t(fsz.height);
			if (io.ioctl(fd, VIDIOC_ENUM_FRAMEINTERVALS, &f) < 0)
				break;
			const v4l2_fract t =
			    f.type == V4L2_FRMIVAL_TYPE_DISCRETE ? f.discrete : f.stepwise.min;
			if (t.numerator > 0)
				fsz.fps.push_back({t.denominator, t.numerator});
			if (f.type != V4L2_FRMIVAL_TYPE_DISCRETE)
				break;
		}
		std::sort(fsz.fps.begin(), fsz.fps.end(), [](const auto &a, const auto &b) {
			return uint64_t(a[0]) * b[1] > uint64_t(b[0]) * a[1];
		});
		pf->sizes.push_back(std::move(fsz));
		if (s.type != V4L2_FRMSIZE_TYPE_DISCRETE)
			break;
	}
}

void describe(V4l2Io &io, int fd, CameraInfo *c)
{
	for (uint32_t i = 0; i < 64; ++i) {
		v4l2_input in{};
		in.index = i;
		if (io.ioctl(fd, VIDIOC_ENUMINPUT, &in) < 0)
			break;
		c->inputs.push_back({int32_t(i), text(in.name, sizeof in.name),
				     (in.capabilities & V4L2_IN_CAP_DV_TIMINGS) != 0});
	}
	for (uint32_t i = 0; i < 64; ++i) {
		v4l2_fmtdesc d{};
		d.index = i;
		d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		if (io.ioctl(fd, VIDIOC_ENUM_FMT, &d) < 0)
			break;
		CameraPixelFormat pf;
		pf.fourcc = d.pixelformat;
		pf.description = text(d.description, sizeof d.description);
		pf.compressed = (d.flags & V4L2_FMT_FLAG_COMPRESSED) != 0;
		listSizes(io, fd, &pf);
		c->formats.push_back(std::move(pf));
	}
	for (const Known &k : kControls) {
		CameraControlInfo ci;
		ci.id = k.id;
		ci.name = k.name;
		v4l2_queryctrl q{};
		q.id = k.id;
		if (io.ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0 && !(q.flags & V4L2_CTRL_FLAG_DISABLED)) {
			ci.present = true;
			ci.minimum = q.minimum;
			ci.maximum = q.maximum;
			ci.step = q.step;
			ci.defaultValue = q.default_value;
			ci.readOnly = (q.flags & V4L2_CTRL_FLAG_READ_ONLY) != 0;
			ci.inactive = (q.flags & V4L2_CTRL_FLAG_INACTIVE) != 0;
			v4l2_control g{k.id, 0};
			if (io.ioctl(fd, VIDIOC_G_CTRL, &g) == 0)
				ci.value = g.value;
			if (q.type == V4L2_CTRL_TYPE_MENU)
				for (int32_t m = q.minimum; m <= q.maximum && m - q.minimum < 64;
				     ++m) {
					v4l2_querymenu qm{};
					qm.id = k.id;
					qm.index = uint32_t(m);
					if (io.ioctl(fd, VIDIOC_QUERYMENU, &qm) == 0)
						ci.menu.push_back(std::to_string(m) + ": " +
								  text(qm.name, sizeof qm.name));
				}
		}
		c->controls.push_back(std::move(ci));
	}
}

} // namespace

std::vector<CameraInfo> listCameras(V4l2Io &io, const std::string &devDir)
{
	std::vector<std::pair<int, std::string>> nodes;
	std::error_code ec;
	for (const auto &e : fs::directory_iterator(devDir, ec)) {
		const std::string n = e.path().filename().string();
		if (n.size() > 5 && n.compare(0, 5, "video") == 0 &&
		    std::all_of(n.begin() + 5, n.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
			nodes.emplace_back(std::stoi(n.substr(5)), e.path().string());
	}
	std::sort(nodes.begin(), nodes.end());
	std::vector<CameraInfo> out;
	for (const auto &[num, node] : nodes) {
		CameraInfo c;
		c.node = node;
		c.stableNames = stableNames(node, (fs::path(devDir) / "v4l").string());
		const int fd = io.open(node.c_str());
		if (fd < 0) {
			c.error = std::strerror(-fd);
			out.push_back(std::move(c));
			continue;
		}
		v4l2_capability cap{};
		if (int r = io.ioctl(fd, VIDIOC_QUERYCAP, &cap); r < 0) {
			c.error = std::string("VIDIOC_QUERYCAP: ") + std::strerror(-r);
			io.close(fd);
			out.push_back(std::move(c));
			continue;
		}
		const uint32_t caps =
		    (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
		if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) {
			io.close(fd); // an output, metadata, radio or multi-planar node
			continue;
		}
		c.driver = text(cap.driver, sizeof cap.driver);
		c.card = text(cap.card, sizeof cap.card);
		c.bus = text(cap.bus_info, sizeof cap.bus_info);
		if (!(caps & V4L2_CAP_STREAMING))
			c.error = "no streaming I/O (mocapi cannot use it)";
		describe(io, fd, &c);
		io.close(fd);
		out.push_back(std::move(c));
	}
	return out;
}

} // namespace mocapi::hal
