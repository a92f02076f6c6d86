// `mocapi run` on real V4L2 devices, inside the test VM (tools/vm/run.sh --setup vivid): a
// take is played into the HDMI outputs of two vivid instances, whose loopback hands the frames
// to their HDMI capture inputs; the daemon captures both through the V4L2 source, pairs,
// tracks and sends pose packets over UDP and a pseudo-terminal. The packets must agree with
// `mocapi replay` of the same take: each packet is one of the take's frames (the same markers
// measured, positions within a few mm), in order, nearly every frame of the take seen,
// sequence numbers without gaps; SIGTERM stops the daemon with exit 0.
//
// The player shows each take frame for `repeat` output periods, so a capture, which copies the
// output's current frame, sees each one several times; the two instances run on their own
// clocks, so a pair may straddle a change of frame (such packets match no take frame and are
// counted, at most 40 % of them), and a daemon slower than the cameras (an emulated CPU)
// drops pairs, so a frame may be missed; and where a marker's depth leans on its track (a
// blob the tracker splits or sizes from its prediction), seeing a frame several times gives
// another history than replay's and the depth may differ by more than a few mm (at most two
// frames may go unmatched for either reason). The detection settings turn the One
// Euro filter off, so a frame seen several times gives the same positions each time.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <pty.h>
#include <signal.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "dsp/image.hpp"
#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "support/process.hpp"
#include "take/y4m.hpp"
#include "tiny_take.hpp"

extern char **environ;

namespace {

namespace fs = std::filesystem;
const std::string kMocapi = MOCAPI_BIN;
constexpr int kFrames = 16;

// vivid's own controls (drivers/media/test-drivers/vivid/vivid-ctrls.c).
constexpr uint32_t kVividBase = 0x00f00000 | 0xf000;
constexpr uint32_t kOsdTextMode = kVividBase + 1; // 2: no text over the picture
constexpr uint32_t kLoopVideo = kVividBase + 37;

std::string node(int instance, int index)
{
	return "/dev/v4l/by-id/vivid-00" + std::to_string(instance) + "-video-index" +
	       std::to_string(index);
}

std::string slurp(const std::string &path)
{
	std::ifstream in(path, std::ios::binary);
	std::stringstream ss;
	ss << in.rdbuf();
	return ss.str();
}

pid_t spawn(const std::string &cmd, const std::vector<std::string> &env = {})
{
	return mocapi::test::spawnShell(cmd, env);
}

using mocapi::test::waitExit;

// A vivid HDMI output fed by mmap streaming, set to its capture input's timings and format.
class Player {
public:
	~Player()
	{
		if (fd_ < 0)
			return;
		int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		(void)::ioctl(fd_, VIDIOC_STREAMOFF, &type);
		for (auto &b : maps_)
			::munmap(b.first, b.second);
		::close(fd_);
	}
	bool open(int instance, std::string *err)
	{
		const int cap = ::open(node(instance, 0).c_str(), O_RDWR | O_NONBLOCK);
		fd_ = ::open(node(instance, 1).c_str(), O_RDWR | O_NONBLOCK);
		if (cap < 0 || fd_ < 0)
			return fail("open " + node(instance, cap < 0 ? 0 : 1), err);
		v4l2_dv_timings t{};
		v4l2_format cf{};
		cf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
		const bool ok = ::ioctl(cap, VIDIOC_G_DV_TIMINGS, &t) == 0 &&
				::ioctl(cap, VIDIOC_G_FMT, &cf) == 0;
		::close(cap);
		if (!ok)
			return fail("the capture's timings and format", err);
		int out = 0;
		v4l2_format f{};
		f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		f.fmt.pix = cf.fmt.pix;
		if (::ioctl(fd_, VIDIOC_S_OUTPUT, &out) < 0 ||
		    ::ioctl(fd_, VIDIOC_S_DV_TIMINGS, &t) < 0 || ::ioctl(fd_, VIDIOC_S_FMT, &f) < 0)
			return fail("output timings/format", err);
		size_ = f.fmt.pix.sizeimage;
		v4l2_requestbuffers rb{};
		rb.count = 4;
		rb.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		rb.memory = V4L2_MEMORY_MMAP;
		if (::ioctl(fd_, VIDIOC_REQBUFS, &rb) < 0 || rb.count < 2)
			return fail("VIDIOC_REQBUFS (output)", err);
		for (uint32_t i = 0; i < rb.count; ++i) {
			v4l2_buffer b{};
			b.index = i;
			b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
			b.memory = V4L2_MEMORY_MMAP;
			if (::ioctl(fd_, VIDIOC_QUERYBUF, &b) < 0)
				return fail("VIDIOC_QUERYBUF", err);
			void *p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_,
					 b.m.offset);
			if (p == MAP_FAILED)
				return fail("mmap", err);
			maps_.emplace_back(static_cast<uint8_t *>(p), b.length);
			free_.push_back(int(i));
		}
		return true;
	}
	// Takes back the buffers already shown; true when one is free.
	bool ready()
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
	// Queues one frame (after ready()).
	bool push(const std::vector<uint8_t> &frame)
	{
		if (free_.empty())
			return false;
		const int i = free_.back();
		free_.pop_back();
		std::memcpy(maps_[size_t(i)].first, frame.data(),
			    std::min(frame.size(), size_t(size_)));
		v4l2_buffer b{};
		b.index = uint32_t(i);
		b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
		b.memory = V4L2_MEMORY_MMAP;
		b.bytesused = size_;
		b.field = V4L2_FIELD_NONE;
		if (::ioctl(fd_, VIDIOC_QBUF, &b) < 0)
			return false;
		if (!streaming_) {
			int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
			streaming_ = ::ioctl(fd_, VIDIOC_STREAMON, &type) == 0;
		}
		return true;
	}

private:
	bool fail(const std::string &what, std::string *err)
	{
		*err = what + ": " + std::strerror(errno);
		return false;
	}
	int fd_ = -1;
	uint32_t size_ = 0;
	bool streaming_ = false;
	std::vector<std::pair<uint8_t *, size_t>> maps_;
	std::vector<int> free_;
};

// A take's planar 4:2:2 frames re-laid as YUYV (the same samples).
std::vector<std::vector<uint8_t>> yuyvFrames(const std::string &y4m)
{
	mocapi::fw::Y4mReader r;
	std::string err;
	std::vector<std::vector<uint8_t>> out;
	EXPECT_TRUE(r.open(y4m, &err)) << err;
	const int w = r.width(), h = r.height();
	mocapi::dsp::ImageView v;
	while (r.next(&v, &err) == mocapi::fw::FrameReader::Result::kFrame) {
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

std::vector<mc_pose> deframe(const std::string &bytes)
{
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<mc_pose> out;
	for (char c : bytes)
		if (mc_deframer_push(&d, uint8_t(c)) == MC_FRAME) {
			mc_pose p;
			if (mc_parse(d.buf, d.len, &p) == MC_OK)
				out.push_back(p);
		}
	return out;
}

bool samePose(const mc_pose &a, const mc_pose &b, int tolMm)
{
	if (a.marker_count != b.marker_count)
		return false;
	for (unsigned m = 0; m < a.marker_count; ++m) {
		if (a.markers[m].state != b.markers[m].state)
			return false;
		if (std::abs(a.markers[m].x - b.markers[m].x) > tolMm ||
		    std::abs(a.markers[m].y - b.markers[m].y) > tolMm ||
		    std::abs(a.markers[m].z - b.markers[m].z) > tolMm)
			return false;
	}
	return true;
}

} // namespace

TEST(LiveVivid, RunCapturesATakePlayedThroughVividAndAgreesWithReplay)
{
	if (!std::getenv("MOCAPI_VM"))
		GTEST_FAIL() << "runs inside the test VM (tools/vm/run.sh --setup vivid)";
	ASSERT_EQ(access(node(1, 1).c_str(), F_OK), 0) << "no second vivid instance";
	const std::string dir = "/tmp/mocapi-live-vivid";
	const std::string take = dir + "/take";
	fs::remove_all(dir);
	mocapi::test::TinyTakeOptions t;
	t.width = 640;
	t.height = 480;
	t.frames = kFrames;
	mocapi::test::writeTinyTake(take, t);
	// Every pose its frame's own: no smoothing across frames (see the header).
	mocapi::test::writeFile(
	    take + "/mocapi.conf",
	    mocapi::test::tinyConfig() +
		"\n[filter]\none_euro = off\n[tracker]\nbone_learn_frames = 1\n");
	ASSERT_EQ(
	    waitExit(spawn("'" + kMocapi + "' replay '" + take +
			   "' --no-progress --rate max --csv '" + dir + "/ref.csv' --capture '" +
			   dir + "/ref.bin' >'" + dir + "/ref.out' 2>&1"),
		     120),
	    0)
	    << slurp(dir + "/ref.out");
	const std::vector<mc_pose> ref = deframe(slurp(dir + "/ref.bin"));
	ASSERT_EQ(ref.size(), size_t(kFrames));
	// The take's frames differ from each other (or matching could not tell them apart).
	for (int k = 1; k < kFrames; ++k)
		ASSERT_FALSE(samePose(ref[size_t(k)], ref[size_t(k - 1)], 3))
		    << "frames " << k - 1 << ", " << k;
	fs::create_directories(dir + "/bg");
	fs::copy_file(take + "/left_bg.y4m", dir + "/bg/left_bg.y4m");
	fs::copy_file(take + "/right_bg.y4m", dir + "/bg/right_bg.y4m");

	mocapi::hal::UdpReceiver udp;
	std::string err;
	ASSERT_TRUE(udp.open("127.0.0.1:0", &err)) << err;
	int master = -1, slave = -1;
	char ptyName[128] = {};
	ASSERT_EQ(openpty(&master, &slave, ptyName, nullptr, nullptr), 0);
	termios tio{};
	tcgetattr(master, &tio);
	cfmakeraw(&tio);
	tcsetattr(master, TCSANOW, &tio);
	fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
	const std::string notifyName = "@mocapi-live-vivid-" + std::to_string(::getpid());
	const int notify = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
	sockaddr_un a{};
	a.sun_family = AF_UNIX;
	std::memcpy(a.sun_path, notifyName.data(), notifyName.size());
	a.sun_path[0] = '\0';
	ASSERT_EQ(::bind(notify, reinterpret_cast<sockaddr *>(&a),
			 socklen_t(offsetof(sockaddr_un, sun_path) + notifyName.size())),
		  0);

	// Both vivid instances' HDMI inputs at 640x480p60, looping their outputs back; the
	// instances run free, so a pair may be up to a frame period apart.
	char extra[96];
	std::snprintf(extra, sizeof(extra), "0x%x=1, 0x%x=2", kLoopVideo, kOsdTextMode);
	mocapi::test::writeFile(
	    dir + "/vivid.conf",
	    "[run]\ncalibration = take/calib.txt\ndetection = take/mocapi.conf\nbackground = bg\n"
	    "status_interval_s = 1\n"
	    "[camera.left]\nsource = v4l2\ndevice = " +
		node(0, 0) +
		"\ninput = 0\n"
		"[camera.right]\nsource = v4l2\ndevice = " +
		node(1, 0) +
		"\ninput = 0\n"
		"[video]\nwidth = 640\nheight = 480\nfps = 60\nformat = yuyv\n"
		"[controls]\nextra = " +
		std::string(extra) +
		"\n"
		"[pairing]\nmax_skew_ms = 16.6\n"
		"[output]\nudp = 127.0.0.1:" +
		std::to_string(udp.port()) + "\nserial = " + ptyName + "\n");
	const pid_t pid = spawn("exec '" + kMocapi + "' run --config '" + dir + "/vivid.conf' 2>'" +
				    dir + "/run.out'",
				{"NOTIFY_SOCKET=" + notifyName});
	ASSERT_GT(pid, 0);

	std::vector<mc_pose> got;
	std::string serial;
	std::vector<std::string> notes;
	auto drain = [&] {
		uint8_t buf[4096];
		long n;
		while ((n = udp.receive(buf, sizeof(buf), 0)) > 0) {
			mc_pose p;
			if (mc_parse(buf, size_t(n), &p) == MC_OK)
				got.push_back(p);
		}
		ssize_t m;
		while ((m = ::read(master, buf, sizeof(buf))) > 0)
			serial.append(reinterpret_cast<char *>(buf), size_t(m));
		char note[1024];
		ssize_t k;
		while ((k = ::recv(notify, note, sizeof(note), 0)) > 0)
			notes.emplace_back(note, size_t(k));
	};
	// Streaming once READY=1 arrives.
	const auto readyBy = std::chrono::steady_clock::now() + std::chrono::seconds(60);
	while (std::find(notes.begin(), notes.end(), "READY=1") == notes.end() &&
	       std::chrono::steady_clock::now() < readyBy) {
		drain();
		std::this_thread::sleep_for(std::chrono::milliseconds(5));
	}
	ASSERT_NE(std::find(notes.begin(), notes.end(), "READY=1"), notes.end())
	    << slurp(dir + "/run.out");
	const size_t before = got.size(); // packets of whatever vivid showed before the take

	Player player[2];
	const std::vector<std::vector<uint8_t>> frames[2] = {yuyvFrames(take + "/left.y4m"),
							     yuyvFrames(take + "/right.y4m")};
	for (int n = 0; n < 2; ++n)
		ASSERT_TRUE(player[n].open(n, &err)) << err;
	// Frame k queued `repeat` times on both outputs (0.2 s; 0.5 s in the arm64 guest, whose
	// emulated CPU runs the pipeline a few times slower), the last one held a while longer.
	const int repeat = std::string(std::getenv("MOCAPI_VM")) == "arm64" ? 30 : 12;
	const int total = (kFrames + 2) * repeat;
	int pushed = 0;
	const auto playBy = std::chrono::steady_clock::now() + std::chrono::seconds(60);
	while (pushed < total && std::chrono::steady_clock::now() < playBy) {
		// Both outputs in lockstep (the same frame queued on each at once), so the two
		// loopbacks show a frame change at most one output period apart.
		while (pushed < total && player[0].ready() && player[1].ready()) {
			const size_t k = size_t(std::min(pushed / repeat, kFrames - 1));
			ASSERT_TRUE(player[0].push(frames[0][k]) && player[1].push(frames[1][k]));
			++pushed;
		}
		drain();
		std::this_thread::sleep_for(std::chrono::milliseconds(2));
	}
	const auto settle = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
	while (std::chrono::steady_clock::now() < settle) {
		drain();
		std::this_thread::sleep_for(std::chrono::milliseconds(5));
	}
	ASSERT_EQ(kill(pid, SIGTERM), 0);
	const int rc = waitExit(pid, 20);
	drain();
	::close(notify);
	::close(master);
	::close(slave);
	const std::string log = slurp(dir + "/run.out");
	std::printf("%s", log.c_str());
	ASSERT_EQ(rc, 0) << log;
	EXPECT_NE(log.find("stopped (SIGTERM)"), std::string::npos);
	ASSERT_FALSE(notes.empty());
	EXPECT_EQ(notes.back(), "STOPPING=1");

	// No gaps: UDP and serial carry the same sequence from 0.
	for (size_t k = 0; k < got.size(); ++k)
		ASSERT_EQ(got[k].seq, k) << "UDP sequence gap";
	const std::vector<mc_pose> ser = deframe(serial);
	ASSERT_GE(ser.size() + 1, got.size());
	for (size_t k = 0; k < ser.size(); ++k)
		ASSERT_EQ(ser[k].seq, k) << "serial sequence gap";

	// Each packet after the take started is one of its frames, in order; every frame seen.
	size_t first = before;
	while (first < got.size() && !samePose(got[first], ref[0], 3))
		++first;
	ASSERT_LT(first, got.size()) << "no packet matched the take's first frame";
	// A frame the daemon never caught as a clean pair (it drops pairs when the pipeline is
	// slower than the cameras, as under an emulated CPU) is skipped: up to kMaxSkip ahead.
	constexpr int kMaxSkip = 3;
	int k = 0, matched = 0, straddled = 0;
	std::vector<int> seen(kFrames, 0);
	size_t lastMatched = first;
	for (size_t i = first; i < got.size(); ++i) {
		int hit = -1;
		for (int j = k; j < kFrames && j <= k + kMaxSkip && hit < 0; ++j)
			if (samePose(got[i], ref[size_t(j)], 3))
				hit = j;
		if (hit < 0) {
			if (straddled++ < 3) { // the first few, for the log
				std::printf("packet %zu matches no frame near %d:", i, k);
				for (unsigned m = 0; m < got[i].marker_count; ++m)
					std::printf(" [%d %d,%d,%d | %d %d,%d,%d]",
						    got[i].markers[m].state, got[i].markers[m].x,
						    got[i].markers[m].y, got[i].markers[m].z,
						    ref[size_t(k)].markers[m].state,
						    ref[size_t(k)].markers[m].x,
						    ref[size_t(k)].markers[m].y,
						    ref[size_t(k)].markers[m].z);
				std::printf("\n");
			}
			continue;
		}
		k = hit;
		++seen[size_t(k)];
		++matched;
		lastMatched = i;
	}
	const int framesSeen =
	    int(std::count_if(seen.begin(), seen.end(), [](int n) { return n > 0; }));
	const int span = int(lastMatched - first + 1);
	std::printf(
	    "packets: %zu before the take, %d from its first to its last frame: %d matched "
	    "one (%d of the %d take frames seen, each at most %d times), %d matched none (a "
	    "pair across a frame change)\n",
	    first, span, matched, framesSeen, kFrames, *std::max_element(seen.begin(), seen.end()),
	    straddled);
	// Nearly every frame came back, and most pairs are of one frame: a change of frame
	// straddles a pair or two of the several a frame is shown for.
	EXPECT_GE(framesSeen, kFrames - 2);
	EXPECT_GE(matched * 10, span * 6);
}
