// `mocapi record` (the daemon, recording what it tracks) on real V4L2 devices, inside the test
// VM (tools/vm/run.sh --setup vivid): a take is played into the HDMI outputs of two vivid
// instances, whose loopback hands the frames bit-exact to their HDMI capture inputs; the daemon
// captures both through the V4L2 source, pairs, tracks, sends pose packets over UDP and a
// pseudo-terminal and records every tracked pair. Checks:
//   - no gaps: UDP and serial carry the sequence 0..N-1, one packet per recorded pair;
//   - the same pipeline on the same frames: `mocapi replay` of the recording gives the UDP
//     packets byte for byte (times, markers, joints, CRC);
//   - against the take played: every recorded frame (after the take began) is one of the take's
//     frames, bit-exact, in order; a pair is the same take frame from both cameras except
//     where a change of frame falls between the two captures, and then the two are adjacent
//     frames; every take frame is tracked as a same-frame pair; every same-frame packet finds
//     the same markers as `mocapi replay` of the take at that frame, and every marker both
//     measure in two views is within 3 mm of replay's. SIGTERM stops the daemon with exit 0.
//
// What the loopback cannot give: the two vivid instances run their output and capture threads
// on their own jiffy clocks, started when each stream starts, so a change of frame reaches the
// two captures up to a frame period apart; a pair formed across it holds frames k and k+1.
// Such packets are checked against the replay of the recording only (the same bytes), and
// their number is bounded by the changes of frame. The player holds each take frame until the
// daemon has tracked it a few times, so the tracker sees each frame several times where replay
// of the take sees it once: where a marker's depth leans on its track (a marker one view
// misses comes out single-view, its depth from the track), the history differs, so marker
// states (measured or single-view) may differ from replay of the take; positions measured in
// both views do not. The detection settings turn the One Euro filter off, so a frame seen
// several times gives the same positions each time.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "dsp/image.hpp"
#include "hal/clock.hpp"
#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "support/files.hpp"
#include "support/notify_socket.hpp"
#include "support/process.hpp"
#include "support/pty.hpp"
#include "support/vivid.hpp"
#include "take/y4m.hpp"
#include "tiny_take.hpp"

extern char **environ;

namespace {

namespace fs = std::filesystem;
const std::string kMocapi = MOCAPI_BIN;
constexpr int kFrames = 16;

using mocapi::test::kVividLoopVideo;
using mocapi::test::kVividOsdTextMode;

std::string node(int instance, int index)
{
	return mocapi::test::vividNode(instance, index);
}

pid_t spawn(const std::string &cmd, const std::vector<std::string> &env = {})
{
	return mocapi::test::spawnShell(cmd, env);
}

using mocapi::test::waitExit;

// Output buffers queued on each vivid output: enough (0.13 s) that an output does not run dry
// while the test thread waits for the CPU; with none queued, vivid's capture shows its own
// test pattern instead of the loopback.
constexpr uint32_t kOutputBuffers = 8;

// FNV-1a of a frame's samples (planar 4:2:2 as a take stores them), to find a captured frame
// among the take's.
uint64_t frameHash(const mocapi::dsp::ImageView &v, int w, int h)
{
	uint64_t x = 1469598103934665603ull;
	auto add = [&](const uint8_t *p, int n) {
		for (int i = 0; i < n; ++i)
			x = (x ^ p[i]) * 1099511628211ull;
	};
	for (int y = 0; y < h; ++y)
		add(v.plane0 + y * v.stride0, w);
	for (int y = 0; y < h; ++y)
		add(v.plane1 + y * v.stride1, w / 2);
	for (int y = 0; y < h; ++y)
		add(v.plane2 + y * v.stride2, w / 2);
	return x;
}

std::vector<uint64_t> frameHashes(const std::string &y4m)
{
	mocapi::fw::Y4mReader r;
	std::string err;
	std::vector<uint64_t> out;
	EXPECT_TRUE(r.open(y4m, &err)) << err;
	mocapi::dsp::ImageView v;
	while (r.next(&v, &err) == mocapi::fw::FrameReader::Result::kFrame)
		out.push_back(frameHash(v, r.width(), r.height()));
	return out;
}

// The packets of a capture file (PROTOCOL.md framing) as their raw bytes.
std::vector<std::string> deframeRaw(const std::string &bytes)
{
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<std::string> out;
	for (char c : bytes)
		if (mc_deframer_push(&d, uint8_t(c)) == MC_FRAME)
			out.emplace_back(reinterpret_cast<const char *>(d.buf), d.len);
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
	    << mocapi::test::readFile(dir + "/ref.out");
	const std::vector<mc_pose> ref = deframe(mocapi::test::readFile(dir + "/ref.bin"));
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
	mocapi::test::Pty pty;
	ASSERT_TRUE(pty.open(true));
	const std::string notifyName = "@mocapi-live-vivid-" + std::to_string(::getpid());
	const int notify = mocapi::test::bindNotifySocket(notifyName);
	ASSERT_GE(notify, 0) << std::strerror(errno);

	// Both vivid instances' HDMI inputs at 640x480p60, looping their outputs back; the
	// instances run free, so a pair may be up to a frame period apart.
	char extra[96];
	std::snprintf(extra, sizeof(extra), "0x%x=1, 0x%x=2", kVividLoopVideo, kVividOsdTextMode);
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
		std::to_string(udp.port()) + "\nserial = " + pty.name + "\n");
	const std::string rec = dir + "/rec";
	const pid_t pid = spawn("exec '" + kMocapi + "' record '" + rec + "' --config '" + dir +
				    "/vivid.conf' 2>'" + dir + "/run.out'",
				{"NOTIFY_SOCKET=" + notifyName});
	ASSERT_GT(pid, 0);

	std::vector<mc_pose> got;
	std::vector<std::string> gotRaw;
	std::string serial;
	std::vector<std::string> notes;
	auto drain = [&] {
		uint8_t buf[4096];
		long n;
		while ((n = udp.receive(buf, sizeof(buf), 0)) > 0) {
			mc_pose p;
			if (mc_parse(buf, size_t(n), &p) == MC_OK) {
				got.push_back(p);
				gotRaw.emplace_back(reinterpret_cast<const char *>(buf), size_t(n));
			}
		}
		ssize_t m;
		while ((m = ::read(pty.master, buf, sizeof(buf))) > 0)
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
	    << mocapi::test::readFile(dir + "/run.out");
	mocapi::test::VividOutput player[2];
	const std::vector<std::vector<uint8_t>> frames[2] = {mocapi::test::yuyvFrames(take + "/left.y4m"),
							     mocapi::test::yuyvFrames(take + "/right.y4m")};
	for (int n = 0; n < 2; ++n)
		ASSERT_TRUE(player[n].open(n, kOutputBuffers, &err)) << err;
	// Frame k stays on both outputs (re-queued as the outputs take buffers back, so they never
	// run dry) until the daemon has sent kPerFrame packets of pairs captured after the frame
	// reached both captures: at most the queue's depth of output periods after it was first
	// queued, plus one capture period. Whatever the daemon's speed (an emulated CPU, a loaded
	// machine), it tracks every frame; the recording (1.2 MB a pair) stays small.
	constexpr int kPerFrame = 3;
	const uint64_t shownWithinUs = uint64_t(kOutputBuffers + 2) * 16'667u;
	int shown = 0;
	uint64_t visibleUs = 0; // CLOCK_MONOTONIC µs by which frame shown shows on both captures
	size_t counted = got.size();
	int afterVisible = 0;
	const auto playBy = std::chrono::steady_clock::now() + std::chrono::seconds(150);
	auto nowUs = [] { return uint64_t(mocapi::hal::monotonicNs() / 1000u); };
	bool queuedK = false;
	while (std::chrono::steady_clock::now() < playBy) {
		// Both outputs in lockstep (the same frame queued on each at once), so the two
		// loopbacks show a frame change at most one output period apart.
		while (player[0].ready() && player[1].ready()) {
			ASSERT_TRUE(player[0].push(frames[0][size_t(shown)], &err) &&
				    player[1].push(frames[1][size_t(shown)], &err))
			    << err;
			if (!queuedK) {
				queuedK = true;
				visibleUs = nowUs() + shownWithinUs;
			}
		}
		drain();
		for (; counted < got.size(); ++counted)
			afterVisible += queuedK && got[counted].t_us > visibleUs;
		if (afterVisible >= kPerFrame) {
			if (shown == kFrames - 1)
				break;
			++shown;
			queuedK = false;
			afterVisible = 0;
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(2));
	}
	ASSERT_EQ(shown, kFrames - 1) << "the daemon tracked frames too slowly: " << got.size()
				  << " packets";
	// The last frame stays queued until the daemon has stopped, so every frame it captured
	// after the take began is one of the take's.
	std::atomic<bool> stopFeeding{false};
	std::thread feeder([&] {
		std::string feedErr;  // a driver error ends the feeding; the frames then stop changing
		while (!stopFeeding.load()) {
			while (player[0].ready() && player[1].ready())
				if (!player[0].push(frames[0][kFrames - 1], &feedErr) ||
				    !player[1].push(frames[1][kFrames - 1], &feedErr))
					return;
			std::this_thread::sleep_for(std::chrono::milliseconds(2));
		}
	});
	ASSERT_EQ(kill(pid, SIGTERM), 0);
	const int rc = waitExit(pid, 20);
	stopFeeding.store(true);
	feeder.join();
	drain();
	::close(notify);
	pty.close();
	const std::string log = mocapi::test::readFile(dir + "/run.out");
	std::printf("%s", log.c_str());
	ASSERT_EQ(rc, 0) << log;
	EXPECT_NE(log.find("stopped (SIGTERM)"), std::string::npos);
	ASSERT_FALSE(notes.empty());
	EXPECT_EQ(notes.back(), "STOPPING=1");

	// One packet per recorded pair, no gaps: UDP and serial carry the sequence 0..N-1.
	const size_t at = log.find("mocapi: recorded ");
	ASSERT_NE(at, std::string::npos) << log;
	const size_t recorded = std::stoul(log.substr(at + 17));
	ASSERT_EQ(got.size(), recorded) << "every recorded pair sent, every packet received";
	for (size_t k = 0; k < got.size(); ++k)
		ASSERT_EQ(got[k].seq, k) << "UDP sequence gap";
	const std::vector<mc_pose> ser = deframe(serial);
	ASSERT_EQ(ser.size(), got.size());
	for (size_t k = 0; k < ser.size(); ++k)
		ASSERT_EQ(ser[k].seq, k) << "serial sequence gap";

	// The same pipeline on the same frames: replay of the recording, byte for byte.
	ASSERT_EQ(waitExit(spawn("'" + kMocapi + "' replay '" + rec +
				 "' --no-progress --rate max --capture '" + dir + "/rec.bin' >'" +
				 dir + "/rec.out' 2>&1"),
			   120),
		  0)
	    << mocapi::test::readFile(dir + "/rec.out");
	const std::vector<std::string> replayed = deframeRaw(mocapi::test::readFile(dir + "/rec.bin"));
	ASSERT_EQ(replayed.size(), gotRaw.size());
	size_t identical = 0;
	for (size_t k = 0; k < gotRaw.size(); ++k) {
		EXPECT_EQ(replayed[k], gotRaw[k]) << "packet " << k << " differs from its replay";
		identical += replayed[k] == gotRaw[k];
	}

	// Which take frame each camera captured, found by its samples (the loopback is bit-exact).
	std::map<uint64_t, int> takeFrame[2];
	for (int v = 0; v < 2; ++v) {
		const std::vector<uint64_t> h = frameHashes(take + (v ? "/right.y4m" : "/left.y4m"));
		ASSERT_EQ(h.size(), size_t(kFrames));
		for (int k = 0; k < kFrames; ++k)
			takeFrame[v][h[size_t(k)]] = k;
		ASSERT_EQ(takeFrame[v].size(), size_t(kFrames)) << "the take's frames all differ";
	}
	const std::vector<uint64_t> recHash[2] = {frameHashes(rec + "/left.y4m"),
						  frameHashes(rec + "/right.y4m")};
	ASSERT_EQ(recHash[0].size(), recorded);
	ASSERT_EQ(recHash[1].size(), recorded);
	std::vector<int> kOf[2];
	for (int v = 0; v < 2; ++v)
		for (uint64_t h : recHash[v]) {
			const auto it = takeFrame[v].find(h);
			kOf[v].push_back(it == takeFrame[v].end() ? -1 : it->second);
		}
	// The first pair in which both cameras show the take. Before it each capture shows
	// vivid's own picture; the two loopbacks start up to a period apart, so one pair may
	// hold the take's first frame beside vivid's picture.
	size_t first = 0;
	while (first < recorded && (kOf[0][first] < 0 || kOf[1][first] < 0)) {
		for (int v = 0; v < 2; ++v)
			ASSERT_LE(kOf[v][first], 0)
			    << "pair " << first << ": camera " << v
			    << " shows a later take frame while the other still shows vivid's";
		++first;
	}
	ASSERT_LT(first, recorded) << "no recorded pair shows the take in both cameras";
	int prev[2] = {0, 0}, mixed = 0, sameFrame = 0, worstMm = 0;
	int measuredBoth = 0, offMeasured = 0, sameStates = 0, sameFound = 0;
	size_t mismatched = 0;
	std::vector<int> seen(kFrames, 0);
	// Per change of frame k -> k + 1: the capture times of the first and last pair that
	// straddles it (one camera already at k + 1, the other still at k).
	std::vector<uint64_t> straddleFirstUs(kFrames, UINT64_MAX), straddleLastUs(kFrames, 0);
	for (size_t i = first; i < recorded; ++i) {
		const int kl = kOf[0][i], kr = kOf[1][i];
		ASSERT_GE(kl, 0) << "pair " << i << ": the left frame is none of the take's";
		ASSERT_GE(kr, 0) << "pair " << i << ": the right frame is none of the take's";
		ASSERT_GE(kl, prev[0]) << "pair " << i << ": left frames in order";
		ASSERT_GE(kr, prev[1]) << "pair " << i << ": right frames in order";
		ASSERT_LE(std::abs(kl - kr), 1) << "pair " << i << ": frames " << kl << ", " << kr;
		prev[0] = kl;
		prev[1] = kr;
		if (kl != kr) {
			++mixed;
			const size_t k = size_t(std::min(kl, kr));
			straddleFirstUs[k] = std::min(straddleFirstUs[k], got[i].t_us);
			straddleLastUs[k] = std::max(straddleLastUs[k], got[i].t_us);
			continue;
		}
		++sameFrame;
		++seen[size_t(kl)];
		const mc_pose &p = got[i], &b = ref[size_t(kl)];
		ASSERT_EQ(p.marker_count, b.marker_count) << "pair " << i;
		bool states = true, found = true;
		for (unsigned m = 0; m < p.marker_count; ++m) {
			const auto &x = p.markers[m], &y = b.markers[m];
			states = states && x.state == y.state;
			found = found && (x.state == MC_STATE_MISSING) == (y.state == MC_STATE_MISSING);
			if (x.state != MC_STATE_MEASURED || y.state != MC_STATE_MEASURED)
				continue;
			++measuredBoth;
			const int d = std::max({std::abs(x.x - y.x), std::abs(x.y - y.y),
						std::abs(x.z - y.z)});
			worstMm = std::max(worstMm, d);
			offMeasured += d > 3;
		}
		sameStates += states;
		sameFound += found;
		if (!states && mismatched++ < 3) {
			std::printf("pair %zu (frame %d, sighting %d): states or positions differ from "
				    "replay's [live | replay]:",
				    i, kl, seen[size_t(kl)]);
			for (unsigned m = 0; m < p.marker_count; ++m)
				std::printf(" [%d %d,%d,%d | %d %d,%d,%d]", p.markers[m].state,
					    p.markers[m].x, p.markers[m].y, p.markers[m].z,
					    b.markers[m].state, b.markers[m].x, b.markers[m].y,
					    b.markers[m].z);
			std::printf("\n");
		}
	}
	const int framesSeen =
	    int(std::count_if(seen.begin(), seen.end(), [](int n) { return n > 0; }));
	std::printf("recorded %zu pairs (%zu before the take), %zu packets byte-identical to the "
		    "replay of the recording; of the take's span: %d same-frame pairs (%d of %d take "
		    "frames, each %d..%d times), %d across a change of frame. Same-frame packets vs "
		    "replay of the take: %d with the same marker states, %d with the same markers "
		    "found; %d markers measured in both, %d beyond 3 mm, worst %d mm\n",
		    recorded, first, identical, sameFrame, framesSeen, kFrames,
		    *std::min_element(seen.begin(), seen.end()),
		    *std::max_element(seen.begin(), seen.end()), mixed, sameStates, sameFound,
		    measuredBoth, offMeasured, worstMm);
	EXPECT_EQ(framesSeen, kFrames) << "every take frame tracked as a same-frame pair";
	// Both outputs get frame k + 1 in the same turn, but behind queues that may differ by up
	// to kOutputBuffers - 1 buffers: a change reaches the two captures at most that many
	// output periods apart (plus one for the capture's own period), so the pairs straddling
	// one change span no more than that. Pairs are taken by capture time, so most pairs
	// show one frame.
	for (int k = 0; k + 1 < kFrames; ++k) {
		if (straddleLastUs[size_t(k)] != 0) {
			EXPECT_LE(straddleLastUs[size_t(k)] - straddleFirstUs[size_t(k)],
				  uint64_t(kOutputBuffers) * 16'683u)
			    << "pairs straddling the change from take frame " << k << " to " << k + 1;
		}
	}
	EXPECT_GT(sameFrame, mixed);
	EXPECT_EQ(sameFound, sameFrame) << "the same markers found as replay of the take";
	EXPECT_EQ(offMeasured, 0) << "markers measured in both views agree within 3 mm";
}
