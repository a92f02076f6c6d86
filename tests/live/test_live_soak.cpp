// Soak: `mocapi run` on replay cameras looping a synthesized take (pace = max: every frame, as
// fast as the pipeline goes), the pose packets over loopback UDP, for MOCAPI_SOAK_PAIRS frame
// pairs (default 3000; the full soak is 100000, README "Soak"). Checked:
//   - every pair becomes one packet and the packets' sequence numbers run 0, 1, 2, ... without
//     a gap (UDP counts no drop, the receiver sees every datagram);
//   - the daemon's resident memory, sampled from /proc/PID/statm while it runs, is flat after
//     the warm-up (the first tenth of the pairs, at least 500): at the end it is within
//     kRssEndSlackKb of its value after the warm-up, and never more than kRssPeakSlackKb above it
//     (each pass of the loop reopens the take's files: their buffers come and go). Under
//     AddressSanitizer the daemon runs with quarantine_size_mb=0, else ASan keeps every freed
//     block resident by design (overflows and leaks are still caught);
//   - it stops by itself after the pairs asked for (--frames) with exit 0, which under the asan
//     preset also means LeakSanitizer found no leak at exit.
// The figures (pairs, seconds, RSS at warm-up and at the end, the largest growth) are printed.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "mocapi/packet.h"
#include "support/files.hpp"
#include "support/mocapi_command.hpp"
#include "support/synth_take.hpp"
#include "support/temp_dir.hpp"
#include "take.hpp"

extern char **environ;

namespace {

namespace fs = std::filesystem;
const std::string kMocapi = mocapi::test::mocapiCommand();
constexpr int kTakeFrames = 60;
constexpr long kRssEndSlackKb = 1024;
#if defined(__SANITIZE_ADDRESS__)
constexpr long kRssPeakSlackKb = 16384; // ASan's fake stacks and allocator caches come and go
#else
constexpr long kRssPeakSlackKb = 4096;
#endif

#if defined(__SANITIZE_ADDRESS__)
constexpr const char *kEnvPrefix =
    "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=0\" ";
#else
constexpr const char *kEnvPrefix = "";
#endif

pid_t spawnShell(const std::string &cmd)
{
	const char *argv[] = {"/bin/sh", "-c", cmd.c_str(), nullptr};
	pid_t pid = -1;
	if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char **>(argv), environ) != 0)
		return -1;
	return pid;
}

int shell(const std::string &cmd)
{
	const pid_t pid = spawnShell(cmd);
	int st = 0;
	if (pid < 0 || waitpid(pid, &st, 0) != pid)
		return -1;
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Resident set of a process in KiB (statm's second field, in pages); -1 when it is gone.
long residentKb(pid_t pid)
{
	std::ifstream in("/proc/" + std::to_string(pid) + "/statm");
	long size = 0, resident = -1;
	if (!(in >> size >> resident))
		return -1;
	return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

// Receives pose datagrams on a loopback port and keeps their sequence numbers.
class Receiver {
public:
	bool open()
	{
		fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
		if (fd_ < 0)
			return false;
		// A deep queue, so a receiver descheduled on a loaded machine loses nothing (FORCE
		// passes net.core.rmem_max where the test may; else the plain request).
		const int want = 32 << 20;
		if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &want, sizeof(want)) != 0)
			(void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &want, sizeof(want));
		timeval tv{0, 20'000};
		(void)::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
		sockaddr_in a{};
		a.sin_family = AF_INET;
		a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
		socklen_t len = sizeof(a);
		if (::bind(fd_, reinterpret_cast<sockaddr *>(&a), sizeof(a)) != 0 ||
		    ::getsockname(fd_, reinterpret_cast<sockaddr *>(&a), &len) != 0)
			return false;
		port_ = ntohs(a.sin_port);
		thread_ = std::thread([this] { loop(); });
		return true;
	}
	void close()
	{
		stop_ = true;
		if (thread_.joinable())
			thread_.join();
		if (fd_ >= 0)
			::close(fd_);
		fd_ = -1;
	}
	~Receiver() { close(); }
	[[nodiscard]] int port() const { return port_; }
	std::atomic<uint64_t> count{0};
	std::vector<uint32_t> seqs;
	uint64_t rejected = 0;

private:
	void loop()
	{
		uint8_t buf[4096];
		int idleAfterStop = 0;
		while (idleAfterStop < 5) {
			const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
			if (n > 0) {
				mc_pose p;
				if (mc_parse(buf, size_t(n), &p) == MC_OK)
					seqs.push_back(p.seq);
				else
					++rejected;
				count.store(seqs.size(), std::memory_order_relaxed);
			} else if (stop_) {
				++idleAfterStop;
			}
		}
	}
	int fd_ = -1;
	int port_ = 0;
	std::thread thread_;
	std::atomic<bool> stop_{false};
};

uint64_t soakPairs()
{
	const char *e = std::getenv("MOCAPI_SOAK_PAIRS");
	const uint64_t n = e ? std::strtoull(e, nullptr, 10) : 0;
	return n > 0 ? n : 3000;
}

} // namespace

TEST(LiveSoak, LoopedTakeGapFreePacketsFlatMemoryNoLeak)
{
#ifdef MOCAPI_RUN_PREFIX
	GTEST_SKIP() << "under qemu-user the resident memory measured would be the emulator's "
			"(its translation cache grows with the code run), not mocapi's; the host's "
			"plain and ASan builds run this soak";
#endif
	const std::string dir = mocapi::test::tempPath("live_soak").string();
	fs::remove_all(dir);
	fs::create_directories(dir);
	std::string err;
	ASSERT_TRUE(mocapi::test::writeCalibratedTake(
	    mocapi::test::smallReachTake(dir + "/take", kTakeFrames), &err))
	    << err;
	std::ofstream(dir + "/bg.conf")
	    << "[run]\nbackground = bg\n[replay]\ntake = take\npace = max\n";
	ASSERT_EQ(shell(kMocapi + " background --config '" + dir + "/bg.conf' >'" + dir +
			"/bg.out' 2>&1"),
		  0)
	    << mocapi::test::readFile(dir + "/bg.out");

	Receiver rx;
	ASSERT_TRUE(rx.open());
	std::ofstream(dir + "/soak.conf")
	    << "[run]\nbackground = bg\nstart = tracking\n[replay]\ntake = take\npace = max\n"
	       "loop = on\n[output]\nudp = 127.0.0.1:"
	    << rx.port() << "\nserial = off\n";
	const uint64_t pairs = soakPairs();
	const auto t0 = std::chrono::steady_clock::now();
	const pid_t pid = spawnShell(std::string(kEnvPrefix) + "exec " + kMocapi +
				     " run --config '" + dir + "/soak.conf' --frames " +
				     std::to_string(pairs) + " 2>'" + dir + "/soak.out'");
	ASSERT_GT(pid, 0);

	// RSS against packets received, every 20 ms, until the daemon exits.
	struct Sample {
		uint64_t packets;
		long rssKb;
	};
	std::vector<Sample> samples;
	int st = 0;
	bool exited = false;
	const auto deadline = t0 + std::chrono::seconds(60 + pairs / 100);
	while (!exited && std::chrono::steady_clock::now() < deadline) {
		const long kb = residentKb(pid);
		if (kb > 0)
			samples.push_back({rx.count.load(std::memory_order_relaxed), kb});
		exited = waitpid(pid, &st, WNOHANG) == pid;
		if (!exited)
			std::this_thread::sleep_for(std::chrono::milliseconds(20));
	}
	if (!exited) {
		kill(pid, SIGKILL);
		waitpid(pid, &st, 0);
	}
	const double seconds =
	    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	rx.close();
	const std::string log = mocapi::test::readFile(dir + "/soak.out");
	ASSERT_TRUE(exited) << "the daemon did not stop after " << pairs << " pairs\n" << log;
	ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0)
	    << "exit status " << st << " (a sanitizer or leak report fails it)\n"
	    << log;

	// Every pair one packet, in order, no gap.
	EXPECT_NE(log.find("total: " + std::to_string(pairs) + " pairs, " + std::to_string(pairs) +
			   " processed, " + std::to_string(pairs) + " packets"),
		  std::string::npos)
	    << log;
	EXPECT_NE(log.find(std::to_string(pairs) + " packets sent, dropped 0"), std::string::npos)
	    << log;
	EXPECT_EQ(rx.rejected, 0u);
	ASSERT_EQ(rx.seqs.size(), pairs) << log;
	for (size_t k = 0; k < rx.seqs.size(); ++k)
		ASSERT_EQ(rx.seqs[k], uint32_t(k)) << "packet " << k;

	// Memory flat after the warm-up.
	const uint64_t warm = std::max<uint64_t>(500, pairs / 10);
	long warmKb = -1, maxKb = 0, lastKb = 0, peakGrowth = 0;
	size_t after = 0;
	for (const Sample &s : samples) {
		if (s.packets < warm)
			continue;
		if (warmKb < 0)
			warmKb = s.rssKb;
		maxKb = std::max(maxKb, s.rssKb);
		lastKb = s.rssKb;
		peakGrowth = std::max(peakGrowth, s.rssKb - warmKb);
		++after;
	}
	std::printf("soak: %llu pairs in %.1f s (%.0f pairs/s), %zu RSS samples after warm-up; "
		    "RSS %ld KiB at %llu pairs, %ld KiB at the end, max %ld KiB (growth %ld KiB)\n",
		    static_cast<unsigned long long>(pairs), seconds, double(pairs) / seconds, after,
		    warmKb, static_cast<unsigned long long>(warm), lastKb, maxKb, peakGrowth);
	ASSERT_GE(after, 3u) << "too few samples after the warm-up to judge";
	EXPECT_LE(lastKb - warmKb, kRssEndSlackKb) << "resident memory grew after the warm-up";
	EXPECT_LE(peakGrowth, kRssPeakSlackKb) << "resident memory peaked after the warm-up";
	fs::remove_all(dir);
}
