// hal::UdpSender / UdpReceiver on loopback: one datagram per packet, IPv4 and IPv6 (::1
// where the machine has IPv6), a dual-stack receiver, a bound source address, and the
// address syntax.
#include <gtest/gtest.h>

#include <vector>

#include "golden.hpp"
#include "hal/udp.hpp"
#include "mocapi/packet.h"
#include "wire/pose_packet.hpp"

namespace {

using namespace mocapi;

std::vector<uint8_t> rawPacket(uint32_t seq)
{
	uint8_t raw[wire::kPosePacketBytes];
	const size_t n = wire::encodePosePacket(test::goldenPoseFrame(), seq, test::kGoldenFlags, raw);
	return std::vector<uint8_t>(raw, raw + n);
}

void roundTrip(const std::string &listen, const std::string &host, const std::string &bind = "")
{
	hal::UdpReceiver r;
	std::string err;
	ASSERT_TRUE(r.open(listen, &err)) << err;
	ASSERT_NE(r.port(), 0);
	hal::UdpSender s;
	hal::UdpSenderOptions opt;
	opt.bindAddress = bind;
	ASSERT_TRUE(s.open(host + ":" + std::to_string(r.port()), opt, &err)) << err;
	uint8_t buf[2048];
	// One at a time, then bursts of 32: one datagram is one packet, bytes unchanged.
	uint32_t seq = 0;
	for (int burst : {1, 1, 1, 32, 32, 32}) {
		std::vector<std::vector<uint8_t>> sent;
		for (int k = 0; k < burst; ++k) {
			sent.push_back(rawPacket(seq++));
			ASSERT_TRUE(s.send(sent.back().data(), sent.back().size()));
		}
		for (const std::vector<uint8_t> &p : sent) {
			const long n = r.receive(buf, sizeof(buf), 2000);
			ASSERT_EQ(n, long(p.size()));
			EXPECT_EQ(std::vector<uint8_t>(buf, buf + n), p);
			mc_pose pose;
			ASSERT_EQ(mc_parse(buf, size_t(n), &pose), MC_OK);
		}
	}
	EXPECT_EQ(r.receive(buf, sizeof(buf), 50), 0); // nothing more
	EXPECT_EQ(s.stats().sent, seq);
	EXPECT_EQ(s.stats().dropBusy + s.stats().dropError + s.stats().dropRefused, 0u);
}

bool haveIpv6Loopback()
{
	hal::UdpReceiver r;
	std::string err;
	return r.open("[::1]:0", &err);
}

TEST(HalUdp, Ipv4Loopback)
{
	roundTrip("127.0.0.1:0", "127.0.0.1");
}

TEST(HalUdp, Ipv4LoopbackFromABoundSourceAddress)
{
	roundTrip("127.0.0.1:0", "127.0.0.1", "127.0.0.1");
}

TEST(HalUdp, Ipv6Loopback)
{
	if (!haveIpv6Loopback())
		GTEST_SKIP() << "no IPv6 loopback on this machine";
	roundTrip("[::1]:0", "[::1]");
	roundTrip("[::1]:0", "[::1]", "::1");
}

TEST(HalUdp, AnyAddressReceiverTakesIpv4AndIpv6)
{
	hal::UdpReceiver probe;
	std::string err;
	ASSERT_TRUE(probe.open("0", &err)) << err;
	const uint16_t port = probe.port();
	probe.close();
	roundTrip(std::to_string(port), "127.0.0.1");
	if (haveIpv6Loopback())
		roundTrip(std::to_string(port), "[::1]");
}

TEST(HalUdp, AddressSyntax)
{
	std::string h;
	uint16_t p = 0;
	EXPECT_TRUE(hal::parseHostPort("127.0.0.1:5005", &h, &p));
	EXPECT_EQ(h, "127.0.0.1");
	EXPECT_EQ(p, 5005);
	EXPECT_TRUE(hal::parseHostPort("[ff02::1%lo]:6000", &h, &p));
	EXPECT_EQ(h, "ff02::1%lo");
	EXPECT_EQ(p, 6000);
	EXPECT_TRUE(hal::parseHostPort("7000", &h, &p));
	EXPECT_TRUE(h.empty());
	EXPECT_FALSE(hal::parseHostPort("::1:5005", &h, &p));
	EXPECT_FALSE(hal::parseHostPort("host:0", &h, &p));
	EXPECT_TRUE(hal::parseHostPort("host:0", &h, &p, true));
	EXPECT_FALSE(hal::parseHostPort("host:70000", &h, &p));
	EXPECT_FALSE(hal::parseHostPort("host:", &h, &p));
	hal::UdpSender s;
	std::string err;
	EXPECT_FALSE(s.open("5005", {}, &err)); // a destination needs a host
	EXPECT_FALSE(s.open("no.such.host.invalid:5005", {}, &err));
}

} // namespace
