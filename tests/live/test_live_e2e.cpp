// `mocapi run` end to end on the host: two replay cameras playing a synthesized take stand in
// for the live cameras; pose packets go over UDP and a pseudo-terminal serial line and are
// decoded with packet.h, then compared with `mocapi replay` of the same take. Also: the
// background learned by `mocapi background`, systemd notification (READY, STATUS, WATCHDOG,
// STOPPING on an abstract socket), a clean exit 0 on SIGTERM, and `mocapi record` giving a
// take whose replay equals the original's, and the VMC bundles and BVH of a lossless run
// equal `mocapi replay --vmc --bvh`'s.
#include <gtest/gtest.h>

#include <signal.h>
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
#include <sstream>
#include <thread>
#include <vector>

#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "support/files.hpp"
#include "support/notify_socket.hpp"
#include "support/process.hpp"
#include "support/pty.hpp"
#include "support/synth_take.hpp"
#include "support/temp_dir.hpp"
#include "take.hpp"
#include "support/mocapi_command.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kMocapi = mocapi::test::mocapiCommand();
constexpr int kFrames = 48;

using mocapi::test::spawnShell;
using mocapi::test::waitExit;

int run(const std::string &cmd, int timeoutSeconds = 180)
{
	return mocapi::test::runShell(cmd, timeoutSeconds);
}

std::vector<mc_pose> deframe(const std::string &bytes, int *rejected)
{
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<mc_pose> out;
	*rejected = 0;
	for (char c : bytes) {
		const int r = mc_deframer_push(&d, uint8_t(c));
		if (r == MC_FRAME) {
			mc_pose p;
			if (mc_parse(d.buf, d.len, &p) == MC_OK)
				out.push_back(p);
			else
				++*rejected;
		} else if (r < 0) {
			++*rejected;
		}
	}
	return out;
}

// Everything a run sends, gathered while it runs: UDP datagrams, serial bytes from the
// pty master, notification datagrams.
class Listeners {
public:
	void open()
	{
		std::string err;
		ASSERT_TRUE(udp_.open("127.0.0.1:0", &err)) << err;
		ASSERT_TRUE(pty_.open(true));
		notifyName_ = "@mocapi-live-e2e-" + std::to_string(::getpid()) + "-" +
			      std::to_string(++serial_);
		notify_ = mocapi::test::bindNotifySocket(notifyName_);
		ASSERT_GE(notify_, 0) << std::strerror(errno);
		thread_ = std::thread([this] { loop(); });
	}
	void close()
	{
		stop_ = true;
		if (thread_.joinable())
			thread_.join();
		pty_.close();
		if (notify_ >= 0)
			::close(notify_);
		notify_ = -1;
	}
	~Listeners() { close(); }
	std::string udpSpec() const { return "127.0.0.1:" + std::to_string(udp_.port()); }
	const std::string &ptyName() const { return pty_.name; }
	const std::string &notifyName() const { return notifyName_; }

	std::vector<mc_pose> udp;
	std::atomic<size_t> udpCount{0};
	int udpRejected = 0;
	std::string serial;
	std::vector<std::string> notes;

private:
	void loop()
	{
		uint8_t buf[4096];
		// Keep reading a little after stop_ so nothing sent before the exit is missed.
		int idleAfterStop = 0;
		while (idleAfterStop < 20) {
			bool any = false;
			const long n = udp_.receive(buf, sizeof(buf), 1);
			if (n > 0) {
				mc_pose p;
				if (mc_parse(buf, size_t(n), &p) == MC_OK) {
					udp.push_back(p);
					udpCount.store(udp.size());
				} else
					++udpRejected;
				any = true;
			}
			const ssize_t m = ::read(pty_.master, buf, sizeof(buf));
			if (m > 0) {
				serial.append(reinterpret_cast<char *>(buf), size_t(m));
				any = true;
			}
			char note[1024];
			const ssize_t k = ::recv(notify_, note, sizeof(note), 0);
			if (k > 0) {
				notes.emplace_back(note, size_t(k));
				any = true;
			}
			if (stop_ && !any)
				++idleAfterStop;
		}
	}
	mocapi::hal::UdpReceiver udp_;
	mocapi::test::Pty pty_;
	int notify_ = -1;
	std::string notifyName_;
	std::thread thread_;
	std::atomic<bool> stop_{false};
	static inline int serial_ = 0;
};

// The datagrams arriving on one local UDP port while it runs (VMC bundles).
class BundleListener {
public:
	void open()
	{
		std::string err;
		ASSERT_TRUE(udp_.open("127.0.0.1:0", &err)) << err;
		thread_ = std::thread([this] {
			uint8_t buf[4096];
			int idleAfterStop = 0;
			while (idleAfterStop < 20) {
				const long n = udp_.receive(buf, sizeof(buf), 1);
				if (n > 0)
					bundles.emplace_back(reinterpret_cast<char *>(buf),
							     size_t(n));
				else if (stop_)
					++idleAfterStop;
			}
		});
	}
	void close()
	{
		stop_ = true;
		if (thread_.joinable())
			thread_.join();
	}
	~BundleListener() { close(); }
	std::string spec() const { return "127.0.0.1:" + std::to_string(udp_.port()); }

	std::vector<std::string> bundles;

private:
	mocapi::hal::UdpReceiver udp_;
	std::thread thread_;
	std::atomic<bool> stop_{false};
};

// A VMC bundle without the value of its /VMC/Ext/T message (the pose time in seconds: the
// take's clock in replay, CLOCK_MONOTONIC live). Empty when the message is missing.
std::string withoutVmcTime(std::string b)
{
	static const std::string kT("/VMC/Ext/T\0\0,f\0\0", 16);
	const size_t at = b.find(kT);
	if (at == std::string::npos || at + kT.size() + 4 > b.size())
		return {};
	b.replace(at + kT.size(), 4, 4, '\0');
	return b;
}

int countNotes(const std::vector<std::string> &notes, const std::string &prefix)
{
	int n = 0;
	for (const std::string &s : notes)
		n += s.compare(0, prefix.size(), prefix) == 0 ? 1 : 0;
	return n;
}

class LiveE2e : public ::testing::Test {
protected:
	static void SetUpTestSuite()
	{
		dir_ = mocapi::test::freshTempDir("live_e2e").string();
		take_ = dir_ + "/take";
		std::string err;
		ASSERT_TRUE(mocapi::test::writeCalibratedTake(mocapi::test::smallReachTake(take_, kFrames), &err)) << err;
		// The reference: replay's packets (capture file) and poses CSV.
		ASSERT_EQ(run(kMocapi + " replay '" + take_ +
			      "' --no-progress --rate max --csv '" + dir_ +
			      "/ref.csv' --capture '" + dir_ + "/ref.bin' >'" + dir_ +
			      "/ref.out' 2>&1"),
			  0)
		    << mocapi::test::readFile(dir_ + "/ref.out");
		int rejected = 0;
		ref_ = deframe(mocapi::test::readFile(dir_ + "/ref.bin"), &rejected);
		ASSERT_EQ(rejected, 0);
		ASSERT_EQ(ref_.size(), size_t(kFrames));
		// The background from the replay cameras' empty scenes.
		writeConfig("bg.conf", "[replay]\npace = max\n");
		ASSERT_EQ(run(kMocapi + " background --config '" + dir_ + "/bg.conf' >'" +
			      dir_ + "/bg.out' 2>&1"),
			  0)
		    << mocapi::test::readFile(dir_ + "/bg.out");
	}
	static void TearDownTestSuite() { fs::remove_all(dir_); }

	static void writeConfig(const std::string &name, const std::string &extra)
	{
		mocapi::test::writeFile(dir_ + "/" + name, "[run]\nbackground = bg\nstatus_interval_s = 0.5\n"
					"[replay]\ntake = take\n" +
					    extra.substr(extra.find('\n') + 1));
		// `extra` starts with "[replay]\n" so its keys join that section.
	}

	// Markers and joints of two packets: the same states, positions within tolMm.
	static void expectSamePose(const mc_pose &a, const mc_pose &b, int tolMm,
				   const std::string &what)
	{
		ASSERT_EQ(a.marker_count, b.marker_count) << what;
		for (unsigned m = 0; m < a.marker_count; ++m) {
			EXPECT_EQ(a.markers[m].state, b.markers[m].state)
			    << what << " marker " << m;
			EXPECT_LE(std::abs(a.markers[m].x - b.markers[m].x), tolMm)
			    << what << " marker " << m;
			EXPECT_LE(std::abs(a.markers[m].y - b.markers[m].y), tolMm)
			    << what << " marker " << m;
			EXPECT_LE(std::abs(a.markers[m].z - b.markers[m].z), tolMm)
			    << what << " marker " << m;
		}
		for (unsigned j = 0; j < a.joint_count; ++j)
			EXPECT_EQ(a.joints[j].state, b.joints[j].state) << what << " joint " << j;
	}

	static inline std::string dir_, take_;
	static inline std::vector<mc_pose> ref_;
};

} // namespace

TEST_F(LiveE2e, BackgroundCommandWritesTheEmptySceneFiles)
{
	// The replay cameras played the take's empty scene: the files hold the same frames.
	for (const char *v : {"left", "right"}) {
		const std::string got = mocapi::test::readFile(dir_ + "/bg/" + std::string(v) + "_bg.y4m");
		const std::string want = mocapi::test::readFile(take_ + "/" + std::string(v) + "_bg.y4m");
		ASSERT_FALSE(got.empty()) << v;
		const size_t gh = got.find("FRAME"), wh = want.find("FRAME");
		EXPECT_EQ(got.substr(gh), want.substr(wh)) << v << ": frames differ";
	}
	EXPECT_NE(mocapi::test::readFile(dir_ + "/bg.out").find("background learned"), std::string::npos);
}

TEST_F(LiveE2e, BackgroundIntoTheTakeItPlaysIsRefusedAndTheTakeStaysAsItWas)
{
	// The replay cameras play the take's empty scenes (take/*_bg.y4m) while learning; a
	// background directory that is the take itself would replace them.
	mocapi::test::writeFile(dir_ + "/self.conf", "[run]\nbackground = take\n[replay]\ntake = take\npace = max\n");
	const std::string before[2] = {mocapi::test::readFile(take_ + "/left_bg.y4m"), mocapi::test::readFile(take_ + "/right_bg.y4m")};
	EXPECT_NE(run(kMocapi + " background --config '" + dir_ + "/self.conf' >'" + dir_ +
		      "/self.out' 2>&1"),
		  0);
	const std::string out = mocapi::test::readFile(dir_ + "/self.out");
	EXPECT_NE(out.find("left_bg.y4m: is an input of this run"), std::string::npos) << out;
	EXPECT_EQ(mocapi::test::readFile(take_ + "/left_bg.y4m"), before[0]);
	EXPECT_EQ(mocapi::test::readFile(take_ + "/right_bg.y4m"), before[1]);
	for (const auto &e : fs::directory_iterator(take_))
		EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(LiveE2e, LosslessRunOverUdpAndSerialEqualsReplay)
{
	Listeners ls;
	ASSERT_NO_FATAL_FAILURE(ls.open());
	writeConfig("lossless.conf", "[replay]\npace = max\n[output]\nudp = " + ls.udpSpec() +
					 "\nserial = " + ls.ptyName() + "@921600\n");
	const pid_t pid = spawnShell("exec " + kMocapi + " run --config '" + dir_ +
				    "/lossless.conf' 2>'" + dir_ + "/lossless.out'",
				{"NOTIFY_SOCKET=" + ls.notifyName(), "WATCHDOG_USEC=100000"});
	ASSERT_GT(pid, 0);
	const int rc = waitExit(pid, 120);
	ls.close();
	const std::string log = mocapi::test::readFile(dir_ + "/lossless.out");
	ASSERT_EQ(rc, 0) << log;
	EXPECT_NE(log.find("stopped (the recorded sources ended)"), std::string::npos) << log;

	int rejected = 0;
	const std::vector<mc_pose> serial = deframe(ls.serial, &rejected);
	EXPECT_EQ(rejected, 0);
	EXPECT_EQ(ls.udpRejected, 0);
	ASSERT_EQ(ls.udp.size(), size_t(kFrames)) << log;
	ASSERT_EQ(serial.size(), size_t(kFrames)) << log;
	for (size_t k = 0; k < size_t(kFrames); ++k) {
		const std::string what = "packet " + std::to_string(k);
		EXPECT_EQ(ls.udp[k].seq, k) << "no gaps";
		EXPECT_EQ(serial[k].seq, k) << "no gaps";
		EXPECT_EQ(ls.udp[k].flags, ref_[k].flags);
		// Live times are CLOCK_MONOTONIC; their spacing is the take's exactly.
		EXPECT_EQ(ls.udp[k].t_us - ls.udp[0].t_us, ref_[k].t_us - ref_[0].t_us) << what;
		// Every pair processed: the same pose as replay's, to the millimetre and Q14.
		expectSamePose(ls.udp[k], ref_[k], 0, what + " (udp)");
		expectSamePose(serial[k], ref_[k], 0, what + " (serial)");
		for (unsigned j = 0; j < ref_[k].joint_count; ++j) {
			EXPECT_EQ(ls.udp[k].joints[j].w, ref_[k].joints[j].w) << what;
			EXPECT_EQ(ls.udp[k].joints[j].x, ref_[k].joints[j].x) << what;
		}
	}
	// systemd: READY first, a watchdog ping, status lines, STOPPING last.
	ASSERT_FALSE(ls.notes.empty());
	EXPECT_EQ(ls.notes.front(), "READY=1");
	EXPECT_EQ(ls.notes.back(), "STOPPING=1");
	EXPECT_GE(countNotes(ls.notes, "WATCHDOG=1"), 1);
	EXPECT_GE(countNotes(ls.notes, "STATUS="), 1);
	EXPECT_NE(log.find("final tracking: fps L"), std::string::npos) << log;
	EXPECT_NE(log.find("drops: busy L0 R0, no partner L0 R0, superseded L0 R0"),
		  std::string::npos)
	    << log;
}

TEST_F(LiveE2e, LosslessRunVmcAndBvhEqualReplay)
{
	// The reference: replay of the take to a VMC port and a BVH file.
	BundleListener refVmc;
	ASSERT_NO_FATAL_FAILURE(refVmc.open());
	ASSERT_EQ(run(kMocapi + " replay '" + take_ + "' --no-progress --rate max --csv '" +
		      dir_ + "/vmcref.csv' --vmc " + refVmc.spec() + " --bvh '" + dir_ +
		      "/ref.bvh' >'" + dir_ + "/vmcref.out' 2>&1"),
		  0)
	    << mocapi::test::readFile(dir_ + "/vmcref.out");
	refVmc.close();

	BundleListener liveVmc;
	ASSERT_NO_FATAL_FAILURE(liveVmc.open());
	writeConfig("vmc.conf", "[replay]\npace = max\n[output]\nudp = off\nvmc = " +
				    liveVmc.spec() + "\nbvh = live.bvh\n");
	const int rc =
	    run(kMocapi + " run --config '" + dir_ + "/vmc.conf' 2>'" + dir_ + "/vmc.out'");
	liveVmc.close();
	const std::string log = mocapi::test::readFile(dir_ + "/vmc.out");
	ASSERT_EQ(rc, 0) << log;
	EXPECT_NE(log.find("bvh: " + dir_ + "/live.bvh (48 frames)"), std::string::npos) << log;

	// One bundle per frame; each equal to replay's byte for byte but for the pose time.
	ASSERT_EQ(refVmc.bundles.size(), size_t(kFrames));
	ASSERT_EQ(liveVmc.bundles.size(), size_t(kFrames)) << log;
	for (size_t k = 0; k < size_t(kFrames); ++k) {
		const std::string want = withoutVmcTime(refVmc.bundles[k]);
		ASSERT_FALSE(want.empty()) << "bundle " << k;
		EXPECT_EQ(withoutVmcTime(liveVmc.bundles[k]), want) << "bundle " << k;
	}
	// The BVH: the same file (its frame time comes from the timestamps' spacing).
	const std::string refBvh = mocapi::test::readFile(dir_ + "/ref.bvh");
	ASSERT_NE(refBvh.find("Frames: 48\n"), std::string::npos);
	EXPECT_EQ(mocapi::test::readFile(dir_ + "/live.bvh"), refBvh);
}

// Real-time pacing needs a CPU that keeps up with 60 fps: under qemu-user frames drop as late
// and the tracker's time steps differ from replay's. The suite skips before rendering its take
// there; the host build runs it, and the lossless runs above check the ARM daemon.
class LiveE2eRealtime : public LiveE2e {
protected:
#ifdef MOCAPI_RUN_PREFIX
	static void SetUpTestSuite() {}
	static void TearDownTestSuite() {}
	void SetUp() override { GTEST_SKIP() << "real-time pacing under qemu-user: the host build runs this test"; }
#endif
};

TEST_F(LiveE2eRealtime, LoopingRunStopsCleanlyOnSigterm)
{
	Listeners ls;
	ASSERT_NO_FATAL_FAILURE(ls.open());
	writeConfig("realtime.conf", "[replay]\npace = realtime\nloop = on\n[output]\nudp = " +
					 ls.udpSpec() + "\nserial = " + ls.ptyName() + "\n");
	const pid_t pid = spawnShell("exec " + kMocapi + " run --config '" + dir_ +
				    "/realtime.conf' 2>'" + dir_ + "/realtime.out'",
				{"NOTIFY_SOCKET=" + ls.notifyName(), "WATCHDOG_USEC=400000"});
	ASSERT_GT(pid, 0);
	// 48 frames at 60 fps play in 0.8 s: wait for a pass and a half of packets.
	const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
	while (ls.udpCount.load() < size_t(kFrames + kFrames / 2) &&
	       std::chrono::steady_clock::now() < deadline)
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	ASSERT_EQ(kill(pid, SIGTERM), 0);
	const auto t0 = std::chrono::steady_clock::now();
	const int rc = waitExit(pid, 10);
	const double stopS =
	    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	ls.close();
	const std::string log = mocapi::test::readFile(dir_ + "/realtime.out");
	ASSERT_EQ(rc, 0) << log;
	EXPECT_LT(stopS, 1.0) << "stopped promptly";
	EXPECT_NE(log.find("stopped (SIGTERM)"), std::string::npos) << log;
	EXPECT_NE(log.find("status tracking: fps L"), std::string::npos) << log;
	EXPECT_EQ(ls.notes.front(), "READY=1");
	EXPECT_EQ(ls.notes.back(), "STOPPING=1");
	EXPECT_GE(countNotes(ls.notes, "WATCHDOG=1"), 3);

	int rejected = 0;
	const std::vector<mc_pose> serial = deframe(ls.serial, &rejected);
	EXPECT_EQ(rejected, 0);
	ASSERT_GE(ls.udp.size(), size_t(kFrames + kFrames / 2)) << log;
	for (size_t k = 0; k < ls.udp.size(); ++k)
		ASSERT_EQ(ls.udp[k].seq, k) << "no gaps";
	// The serial line carries the same packets (the newest wins if the line lags; a pty
	// never does at these rates).
	ASSERT_GE(serial.size(), ls.udp.size() - 1);
	for (size_t k = 0; k < serial.size() && k < ls.udp.size(); ++k)
		EXPECT_EQ(serial[k].seq, k);
	// First pass: each packet is the take frame its time says; the same markers measured,
	// positions within a few mm of replay's (a frame dropped as late would change the
	// tracker's time steps a little).
	const uint64_t t0us = ls.udp[0].t_us;
	int compared = 0;
	for (const mc_pose &p : ls.udp) {
		const uint64_t dt = p.t_us - t0us;
		const size_t k = size_t((dt + 8333) / 16667);
		if (k >= size_t(kFrames))
			break;
		expectSamePose(p, ref_[k], 3, "frame " + std::to_string(k));
		++compared;
	}
	// Frames the busy pipeline dropped (a loaded machine) are missing from the comparison.
	EXPECT_GE(compared, kFrames / 2);
}

TEST_F(LiveE2e, RecordedTakeReplaysLikeTheOriginal)
{
	writeConfig("record.conf", "[replay]\npace = max\n[output]\nudp = off\n");
	const std::string rec = dir_ + "/recorded";
	ASSERT_EQ(run(kMocapi + " record '" + rec + "' --config '" + dir_ +
		      "/record.conf' >'" + dir_ + "/record.out' 2>&1"),
		  0)
	    << mocapi::test::readFile(dir_ + "/record.out");
	for (const char *f : {"left.y4m", "right.y4m", "left.ts", "right.ts", "left_bg.y4m",
			      "right_bg.y4m", "mocapi.conf", "calib.txt", "run.conf"})
		EXPECT_TRUE(fs::exists(rec + "/" + f)) << f;
	ASSERT_EQ(run(kMocapi + " replay '" + rec + "' --no-progress --csv '" + dir_ +
		      "/rec.csv' >'" + dir_ + "/rec.out' 2>&1"),
		  0)
	    << mocapi::test::readFile(dir_ + "/rec.out");
	// Row for row the same poses; only t_us differs (CLOCK_MONOTONIC vs the take's times).
	std::istringstream a(mocapi::test::readFile(dir_ + "/rec.csv")), b(mocapi::test::readFile(dir_ + "/ref.csv"));
	std::string la, lb;
	int rows = 0;
	while (std::getline(b, lb)) {
		ASSERT_TRUE(std::getline(a, la)) << "row " << rows;
		auto dropTime = [](const std::string &s) {
			const size_t c1 = s.find(','), c2 = s.find(',', c1 + 1);
			return s.substr(0, c1) + s.substr(c2);
		};
		EXPECT_EQ(dropTime(la), dropTime(lb)) << "row " << rows;
		++rows;
	}
	EXPECT_FALSE(std::getline(a, la));
	EXPECT_EQ(rows, kFrames + 1);
	// The recording's frames are the take's, byte for byte.
	const std::string got = mocapi::test::readFile(rec + "/left.y4m"), want = mocapi::test::readFile(take_ + "/left.y4m");
	EXPECT_EQ(got.substr(got.find("FRAME")), want.substr(want.find("FRAME")));
}
