#include "app/cameras.hpp"

#include <linux/videodev2.h>

#include "hal/libcamera_source.hpp"
#include "hal/v4l2_source.hpp"

namespace mocapi::fw {

namespace {

std::string rate(const std::array<uint32_t, 2> &f)
{
	if (f[1] == 0)
		return "?";
	if (f[0] % f[1] == 0)
		return std::to_string(f[0] / f[1]);
	char b[32];
	std::snprintf(b, sizeof b, "%.2f", double(f[0]) / double(f[1]));
	return b;
}

bool readable(uint32_t fourcc)
{
	return fourcc == V4L2_PIX_FMT_YUYV || fourcc == V4L2_PIX_FMT_UYVY ||
	       fourcc == V4L2_PIX_FMT_NV12 || fourcc == V4L2_PIX_FMT_NV21 ||
	       fourcc == V4L2_PIX_FMT_MJPEG || fourcc == V4L2_PIX_FMT_JPEG;
}

void printCamera(const hal::CameraInfo &c, std::FILE *out)
{
	std::fprintf(out, "%s\n", c.node.c_str());
	for (const std::string &s : c.stableNames)
		std::fprintf(out, "  stable name   %s\n", s.c_str());
	if (!c.driver.empty())
		std::fprintf(out, "  driver %s, card \"%s\", bus %s\n", c.driver.c_str(), c.card.c_str(),
			     c.bus.c_str());
	if (!c.error.empty())
		std::fprintf(out, "  cannot use it: %s\n", c.error.c_str());
	for (const hal::CameraInputInfo &in : c.inputs)
		std::fprintf(out, "  input %d: %s%s\n", in.index, in.name.c_str(),
			     in.dvTimings ? " (DV timings: size and rate set by the timings)" : "");
	std::string unread;
	for (const hal::CameraPixelFormat &f : c.formats)
		if (!readable(f.fourcc))
			unread += (unread.empty() ? "" : " ") + hal::fourccName(f.fourcc);
	for (const hal::CameraPixelFormat &f : c.formats) {
		if (!readable(f.fourcc))
			continue;
		std::fprintf(out, "  %-4s %s%s\n", hal::fourccName(f.fourcc).c_str(),
			     f.description.c_str(), f.compressed ? ", compressed" : "");
		for (const hal::CameraFrameSize &s : f.sizes) {
			std::string line = s.stepwise ? std::to_string(s.minWidth) + "x" +
							    std::to_string(s.minHeight) + " to " +
							    std::to_string(s.width) + "x" +
							    std::to_string(s.height)
						      : std::to_string(s.width) + "x" +
							    std::to_string(s.height);
			if (!s.fps.empty()) {
				line += " @";
				for (size_t i = 0; i < s.fps.size(); ++i)
					line += (i ? ", " : " ") + rate(s.fps[i]);
				line += " fps";
			}
			std::fprintf(out, "       %s\n", line.c_str());
		}
	}
	if (!unread.empty())
		std::fprintf(out, "  also offered, not read by mocapi: %s\n", unread.c_str());
	if (c.controls.empty())
		return;
	std::fprintf(out, "  controls mocapi sets:\n");
	for (const hal::CameraControlInfo &k : c.controls) {
		if (!k.present) {
			std::fprintf(out, "    %-24s absent\n", k.name);
			continue;
		}
		std::string flags = k.readOnly ? ", read-only" : "";
		flags += k.inactive ? ", inactive" : "";
		std::fprintf(out, "    %-24s %d (%d..%d step %d, default %d%s)\n", k.name, k.value,
			     k.minimum, k.maximum, k.step, k.defaultValue, flags.c_str());
		for (const std::string &m : k.menu)
			std::fprintf(out, "    %-24s   %s\n", "", m.c_str());
	}
}

std::string sizeText(const hal::LibcameraCameraInfo::Size &s)
{
	return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// One libcamera camera: the id a run configuration names (`[camera.*] device`), its model and
// location, and per pixel layout the range of sizes and the sizes it lists.
void printLibcameraCamera(const hal::LibcameraCameraInfo &c, std::FILE *out)
{
	std::fprintf(out, "libcamera %s\n", c.id.c_str());
	std::fprintf(out, "  model \"%s\"%s%s\n", c.model.c_str(), c.location.empty() ? "" : ", ",
		     c.location.c_str());
	if (!c.error.empty())
		std::fprintf(out, "  cannot use it: %s\n", c.error.c_str());
	std::string unread;
	for (const hal::LibcameraCameraInfo::Format &f : c.formats) {
		if (!f.read) {
			unread += (unread.empty() ? "" : " ") + f.name;
			continue;
		}
		const bool rgb = f.name == "RGB888" || f.name == "BGR888";
		std::fprintf(out, "  %-6s %s to %s%s\n", f.name.c_str(), sizeText(f.min).c_str(),
			     sizeText(f.max).c_str(), rgb ? " (converted to YUYV)" : "");
		std::string line;
		for (const hal::LibcameraCameraInfo::Size &s : f.sizes)
			line += (line.empty() ? "" : " ") + sizeText(s);
		if (!line.empty())
			std::fprintf(out, "         sizes %s\n", line.c_str());
	}
	if (!unread.empty())
		std::fprintf(out, "  also offered, not read by mocapi: %s\n", unread.c_str());
}

} // namespace

int runCameras(hal::V4l2Io &io, const std::string &devDir, bool libcamera, std::FILE *out,
	       std::string *err)
{
	const std::vector<hal::CameraInfo> cams = hal::listCameras(io, devDir);
	for (size_t i = 0; i < cams.size(); ++i) {
		if (i)
			std::fprintf(out, "\n");
		printCamera(cams[i], out);
	}
	size_t found = cams.size();
	if (libcamera) {
		std::vector<hal::LibcameraCameraInfo> lc;
		std::string why;
		if (!hal::describeLibcameraCameras(&lc, &why)) {
			std::fprintf(out, "%slibcamera: %s\n", found ? "\n" : "",
				     hal::libcameraBackend().rfind("none", 0) == 0
					 ? "not built in"
					 : why.c_str());
		} else {
			for (const hal::LibcameraCameraInfo &c : lc) {
				if (found++)
					std::fprintf(out, "\n");
				printLibcameraCamera(c, out);
			}
		}
	}
	if (found == 0) {
		*err = "no V4L2 capture device under " + devDir +
		       (libcamera ? " and no libcamera camera" : "");
		return 1;
	}
	return 0;
}

} // namespace mocapi::fw
