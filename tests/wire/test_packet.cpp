// The encoder against PROTOCOL.md's worked example, the CRC check value, COBS framing
// (known vectors and round trips through the streaming de-framer), the state mapping and
// the agreement of a packet with the poses CSV row of the same frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "golden.hpp"
#include "mocapi/packet.h"
#include "take/poses_csv.hpp"
#include "wire/pose_packet.hpp"

namespace {

using namespace mocapi;

const std::string kDoc = std::string(MOCAPI_SOURCE_DIR) + "/firmware/PROTOCOL.md";

std::vector<uint8_t> goldenPacket()
{
	uint8_t buf[wire::kPosePacketBytes];
	const size_t n = wire::encodePosePacket(test::goldenPoseFrame(), test::kGoldenSeq,
						test::kGoldenFlags, buf);
	return std::vector<uint8_t>(buf, buf + n);
}

std::string hex(const std::vector<uint8_t> &v)
{
	std::string s;
	char b[4];
	for (size_t i = 0; i < v.size(); ++i) {
		std::snprintf(b, sizeof(b), "%02x", v[i]);
		s += b;
		s += (i % 16 == 15) ? '\n' : ' ';
	}
	return s;
}

std::vector<uint8_t> frame(const std::vector<uint8_t> &in)
{
	std::vector<uint8_t> out(wire::framedCapacity(in.size()));
	const size_t n = wire::cobsFrame(in.data(), in.size(), out.data(), out.size());
	out.resize(n);
	return out;
}

// Pushes `bytes` through a de-framer; returns every MC_FRAME's bytes and counts errors.
std::vector<std::vector<uint8_t>> deframe(const std::vector<uint8_t> &bytes, int *errors = nullptr)
{
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<std::vector<uint8_t>> frames;
	for (uint8_t b : bytes) {
		const int r = mc_deframer_push(&d, b);
		if (r == MC_FRAME)
			frames.emplace_back(d.buf, d.buf + d.len);
		else if (r < 0 && errors)
			++*errors;
	}
	return frames;
}

TEST(WirePacket, CrcCheckValue)
{
	const char *s = "123456789";
	EXPECT_EQ(mc_crc16(reinterpret_cast<const uint8_t *>(s), 9), 0x29B1);
	EXPECT_EQ(mc_crc16(nullptr, 0), 0xFFFF);
}

TEST(WirePacket, GoldenBytesMatchProtocolDoc)
{
	const std::vector<uint8_t> pkt = goldenPacket();
	ASSERT_EQ(pkt.size(), 110u);
	const std::vector<uint8_t> doc = test::protocolDocHex(kDoc, "raw");
	EXPECT_EQ(hex(pkt), hex(doc)) << "encoder output:\n" << hex(pkt);
	const std::vector<uint8_t> framedDoc = test::protocolDocHex(kDoc, "framed");
	EXPECT_EQ(hex(frame(pkt)), hex(framedDoc)) << "framed:\n" << hex(frame(pkt));
}

TEST(WirePacket, GoldenDecodesToTheDocumentedFields)
{
	const std::vector<uint8_t> pkt = goldenPacket();
	mc_pose p;
	ASSERT_EQ(mc_parse(pkt.data(), pkt.size(), &p), MC_OK);
	EXPECT_EQ(p.version, 1);
	EXPECT_EQ(p.type, 1);
	EXPECT_EQ(p.seq, 7u);
	EXPECT_EQ(p.t_us, 1234567u);
	EXPECT_EQ(p.flags, 7);
	ASSERT_EQ(p.joint_count, 4);
	ASSERT_EQ(p.marker_count, 6);
	const int jointStates[4] = {1, 3, 1, 0};
	const int16_t jw[4] = {15137, 16384, 11585, 16384};
	const int16_t jz[4] = {6270, -1507, 0, 0};
	for (int k = 0; k < 4; ++k) {
		EXPECT_EQ(p.joints[k].id, k);
		EXPECT_EQ(p.joints[k].state, jointStates[k]) << k;
		EXPECT_EQ(p.joints[k].w, jw[k]) << k;
		EXPECT_EQ(p.joints[k].z, jz[k]) << k;
	}
	EXPECT_EQ(p.joints[1].x, -46);  // -3000000 / 65536 = -45.78
	EXPECT_EQ(p.joints[1].y, 188);  // 12345678 / 65536 = 188.38
	EXPECT_EQ(p.joints[2].x, 11585);
	const int markerStates[6] = {1, 2, 3, 1, 1, 0};
	const int16_t mx[6] = {-150, -381, -400, 150, 391, 0};
	const int16_t my[6] = {1301, 1050, 800, 1300, 1050, 0};
	const int16_t mz[6] = {2000, 2010, 1900, 2000, 2000, 0};
	for (int m = 0; m < 6; ++m) {
		EXPECT_EQ(p.markers[m].id, m);
		EXPECT_EQ(p.markers[m].state, markerStates[m]) << m;
		EXPECT_EQ(p.markers[m].x, mx[m]) << m;
		EXPECT_EQ(p.markers[m].y, my[m]) << m;
		EXPECT_EQ(p.markers[m].z, mz[m]) << m;
	}
}

// ok in the CSV <=> state 1 or 2, value by value against the CSV row of the same frame.
TEST(WirePacket, AgreesWithThePosesCsvRow)
{
	std::mt19937 rng(11);
	for (int trial = 0; trial < 2000; ++trial) {
		dsp::PoseFrame f = test::goldenPoseFrame();
		for (dsp::MarkerEstimate &m : f.markers) {
			std::uniform_int_distribution<int32_t> pos(INT32_MIN, INT32_MAX);
			m.posMmQ16 = {pos(rng), pos(rng), pos(rng)};
			m.status = dsp::TrackStatus(rng() % 4);
			m.depthFromTrack = rng() % 3 == 0;
		}
		for (dsp::JointEstimate &j : f.joints) {
			std::uniform_int_distribution<int32_t> q(-(1 << 30), 1 << 30);
			j.q = {q(rng), q(rng), q(rng), q(rng)};
			j.status = dsp::TrackStatus(rng() % 4);
		}
		std::string row;
		fw::appendPosesCsvRow(&row, f);
		std::vector<double> csv;
		std::istringstream in(row);
		std::string cell;
		while (std::getline(in, cell, ','))
			csv.push_back(std::strtod(cell.c_str(), nullptr));
		ASSERT_EQ(csv.size(), 2u + 6 * 5 + 4 * 5); // markers x,y,z,ok,err; joints w,x,y,z,ok
		uint8_t buf[wire::kPosePacketBytes];
		wire::encodePosePacket(f, uint32_t(trial), 0, buf);
		mc_pose p;
		ASSERT_EQ(mc_parse(buf, sizeof(buf), &p), MC_OK);
		EXPECT_EQ(p.t_us, uint64_t(csv[1]));
		for (int m = 0; m < 6; ++m) {
			const double *c = &csv[2 + 5 * m];
			const int16_t v[3] = {p.markers[m].x, p.markers[m].y, p.markers[m].z};
			for (int a = 0; a < 3; ++a) {
				const double expect = std::max(-32768.0, std::min(32767.0, c[a]));
				EXPECT_LE(std::fabs(v[a] - expect), 0.5 + 0.005 + 1e-9) << m << " " << a;
			}
			const bool ok = p.markers[m].state == 1 || p.markers[m].state == 2;
			EXPECT_EQ(ok, c[3] == 1.0);
			EXPECT_EQ(p.markers[m].state == 0, f.markers[m].status == dsp::TrackStatus::kMissing);
		}
		for (int k = 0; k < 4; ++k) {
			const double *c = &csv[2 + 30 + 5 * k];
			const int16_t v[4] = {p.joints[k].w, p.joints[k].x, p.joints[k].y, p.joints[k].z};
			for (int a = 0; a < 4; ++a)
				EXPECT_LE(std::fabs(v[a] / 16384.0 - c[a]), 0.5 / 16384 + 0.5e-6 + 1e-12);
			const bool ok = p.joints[k].state == 1 || p.joints[k].state == 2;
			EXPECT_EQ(ok, c[4] == 1.0);
		}
	}
}

TEST(WirePacket, RoundingAndSaturation)
{
	EXPECT_EQ(wire::mmFromQ16(32768), 1);    // 0.5 -> 1
	EXPECT_EQ(wire::mmFromQ16(-32768), -1);  // -0.5 -> -1
	EXPECT_EQ(wire::mmFromQ16(32767), 0);
	EXPECT_EQ(wire::mmFromQ16(INT32_MAX), 32767); // 32768 mm saturates
	EXPECT_EQ(wire::mmFromQ16(-32767 * 65536 - 32768), -32768); // -32767.5 -> -32768
	EXPECT_EQ(wire::mmFromQ16(INT32_MIN), -32768);
	EXPECT_EQ(wire::q14FromQ30(1 << 30), 16384);
	EXPECT_EQ(wire::q14FromQ30(-(1 << 30)), -16384);
	EXPECT_EQ(wire::q14FromQ30(32768), 1);
	EXPECT_EQ(wire::q14FromQ30(32767), 0);
	EXPECT_EQ(wire::q14FromQ30(INT32_MAX), 32767);
}

TEST(WirePacket, SequenceIncrementsPerPacket)
{
	wire::PoseEncoder enc;
	uint8_t buf[wire::kPosePacketBytes];
	const dsp::PoseFrame f = test::goldenPoseFrame();
	for (uint32_t i = 0; i < 5; ++i) {
		enc.encode(f, 0, buf);
		mc_pose p;
		ASSERT_EQ(mc_parse(buf, sizeof(buf), &p), MC_OK);
		EXPECT_EQ(p.seq, i);
	}
}

TEST(WireCobs, KnownVectors)
{
	auto f = [](std::vector<uint8_t> in) { return hex(frame(in)); };
	EXPECT_EQ(f({}), hex({0x01, 0x00}));
	EXPECT_EQ(f({0x00}), hex({0x01, 0x01, 0x00}));
	EXPECT_EQ(f({0x00, 0x00}), hex({0x01, 0x01, 0x01, 0x00}));
	EXPECT_EQ(f({0x11, 0x22, 0x00, 0x33}), hex({0x03, 0x11, 0x22, 0x02, 0x33, 0x00}));
	EXPECT_EQ(f({0x11, 0x00, 0x00, 0x00}), hex({0x02, 0x11, 0x01, 0x01, 0x01, 0x00}));
	std::vector<uint8_t> run254(254), want254 = {0xFF};
	for (int i = 0; i < 254; ++i)
		run254[i] = uint8_t(i + 1), want254.push_back(uint8_t(i + 1));
	want254.push_back(0x00);
	EXPECT_EQ(f(run254), hex(want254));
	std::vector<uint8_t> run255 = run254, want255 = {0xFF};
	run255.push_back(0xFF);
	for (int i = 0; i < 254; ++i)
		want255.push_back(uint8_t(i + 1));
	for (uint8_t b : {0x02, 0xFF, 0x00})
		want255.push_back(b);
	EXPECT_EQ(f(run255), hex(want255));
	// A buffer below framedCapacity is refused without writing.
	uint8_t small[4] = {0xAA, 0xAA, 0xAA, 0xAA};
	const uint8_t in[3] = {1, 2, 3};
	EXPECT_EQ(wire::cobsFrame(in, 3, small, 4), 0u);
	EXPECT_EQ(small[0], 0xAA);
}

TEST(WireCobs, RoundTrips)
{
	std::mt19937 rng(7);
	std::vector<std::vector<uint8_t>> cases;
	for (size_t n : {1u, 2u, 253u, 254u, 255u, 256u}) {
		cases.emplace_back(n, uint8_t(0x5A));   // runs of non-zero bytes
		cases.emplace_back(n, uint8_t(0x00));   // packets of zeros
		std::vector<uint8_t> v(n);
		for (uint8_t &b : v)
			b = uint8_t(rng() % 3 == 0 ? 0 : rng());
		cases.push_back(v);
	}
	for (size_t n = 0; n <= MC_MAX_PACKET; ++n) {
		std::vector<uint8_t> v(n);
		for (size_t i = 0; i < n; ++i)
			v[i] = uint8_t(1 + (i * 37) % 255);
		if (n > 3)
			v[n / 2] = 0;
		cases.push_back(v);
	}
	cases.push_back(goldenPacket());
	std::vector<uint8_t> stream;
	std::vector<std::vector<uint8_t>> expect;
	for (const std::vector<uint8_t> &c : cases) {
		const std::vector<uint8_t> fr = frame(c);
		ASSERT_LE(fr.size(), wire::framedCapacity(c.size()));
		for (size_t i = 0; i + 1 < fr.size(); ++i)
			ASSERT_NE(fr[i], 0) << "zero inside a frame of " << c.size();
		ASSERT_EQ(fr.back(), 0);
		const std::vector<std::vector<uint8_t>> back = deframe(fr);
		if (c.empty()) {
			// An empty packet frames as 01 00 and de-frames as an empty frame.
			ASSERT_EQ(back.size(), 1u);
			EXPECT_TRUE(back[0].empty());
		} else {
			ASSERT_EQ(back.size(), 1u) << c.size();
			EXPECT_EQ(back[0], c) << c.size();
		}
		stream.insert(stream.end(), fr.begin(), fr.end());
		stream.push_back(0x00); // idle delimiters between frames are skipped
		expect.push_back(c);
	}
	int errors = 0;
	EXPECT_EQ(deframe(stream, &errors), expect);
	EXPECT_EQ(errors, 0);
}

TEST(WireCobs, OverlongFrameIsReportedAndTheNextOneDecodes)
{
	std::vector<uint8_t> big(MC_MAX_PACKET + 1, 0x42);
	std::vector<uint8_t> s = frame(big);
	const std::vector<uint8_t> good = frame(goldenPacket());
	s.insert(s.end(), good.begin(), good.end());
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<int> results;
	for (uint8_t b : s) {
		const int r = mc_deframer_push(&d, b);
		if (r != MC_NEED_MORE)
			results.push_back(r);
	}
	ASSERT_EQ(results.size(), 2u);
	EXPECT_EQ(results[0], MC_ERR_OVERFLOW);
	EXPECT_EQ(results[1], MC_FRAME);
	EXPECT_EQ(std::vector<uint8_t>(d.buf, d.buf + d.len), goldenPacket());
}

} // namespace
