// The C99 decoder (mocapi/packet.h) rejects every corrupted packet without reading out of
// bounds: each packet sits in a heap block of exactly its size, so an AddressSanitizer
// build (wire_decoder_asan) faults on any read past it. Single-bit flips, truncation at
// every length, bad counts, bad version/type/magic, bad ids and states, a missing
// delimiter, and random streams.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "golden.hpp"
#include "mocapi/packet.h"
#include "wire/pose_packet.hpp"

namespace {

using namespace mocapi;
using Bytes = std::vector<uint8_t>;

Bytes golden(uint32_t seq = test::kGoldenSeq)
{
	uint8_t buf[wire::kPosePacketBytes];
	const size_t n = wire::encodePosePacket(test::goldenPoseFrame(), seq, test::kGoldenFlags, buf);
	return Bytes(buf, buf + n);
}

// Parses a copy in a heap block of exactly n bytes.
int parseExact(const Bytes &b, mc_pose *out)
{
	std::unique_ptr<uint8_t[]> p(new uint8_t[b.size() ? b.size() : 1]);
	std::copy(b.begin(), b.end(), p.get());
	return mc_parse(p.get(), b.size(), out);
}

void recrc(Bytes *b)
{
	const uint16_t c = mc_crc16(b->data(), b->size() - 2);
	(*b)[b->size() - 2] = uint8_t(c);
	(*b)[b->size() - 1] = uint8_t(c >> 8);
}

Bytes frame(const Bytes &in)
{
	Bytes out(wire::framedCapacity(in.size()));
	out.resize(wire::cobsFrame(in.data(), in.size(), out.data(), out.size()));
	return out;
}

// Every packet of a byte stream that parses as a valid pose.
std::vector<mc_pose> decodeStream(const Bytes &s, int *rejected = nullptr)
{
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<mc_pose> ok;
	for (uint8_t b : s) {
		const int r = mc_deframer_push(&d, b);
		if (r == MC_FRAME) {
			mc_pose p;
			if (parseExact(Bytes(d.buf, d.buf + d.len), &p) == MC_OK)
				ok.push_back(p);
			else if (rejected)
				++*rejected;
		} else if (r < 0 && rejected) {
			++*rejected;
		}
	}
	return ok;
}

TEST(WireDecoder, GoldenParses)
{
	mc_pose p;
	EXPECT_EQ(parseExact(golden(), &p), MC_OK);
}

TEST(WireDecoder, EverySingleBitFlipIsRejected)
{
	const Bytes g = golden();
	for (size_t i = 0; i < g.size(); ++i) {
		for (int bit = 0; bit < 8; ++bit) {
			Bytes b = g;
			b[i] ^= uint8_t(1u << bit);
			mc_pose p;
			EXPECT_EQ(parseExact(b, &p), MC_ERR_CRC) << "byte " << i << " bit " << bit;
		}
	}
}

TEST(WireDecoder, EverySingleBitFlipOnTheSerialStreamIsRejected)
{
	// A flipped bit may split a frame (a new 0x00) or join it with the next (a lost
	// delimiter); only the clean sentinel packet that follows may come out.
	const Bytes fr = frame(golden(7));
	const Bytes next = frame(golden(8));
	for (size_t i = 0; i < fr.size(); ++i) {
		for (int bit = 0; bit < 8; ++bit) {
			Bytes s = fr;
			s[i] ^= uint8_t(1u << bit);
			s.insert(s.end(), next.begin(), next.end());
			s.insert(s.end(), next.begin(), next.end());
			const std::vector<mc_pose> ok = decodeStream(s);
			ASSERT_GE(ok.size(), 1u) << "byte " << i << " bit " << bit;
			ASSERT_LE(ok.size(), 2u);
			for (const mc_pose &p : ok)
				EXPECT_EQ(p.seq, 8u) << "corrupted packet accepted: byte " << i << " bit " << bit;
		}
	}
}

TEST(WireDecoder, TruncationAtEveryLengthIsRejected)
{
	const Bytes g = golden();
	for (size_t n = 0; n < g.size(); ++n) {
		mc_pose p;
		const int r = parseExact(Bytes(g.begin(), g.begin() + long(n)), &p);
		EXPECT_NE(r, MC_OK) << n;
		if (n < MC_MIN_PACKET) {
			EXPECT_EQ(r, MC_ERR_SHORT) << n;
		}
	}
	// Truncated and re-checksummed: the CRC is right, the length is not.
	for (size_t n = MC_MIN_PACKET; n < g.size(); ++n) {
		Bytes b(g.begin(), g.begin() + long(n));
		recrc(&b);
		mc_pose p;
		EXPECT_EQ(parseExact(b, &p), MC_ERR_LENGTH) << n;
	}
	// One byte too many.
	Bytes b = g;
	b.insert(b.end() - 2, 0x00);
	recrc(&b);
	mc_pose p;
	EXPECT_EQ(parseExact(b, &p), MC_ERR_LENGTH);
}

TEST(WireDecoder, BadCountsAreRejected)
{
	const Bytes g = golden();
	for (int field = 18; field <= 19; ++field) {
		for (int v = 0; v < 256; ++v) {
			if (v == g[size_t(field)])
				continue;
			Bytes b = g;
			b[size_t(field)] = uint8_t(v);
			recrc(&b);
			mc_pose p;
			EXPECT_EQ(parseExact(b, &p), MC_ERR_LENGTH) << field << " " << v;
		}
	}
	// Counts that agree with the length are fine: a packet with no entries.
	Bytes empty(g.begin(), g.begin() + MC_POSE_HEADER);
	empty[18] = empty[19] = 0;
	empty.resize(empty.size() + 2);
	recrc(&empty);
	mc_pose p;
	EXPECT_EQ(parseExact(empty, &p), MC_OK);
	EXPECT_EQ(p.joint_count, 0);
	EXPECT_EQ(p.marker_count, 0);
}

TEST(WireDecoder, BadVersionTypeMagicAndFieldsAreRejected)
{
	const Bytes g = golden();
	mc_pose p;
	for (int v : {0, 2, 3, 255}) {
		Bytes b = g;
		b[2] = uint8_t(v);
		recrc(&b);
		EXPECT_EQ(parseExact(b, &p), MC_ERR_VERSION) << v;
		EXPECT_EQ(p.version, v);
	}
	for (int t : {0, 2, 3, 200}) {
		Bytes b = g;
		b[3] = uint8_t(t);
		recrc(&b);
		EXPECT_EQ(parseExact(b, &p), MC_ERR_TYPE) << t;
		EXPECT_EQ(p.type, t);
	}
	// An unknown type of any length is skipped by its frame length, CRC checked.
	Bytes other = {MC_MAGIC0, MC_MAGIC1, 1, 9, 0xAA, 0, 0};
	recrc(&other);
	EXPECT_EQ(parseExact(other, &p), MC_ERR_TYPE);
	for (size_t i : {0u, 1u}) {
		Bytes b = g;
		b[i] ^= 0x20;
		recrc(&b);
		EXPECT_EQ(parseExact(b, &p), MC_ERR_MAGIC);
	}
	const size_t joint1 = MC_POSE_HEADER + MC_JOINT_BYTES;
	const size_t marker0 = MC_POSE_HEADER + 4 * MC_JOINT_BYTES;
	const std::pair<size_t, uint8_t> bad[] = {
	    {joint1, 4},          // joint id out of range
	    {joint1, 0},          // repeated joint id
	    {joint1 + 1, 4},      // state above 3
	    {marker0, 6},         // marker id out of range
	    {marker0, 5},         // repeated marker id
	    {marker0 + 1, 255},   // state
	};
	for (const auto &[at, v] : bad) {
		Bytes b = g;
		b[at] = v;
		recrc(&b);
		EXPECT_EQ(parseExact(b, &p), MC_ERR_FIELD) << at << " " << int(v);
	}
}

TEST(WireDecoder, MissingDelimiterLosesOnlyTheJoinedPackets)
{
	const Bytes a = frame(golden(1)), b = frame(golden(2)), c = frame(golden(3));
	// a without its 0x00 runs into b: one joined frame, rejected; c decodes.
	Bytes s(a.begin(), a.end() - 1);
	s.insert(s.end(), b.begin(), b.end());
	s.insert(s.end(), c.begin(), c.end());
	int rejected = 0;
	std::vector<mc_pose> ok = decodeStream(s, &rejected);
	ASSERT_EQ(ok.size(), 1u);
	EXPECT_EQ(ok[0].seq, 3u);
	EXPECT_EQ(rejected, 1);
	// A stream that ends without its delimiter delivers nothing.
	EXPECT_TRUE(decodeStream(Bytes(a.begin(), a.end() - 1)).empty());
	// Starting in the middle of a frame: that frame is rejected, the next decodes.
	rejected = 0;
	Bytes mid(a.begin() + 40, a.end());
	mid.insert(mid.end(), b.begin(), b.end());
	ok = decodeStream(mid, &rejected);
	ASSERT_EQ(ok.size(), 1u);
	EXPECT_EQ(ok[0].seq, 2u);
	EXPECT_EQ(rejected, 1);
}

TEST(WireDecoder, RandomStreamsNeverYieldAPacketOrFault)
{
	std::mt19937 rng(1234);
	const Bytes g = golden();
	for (int trial = 0; trial < 3000; ++trial) {
		Bytes s(rng() % 600);
		for (uint8_t &b : s)
			b = uint8_t(rng() % 4 == 0 ? 0 : rng());
		EXPECT_TRUE(decodeStream(s).empty());
		// Random raw packets with a right CRC: parsed (or not) without faults.
		Bytes r = g;
		for (int k = 0; k < 4; ++k)
			r[rng() % r.size()] = uint8_t(rng());
		r.resize(MC_MIN_PACKET + rng() % (r.size() - MC_MIN_PACKET + 1));
		recrc(&r);
		mc_pose p;
		(void)parseExact(r, &p);
	}
}

} // namespace
