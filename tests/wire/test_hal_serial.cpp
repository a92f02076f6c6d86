// hal::SerialSender through real pseudo-terminal pairs (openpty): raw 8N1 at 921600 baud,
// a receiver slower than the sender (the sender never blocks, EAGAIN and drops are
// counted, every packet it reports sent arrives intact and in order), baud rates, and a
// device that vanishes and comes back under the same (symlinked, stable) path.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "golden.hpp"
#include "hal/clock.hpp"
#include "hal/serial.hpp"
#include "mocapi/packet.h"
#include "wire/pose_packet.hpp"
#include "support/pty.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace mocapi;
namespace fs = std::filesystem;

using test::Pty;

std::vector<uint8_t> framedPacket(uint32_t seq)
{
	uint8_t raw[wire::kPosePacketBytes];
	wire::encodePosePacket(test::goldenPoseFrame(), seq, test::kGoldenFlags, raw);
	std::vector<uint8_t> f(wire::kFramedPoseBytes);
	f.resize(wire::cobsFrame(raw, sizeof(raw), f.data(), f.size()));
	return f;
}

// Reads the master side in small, slow steps and decodes what arrives.
class SlowReader {
public:
	SlowReader(int fd, size_t chunk, int pauseUs) : fd_(fd), chunk_(chunk), pauseUs_(pauseUs)
	{
		mc_deframer_init(&d_);
		thread_ = std::thread([this] { run(); });
	}
	~SlowReader() { stop(); }
	void stop()
	{
		stop_ = true;
		if (thread_.joinable())
			thread_.join();
	}
	std::vector<uint32_t> seqs()
	{
		std::lock_guard<std::mutex> l(m_);
		return seqs_;
	}
	int rejected()
	{
		std::lock_guard<std::mutex> l(m_);
		return rejected_;
	}

private:
	void run()
	{
		uint8_t buf[4096];
		int idleMs = 0;
		while (!(stop_ && idleMs > 200)) {
			const long n = ::read(fd_, buf, chunk_);
			if (n <= 0) {
				std::this_thread::sleep_for(std::chrono::milliseconds(1));
				++idleMs;
				continue;
			}
			idleMs = 0;
			std::lock_guard<std::mutex> l(m_);
			for (long i = 0; i < n; ++i) {
				const int r = mc_deframer_push(&d_, buf[i]);
				mc_pose p;
				if (r == MC_FRAME && mc_parse(d_.buf, d_.len, &p) == MC_OK)
					seqs_.push_back(p.seq);
				else if (r != MC_NEED_MORE)
					++rejected_;
			}
			if (pauseUs_)
				std::this_thread::sleep_for(std::chrono::microseconds(pauseUs_));
		}
	}
	int fd_;
	size_t chunk_;
	int pauseUs_;
	mc_deframer d_;
	std::atomic<bool> stop_{false};
	std::mutex m_;
	std::vector<uint32_t> seqs_;
	int rejected_ = 0;
	std::thread thread_;
};

// Under qemu-user (cross builds' tests) the emulator translates only the classic termios
// speeds and has no TCGETS2/TCSETS2: rates above 460800 read back as 0 there. On a kernel
// the rate reads back exactly.
#ifdef MOCAPI_UNDER_EMULATOR
constexpr bool kEmulated = true;
#else
constexpr bool kEmulated = false;
#endif

void expectBaud(uint32_t got, uint32_t want)
{
	if (kEmulated && got == 0)
		return;
	EXPECT_EQ(got, want);
}

void nonBlocking(int fd)
{
	termios t{};
	ASSERT_EQ(tcgetattr(fd, &t), 0);
	cfmakeraw(&t);
	ASSERT_EQ(tcsetattr(fd, TCSANOW, &t), 0);
	ASSERT_EQ(fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK), 0);
}

TEST(HalSerial, ParsesDeviceAndBaud)
{
	std::string path;
	uint32_t baud = 0;
	EXPECT_TRUE(hal::parseSerialSpec("/dev/ttyACM0", 921600, &path, &baud));
	EXPECT_EQ(path, "/dev/ttyACM0");
	EXPECT_EQ(baud, 921600u);
	EXPECT_TRUE(hal::parseSerialSpec("/dev/serial/by-id/usb-x@115200", 921600, &path, &baud));
	EXPECT_EQ(path, "/dev/serial/by-id/usb-x");
	EXPECT_EQ(baud, 115200u);
	EXPECT_FALSE(hal::parseSerialSpec("/dev/ttyUSB0@fast", 921600, &path, &baud));
	EXPECT_FALSE(hal::parseSerialSpec("/dev/ttyUSB0@0", 921600, &path, &baud));
	EXPECT_FALSE(hal::parseSerialSpec("@9600", 921600, &path, &baud));
}

TEST(HalSerial, OpensRaw8N1AtStandardAndOtherRates)
{
	Pty pty;
	ASSERT_TRUE(pty.open());
	hal::SerialPort port;
	std::string err;
	ASSERT_TRUE(port.open(pty.name, 921600, &err)) << err;
	expectBaud(port.baud(), 921600u);
	termios t{};
	ASSERT_EQ(tcgetattr(port.fd(), &t), 0);
	EXPECT_EQ(t.c_cflag & CSIZE, tcflag_t(CS8));
	EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
	EXPECT_EQ(t.c_lflag & (ICANON | ECHO), 0u);
	EXPECT_EQ(t.c_oflag & OPOST, 0u);
	for (uint32_t b : {115200u, 1000000u, 2000000u, 250000u}) {
		const bool opened = port.open(pty.name, b, &err);
		if (kEmulated && !opened && err.find(std::strerror(ENOSYS)) != std::string::npos)
			continue; // qemu-user lacks TCSETS2: the open fails cleanly, as documented
		ASSERT_TRUE(opened) << b << ": " << err;
		expectBaud(port.baud(), b);
	}
	EXPECT_FALSE(port.open("/nonexistent/tty", 921600, &err));
	EXPECT_NE(err.find("/nonexistent/tty"), std::string::npos);
	EXPECT_FALSE(port.open("/dev/null", 921600, &err)); // not a tty
}

TEST(HalSerial, SlowReceiverNeverBlocksTheSender)
{
	Pty pty;
	ASSERT_TRUE(pty.open());
	nonBlocking(pty.master);
	hal::SerialSender s;
	std::string err;
	ASSERT_TRUE(s.open(pty.name, 921600, &err)) << err;
	expectBaud(s.baud(), 921600u);
	SlowReader reader(pty.master, 97, 1500);

	const uint32_t kPackets = 3000;
	uint64_t worstNs = 0;
	uint32_t slowSends = 0; // over 5 ms: a preempted thread, not a blocked write
	const uint64_t t0 = hal::monotonicNs();
	for (uint32_t i = 0; i < kPackets; ++i) {
		const std::vector<uint8_t> f = framedPacket(i);
		const uint64_t a = hal::monotonicNs();
		s.send(f.data(), f.size(), a);
		const uint64_t dt = hal::monotonicNs() - a;
		worstNs = std::max(worstNs, dt);
		slowSends += dt > 5'000'000u;
		if (i % 64 == 0)
			std::this_thread::sleep_for(std::chrono::microseconds(200));
	}
	const uint64_t loopNs = hal::monotonicNs() - t0;
	ASSERT_TRUE(s.flush(5'000'000'000ull));
	reader.stop();

	const hal::SerialStats &st = s.stats();
	const std::vector<uint32_t> seqs = reader.seqs();
	// The reader drains about 65 kB/s: a blocking sender would need about 5 s for the
	// 336 kB offered; this one returns at once (EAGAIN) and drops the superseded packets.
	EXPECT_TRUE(fcntl(s.fd(), F_GETFL) & O_NONBLOCK);
	EXPECT_LT(worstNs, 100'000'000u) << "a send() took " << worstNs << " ns";
	EXPECT_LE(slowSends, kPackets / 100);
	EXPECT_LT(loopNs, 1'500'000'000u);
	EXPECT_GT(st.wouldBlock, 0u);
	EXPECT_GT(st.dropSuperseded, 0u);
	EXPECT_EQ(st.packetsSent + st.dropSuperseded, kPackets);
	EXPECT_EQ(st.dropNotOpen + st.dropLost + st.deviceLost, 0u);
	// Everything the sender wrote arrived whole and in order; the newest packet is last.
	EXPECT_EQ(reader.rejected(), 0);
	EXPECT_EQ(seqs.size(), st.packetsSent);
	for (size_t i = 1; i < seqs.size(); ++i)
		ASSERT_LT(seqs[i - 1], seqs[i]);
	ASSERT_FALSE(seqs.empty());
	EXPECT_EQ(seqs.back(), kPackets - 1);
	std::printf("sent %llu of %u, superseded %llu, EAGAIN %llu, worst send %llu us\n",
		    (unsigned long long)st.packetsSent, kPackets,
		    (unsigned long long)st.dropSuperseded, (unsigned long long)st.wouldBlock,
		    (unsigned long long)(worstNs / 1000));
}

TEST(HalSerial, VanishedDeviceIsReopenedByItsPath)
{
	const fs::path link = mocapi::test::tempPath("serial");
	fs::remove(link);
	Pty a;
	ASSERT_TRUE(a.open());
	nonBlocking(a.master);
	fs::create_symlink(a.name, link);
	hal::SerialSender s;
	std::string err;
	ASSERT_TRUE(s.open(link.string(), 921600, &err)) << err;
	uint32_t seq = 0;
	{
		SlowReader ra(a.master, 4096, 0);
		for (; seq < 5; ++seq) {
			const std::vector<uint8_t> f = framedPacket(seq);
			s.send(f.data(), f.size(), hal::monotonicNs());
		}
		ASSERT_TRUE(s.flush(1'000'000'000ull));
		std::this_thread::sleep_for(std::chrono::milliseconds(50));
		ra.stop();
		EXPECT_EQ(ra.seqs().size(), 5u);
	}
	a.close(); // the device vanishes
	Pty b;
	ASSERT_TRUE(b.open());
	nonBlocking(b.master);
	fs::remove(link);
	fs::create_symlink(b.name, link);
	SlowReader rb(b.master, 4096, 0);
	const uint64_t t0 = hal::monotonicNs();
	while (hal::monotonicNs() - t0 < 3'000'000'000ull && rb.seqs().size() < 3) {
		const std::vector<uint8_t> f = framedPacket(seq++);
		s.send(f.data(), f.size(), hal::monotonicNs());
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	}
	rb.stop();
	fs::remove(link);
	const hal::SerialStats &st = s.stats();
	EXPECT_EQ(st.deviceLost, 1u);
	EXPECT_EQ(st.reopens, 1u);
	EXPECT_GT(st.dropNotOpen + st.dropLost, 0u);
	const std::vector<uint32_t> got = rb.seqs();
	ASSERT_GE(got.size(), 3u);
	EXPECT_GT(got.front(), 5u);
	EXPECT_EQ(rb.rejected(), 0);
}

} // namespace
