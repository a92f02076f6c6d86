// Smoke test of the test VM (tools/vm/README.md), run inside the guest by tools/vm/run.sh
// --setup vivid,gpio-sim,vimc: the drivers the hal tests rely on are there and behave as the
// README says, met through the kernel's own interfaces (plain V4L2, GPIO character device and
// media controller ioctls). The backends' real tests live beside the backends.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <linux/gpio.h>
#include <linux/media.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace {

// Retries an ioctl interrupted by a signal.
int xioctl(int fd, unsigned long request, void *arg)
{
	int r;
	do {
		r = ioctl(fd, request, arg);
	} while (r < 0 && errno == EINTR);
	return r;
}

class Fd {
public:
	explicit Fd(const std::string &path, int flags = O_RDWR)
	    : fd_(open(path.c_str(), flags | O_CLOEXEC))
	{
	}
	~Fd()
	{
		if (fd_ >= 0)
			close(fd_);
	}
	Fd(const Fd &) = delete;
	Fd &operator=(const Fd &) = delete;
	int get() const { return fd_; }
	bool ok() const { return fd_ >= 0; }

private:
	int fd_;
};

std::vector<std::string> devNodes(const std::string &prefix)
{
	std::vector<std::string> nodes;
	DIR *dir = opendir("/dev");
	if (!dir)
		return nodes;
	while (dirent *e = readdir(dir)) {
		if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) == 0)
			nodes.push_back("/dev/" + std::string(e->d_name));
	}
	closedir(dir);
	return nodes;
}

std::string readFile(const std::string &path)
{
	std::ifstream in(path);
	std::string s;
	std::getline(in, s);
	return s;
}

bool writeFile(const std::string &path, const std::string &text)
{
	std::ofstream out(path);
	out << text;
	out.flush();
	return static_cast<bool>(out);
}

std::string env(const char *name)
{
	const char *v = std::getenv(name);
	return v ? v : "";
}

struct VividNode {
	std::string path;
	uint32_t caps = 0;
};

// vivid's nodes by instance (bus info "platform:vivid-00N").
std::map<std::string, std::vector<VividNode>> vividInstances()
{
	std::map<std::string, std::vector<VividNode>> byBus;
	for (const std::string &node : devNodes("video")) {
		Fd fd(node);
		v4l2_capability cap{};
		if (!fd.ok() || xioctl(fd.get(), VIDIOC_QUERYCAP, &cap) < 0)
			continue;
		if (std::string(reinterpret_cast<const char *>(cap.driver)) != "vivid")
			continue;
		const uint32_t caps =
		    (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
		byBus[reinterpret_cast<const char *>(cap.bus_info)].push_back({node, caps});
	}
	return byBus;
}

const VividNode *findNode(const std::vector<VividNode> &nodes, uint32_t cap)
{
	for (const VividNode &n : nodes) {
		if (n.caps & cap)
			return &n;
	}
	return nullptr;
}

// Queries a control id by its name (vivid's private controls have no fixed public ids).
bool controlByName(int fd, const std::string &name, v4l2_queryctrl *out)
{
	v4l2_queryctrl q{};
	q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
	while (xioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
		if (name == reinterpret_cast<const char *>(q.name)) {
			*out = q;
			return true;
		}
		q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
	}
	return false;
}

// The 640x480 DV timings at 60 Hz that vivid lists for its HDMI input or output.
bool timings640x480p60(int fd, v4l2_dv_timings *out)
{
	for (uint32_t i = 0;; ++i) {
		v4l2_enum_dv_timings e{};
		e.index = i;
		if (xioctl(fd, VIDIOC_ENUM_DV_TIMINGS, &e) < 0)
			return false;
		const v4l2_bt_timings &bt = e.timings.bt;
		const uint64_t total =
		    uint64_t(bt.width + bt.hfrontporch + bt.hsync + bt.hbackporch) *
		    (bt.height + bt.vfrontporch + bt.vsync + bt.vbackporch);
		// 60 Hz, within the 59.94 Hz variant: pixelclock / total in [59.9, 60.1].
		if (bt.width == 640 && bt.height == 480 && !bt.interlaced && total &&
		    bt.pixelclock * 10 >= total * 599 && bt.pixelclock * 10 <= total * 601) {
			*out = e.timings;
			return true;
		}
	}
}

class MappedBuffers {
public:
	MappedBuffers(int fd, v4l2_buf_type type, unsigned count) : fd_(fd), type_(type)
	{
		v4l2_requestbuffers req{};
		req.count = count;
		req.type = type;
		req.memory = V4L2_MEMORY_MMAP;
		if (xioctl(fd, VIDIOC_REQBUFS, &req) < 0 || req.count == 0)
			return;
		for (unsigned i = 0; i < req.count; ++i) {
			v4l2_buffer b{};
			b.type = type;
			b.memory = V4L2_MEMORY_MMAP;
			b.index = i;
			if (xioctl(fd, VIDIOC_QUERYBUF, &b) < 0)
				return;
			void *p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd,
				       b.m.offset);
			if (p == MAP_FAILED)
				return;
			maps_.push_back({static_cast<uint8_t *>(p), b.length});
		}
		ok_ = true;
	}
	~MappedBuffers()
	{
		for (const Map &m : maps_)
			munmap(m.data, m.size);
		v4l2_requestbuffers req{};
		req.type = type_;
		req.memory = V4L2_MEMORY_MMAP;
		xioctl(fd_, VIDIOC_REQBUFS, &req);
	}
	MappedBuffers(const MappedBuffers &) = delete;
	MappedBuffers &operator=(const MappedBuffers &) = delete;
	bool ok() const { return ok_; }
	unsigned count() const { return static_cast<unsigned>(maps_.size()); }
	uint8_t *data(unsigned i) const { return maps_[i].data; }

private:
	struct Map {
		uint8_t *data;
		size_t size;
	};
	int fd_;
	v4l2_buf_type type_;
	std::vector<Map> maps_;
	bool ok_ = false;
};

bool waitReadable(int fd, short events, int timeoutMs)
{
	pollfd p{fd, events, 0};
	return poll(&p, 1, timeoutMs) == 1 && (p.revents & events);
}

// Selects HDMI input/output 0 with 640x480p60 timings and YUYV 640x480 on a vivid node.
void setupHdmi640x480(int fd, bool output, v4l2_format *fmt)
{
	v4l2_input in{};
	v4l2_output out{};
	if (output) {
		int index = 0;
		ASSERT_EQ(xioctl(fd, VIDIOC_S_OUTPUT, &index), 0) << std::strerror(errno);
		ASSERT_EQ(xioctl(fd, VIDIOC_ENUMOUTPUT, &out), 0) << std::strerror(errno);
		EXPECT_NE(std::string(reinterpret_cast<const char *>(out.name)).find("HDMI"),
			  std::string::npos)
		    << "output 0 is " << out.name;
	} else {
		int index = 0;
		ASSERT_EQ(xioctl(fd, VIDIOC_S_INPUT, &index), 0) << std::strerror(errno);
		ASSERT_EQ(xioctl(fd, VIDIOC_ENUMINPUT, &in), 0) << std::strerror(errno);
		EXPECT_NE(std::string(reinterpret_cast<const char *>(in.name)).find("HDMI"),
			  std::string::npos)
		    << "input 0 is " << in.name;
	}
	v4l2_dv_timings t{};
	ASSERT_TRUE(timings640x480p60(fd, &t)) << "no 640x480p60 DV timings";
	ASSERT_EQ(xioctl(fd, VIDIOC_S_DV_TIMINGS, &t), 0) << std::strerror(errno);
	*fmt = {};
	fmt->type = output ? V4L2_BUF_TYPE_VIDEO_OUTPUT : V4L2_BUF_TYPE_VIDEO_CAPTURE;
	fmt->fmt.pix.width = 640;
	fmt->fmt.pix.height = 480;
	fmt->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
	fmt->fmt.pix.field = V4L2_FIELD_NONE;
	ASSERT_EQ(xioctl(fd, VIDIOC_S_FMT, fmt), 0) << std::strerror(errno);
	EXPECT_EQ(fmt->fmt.pix.width, 640u);
	EXPECT_EQ(fmt->fmt.pix.height, 480u);
	EXPECT_EQ(fmt->fmt.pix.pixelformat, uint32_t(V4L2_PIX_FMT_YUYV));
}

TEST(VmSmoke, RunsInTheVm)
{
	ASSERT_FALSE(env("MOCAPI_VM").empty()) << "run this through tools/vm/run.sh (ctest -L vm)";
}

TEST(VmSmoke, TwoVividInstancesWithCaptureAndOutput)
{
	const auto instances = vividInstances();
	ASSERT_EQ(instances.size(), 2u) << "expected two vivid instances (n_devs=2)";
	int n = 0;
	for (const auto &[bus, nodes] : instances) {
		const VividNode *cap = findNode(nodes, V4L2_CAP_VIDEO_CAPTURE);
		const VividNode *out = findNode(nodes, V4L2_CAP_VIDEO_OUTPUT);
		ASSERT_NE(cap, nullptr) << bus << " has no capture node";
		ASSERT_NE(out, nullptr) << bus << " has no output node";
		EXPECT_EQ(nodes.size(), 2u) << bus;
		// The stand-in for udev's persistent links names the same nodes.
		for (const std::string &id :
		     {"/dev/v4l/by-id/" + bus.substr(bus.find(':') + 1) + "-video-index",
		      "/dev/v4l/by-path/platform-" + bus.substr(bus.find(':') + 1) +
			  "-video-index"}) {
			struct stat a {
			}, b{};
			ASSERT_EQ(stat((id + "0").c_str(), &a), 0) << id << "0";
			ASSERT_EQ(stat(cap->path.c_str(), &b), 0);
			EXPECT_EQ(a.st_rdev, b.st_rdev) << id << "0 is not " << cap->path;
			ASSERT_EQ(stat((id + "1").c_str(), &a), 0) << id << "1";
			ASSERT_EQ(stat(out->path.c_str(), &b), 0);
			EXPECT_EQ(a.st_rdev, b.st_rdev) << id << "1 is not " << out->path;
		}
		++n;
	}
	EXPECT_EQ(n, 2);
}

TEST(VmSmoke, VividStreamsFramesFromHdmi)
{
	const auto instances = vividInstances();
	ASSERT_FALSE(instances.empty());
	const VividNode *node = findNode(instances.begin()->second, V4L2_CAP_VIDEO_CAPTURE);
	ASSERT_NE(node, nullptr);
	Fd fd(node->path, O_RDWR | O_NONBLOCK);
	ASSERT_TRUE(fd.ok()) << node->path << ": " << std::strerror(errno);
	v4l2_format fmt{};
	ASSERT_NO_FATAL_FAILURE(setupHdmi640x480(fd.get(), false, &fmt));

	MappedBuffers bufs(fd.get(), V4L2_BUF_TYPE_VIDEO_CAPTURE, 4);
	ASSERT_TRUE(bufs.ok()) << std::strerror(errno);
	for (unsigned i = 0; i < bufs.count(); ++i) {
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		b.index = i;
		ASSERT_EQ(xioctl(fd.get(), VIDIOC_QBUF, &b), 0) << std::strerror(errno);
	}
	int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	ASSERT_EQ(xioctl(fd.get(), VIDIOC_STREAMON, &type), 0) << std::strerror(errno);
	uint32_t lastSeq = 0;
	uint64_t lastUs = 0;
	for (int frame = 0; frame < 8; ++frame) {
		ASSERT_TRUE(waitReadable(fd.get(), POLLIN, 5000))
		    << "no frame " << frame << " within 5 s";
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		ASSERT_EQ(xioctl(fd.get(), VIDIOC_DQBUF, &b), 0) << std::strerror(errno);
		EXPECT_EQ(b.bytesused, fmt.fmt.pix.sizeimage);
		EXPECT_TRUE(b.flags & V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC);
		const uint64_t us =
		    uint64_t(b.timestamp.tv_sec) * 1000000u + uint64_t(b.timestamp.tv_usec);
		// vivid derives sequence and timestamp from jiffies; a starved guest can get the
		// same pair twice (README), never a smaller one.
		if (frame > 0) {
			EXPECT_GE(b.sequence, lastSeq);
			EXPECT_GE(us, lastUs);
		}
		lastSeq = b.sequence;
		lastUs = us;
		ASSERT_EQ(xioctl(fd.get(), VIDIOC_QBUF, &b), 0) << std::strerror(errno);
	}
	ASSERT_EQ(xioctl(fd.get(), VIDIOC_STREAMOFF, &type), 0) << std::strerror(errno);
}

bool setControl(int fd, const std::string &name, int32_t value)
{
	v4l2_queryctrl q{};
	if (!controlByName(fd, name, &q))
		return false;
	v4l2_control c{};
	c.id = q.id;
	c.value = value;
	return xioctl(fd, VIDIOC_S_CTRL, &c) == 0;
}

void queueAll(int fd, v4l2_buf_type type, const MappedBuffers &bufs, size_t bytes)
{
	for (unsigned i = 0; i < bufs.count(); ++i) {
		v4l2_buffer b{};
		b.type = type;
		b.memory = V4L2_MEMORY_MMAP;
		b.index = i;
		b.bytesused = static_cast<uint32_t>(bytes);
		ASSERT_EQ(xioctl(fd, VIDIOC_QBUF, &b), 0) << std::strerror(errno);
	}
}

// What README promises for the loopback: a frame written to instance 0's HDMI output comes
// back on its HDMI capture bit for bit (same format, "Loop Video" on, OSD text off).
TEST(VmSmoke, VividHdmiOutputLoopsBackBitExact)
{
	const auto instances = vividInstances();
	ASSERT_FALSE(instances.empty());
	const VividNode *capNode = findNode(instances.begin()->second, V4L2_CAP_VIDEO_CAPTURE);
	const VividNode *outNode = findNode(instances.begin()->second, V4L2_CAP_VIDEO_OUTPUT);
	ASSERT_TRUE(capNode && outNode);
	Fd cap(capNode->path, O_RDWR | O_NONBLOCK);
	Fd out(outNode->path, O_RDWR | O_NONBLOCK);
	ASSERT_TRUE(cap.ok() && out.ok()) << std::strerror(errno);
	v4l2_format capFmt{}, outFmt{};
	ASSERT_NO_FATAL_FAILURE(setupHdmi640x480(out.get(), true, &outFmt));
	ASSERT_NO_FATAL_FAILURE(setupHdmi640x480(cap.get(), false, &capFmt));
	ASSERT_EQ(capFmt.fmt.pix.sizeimage, outFmt.fmt.pix.sizeimage);
	ASSERT_TRUE(setControl(cap.get(), "Loop Video", 1)) << "control Loop Video";
	ASSERT_TRUE(setControl(cap.get(), "OSD Text Mode", 2)) << "control OSD Text Mode";
	const size_t bytes = outFmt.fmt.pix.sizeimage;

	MappedBuffers outBufs(out.get(), V4L2_BUF_TYPE_VIDEO_OUTPUT, 3);
	MappedBuffers capBufs(cap.get(), V4L2_BUF_TYPE_VIDEO_CAPTURE, 4);
	ASSERT_TRUE(outBufs.ok() && capBufs.ok()) << std::strerror(errno);
	std::vector<uint8_t> pattern(bytes);
	for (size_t i = 0; i < bytes; ++i)
		pattern[i] = static_cast<uint8_t>(16 + (i * 7 + i / 1280) % 220);
	for (unsigned i = 0; i < outBufs.count(); ++i)
		std::memcpy(outBufs.data(i), pattern.data(), bytes);
	ASSERT_NO_FATAL_FAILURE(queueAll(out.get(), V4L2_BUF_TYPE_VIDEO_OUTPUT, outBufs, bytes));
	ASSERT_NO_FATAL_FAILURE(queueAll(cap.get(), V4L2_BUF_TYPE_VIDEO_CAPTURE, capBufs, 0));
	int outType = V4L2_BUF_TYPE_VIDEO_OUTPUT, capType = V4L2_BUF_TYPE_VIDEO_CAPTURE;
	ASSERT_EQ(xioctl(out.get(), VIDIOC_STREAMON, &outType), 0) << std::strerror(errno);
	ASSERT_EQ(xioctl(cap.get(), VIDIOC_STREAMON, &capType), 0) << std::strerror(errno);
	bool matched = false;
	for (int frame = 0; frame < 30 && !matched; ++frame) {
		// Written frames go back to the output queue as they are shown.
		v4l2_buffer ob{};
		ob.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		ob.memory = V4L2_MEMORY_MMAP;
		while (xioctl(out.get(), VIDIOC_DQBUF, &ob) == 0) {
			ob.bytesused = static_cast<uint32_t>(bytes);
			ASSERT_EQ(xioctl(out.get(), VIDIOC_QBUF, &ob), 0) << std::strerror(errno);
		}
		ASSERT_TRUE(waitReadable(cap.get(), POLLIN, 5000))
		    << "no frame " << frame << " within 5 s";
		v4l2_buffer b{};
		b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		b.memory = V4L2_MEMORY_MMAP;
		ASSERT_EQ(xioctl(cap.get(), VIDIOC_DQBUF, &b), 0) << std::strerror(errno);
		matched = b.bytesused == bytes &&
			  std::memcmp(capBufs.data(b.index), pattern.data(), bytes) == 0;
		ASSERT_EQ(xioctl(cap.get(), VIDIOC_QBUF, &b), 0) << std::strerror(errno);
	}
	EXPECT_TRUE(matched) << "no captured frame equal to the written one in 30 frames";
	xioctl(cap.get(), VIDIOC_STREAMOFF, &capType);
	xioctl(out.get(), VIDIOC_STREAMOFF, &outType);
}

// GPIO chips by label: the way the hal finds a board file's chip.
std::string gpioChipByLabel(const std::string &label, gpiochip_info *info)
{
	for (const std::string &node : devNodes("gpiochip")) {
		Fd fd(node);
		if (fd.ok() && xioctl(fd.get(), GPIO_GET_CHIPINFO_IOCTL, info) == 0 &&
		    label == info->label)
			return node;
	}
	return "";
}

int gpioLineByName(int chip, uint32_t lines, const std::string &name)
{
	for (uint32_t i = 0; i < lines; ++i) {
		gpio_v2_line_info li{};
		li.offset = i;
		if (xioctl(chip, GPIO_V2_GET_LINEINFO_IOCTL, &li) == 0 && name == li.name)
			return static_cast<int>(i);
	}
	return -1;
}

TEST(VmSmoke, GpioSimLinesByNameDriveAndSense)
{
	const std::string label = env("MOCAPI_VM_GPIO_LABEL");
	const std::string chipName = env("MOCAPI_VM_GPIO_CHIP");
	const std::string sim = env("MOCAPI_VM_GPIO_SIM");
	ASSERT_FALSE(label.empty() || chipName.empty() || sim.empty()) << "gpio-sim is not set up";
	gpiochip_info info{};
	const std::string node = gpioChipByLabel(label, &info);
	ASSERT_EQ(node, "/dev/" + chipName) << "the chip labelled " << label;
	ASSERT_EQ(std::string(info.name), chipName);
	Fd chip(node);
	ASSERT_TRUE(chip.ok());
	const int led = gpioLineByName(chip.get(), info.lines, "GPIO17");
	const int button = gpioLineByName(chip.get(), info.lines, "GPIO27");
	ASSERT_GE(led, 0) << "no line GPIO17";
	ASSERT_GE(button, 0) << "no line GPIO27";

	// An output: what the line drives, the simulator reads.
	gpio_v2_line_request req{};
	req.offsets[0] = static_cast<uint32_t>(led);
	req.num_lines = 1;
	req.config.flags = GPIO_V2_LINE_FLAG_OUTPUT;
	std::strcpy(req.consumer, "vm-smoke");
	ASSERT_EQ(xioctl(chip.get(), GPIO_V2_GET_LINE_IOCTL, &req), 0) << std::strerror(errno);
	const std::string ledValue = sim + "/sim_gpio" + std::to_string(led) + "/value";
	for (int v : {1, 0, 1}) {
		gpio_v2_line_values vals{};
		vals.mask = 1;
		vals.bits = static_cast<uint64_t>(v);
		ASSERT_EQ(xioctl(req.fd, GPIO_V2_LINE_SET_VALUES_IOCTL, &vals), 0)
		    << std::strerror(errno);
		EXPECT_EQ(readFile(ledValue), std::to_string(v));
	}
	close(req.fd);

	// An input with edge events: pulling the simulated line makes an interrupt (irq_sim).
	gpio_v2_line_request in{};
	in.offsets[0] = static_cast<uint32_t>(button);
	in.num_lines = 1;
	in.config.flags = GPIO_V2_LINE_FLAG_INPUT | GPIO_V2_LINE_FLAG_EDGE_RISING |
			  GPIO_V2_LINE_FLAG_EDGE_FALLING;
	std::strcpy(in.consumer, "vm-smoke");
	ASSERT_EQ(xioctl(chip.get(), GPIO_V2_GET_LINE_IOCTL, &in), 0) << std::strerror(errno);
	const std::string pull = sim + "/sim_gpio" + std::to_string(button) + "/pull";
	for (const char *p : {"pull-up", "pull-down"}) {
		ASSERT_TRUE(writeFile(pull, p)) << pull;
		ASSERT_TRUE(waitReadable(in.fd, POLLIN, 2000)) << "no edge after " << p;
		gpio_v2_line_event ev{};
		ASSERT_EQ(read(in.fd, &ev, sizeof ev), ssize_t(sizeof ev));
		EXPECT_EQ(ev.id, std::string(p) == "pull-up"
				     ? uint32_t(GPIO_V2_LINE_EVENT_RISING_EDGE)
				     : uint32_t(GPIO_V2_LINE_EVENT_FALLING_EDGE));
		EXPECT_EQ(ev.offset, uint32_t(button));
	}
	close(in.fd);
}

TEST(VmSmoke, VimcMediaDeviceWithSensorsAndUdevStubs)
{
	bool found = false;
	for (const std::string &node : devNodes("media")) {
		Fd fd(node);
		media_device_info info{};
		if (!fd.ok() || xioctl(fd.get(), MEDIA_IOC_DEVICE_INFO, &info) < 0 ||
		    std::string(info.driver) != "vimc")
			continue;
		found = true;
		std::vector<std::string> names;
		media_entity_desc e{};
		e.id = MEDIA_ENT_ID_FLAG_NEXT;
		while (xioctl(fd.get(), MEDIA_IOC_ENUM_ENTITIES, &e) == 0) {
			names.emplace_back(e.name);
			e.id |= MEDIA_ENT_ID_FLAG_NEXT;
		}
		EXPECT_NE(std::find(names.begin(), names.end(), "Sensor A"), names.end());
		EXPECT_NE(std::find(names.begin(), names.end(), "Raw Capture 0"), names.end());
		// libcamera's enumerator skips devices udev has not initialised.
		struct stat st {};
		ASSERT_EQ(stat(node.c_str(), &st), 0);
		const std::string db = "/run/udev/data/c" + std::to_string(major(st.st_rdev)) +
				       ":" + std::to_string(minor(st.st_rdev));
		EXPECT_EQ(access(db.c_str(), F_OK), 0) << db;
	}
	EXPECT_TRUE(found) << "no media device of driver vimc";
}

} // namespace
