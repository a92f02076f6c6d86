// The OSC encoder byte for byte against the examples of the OSC 1.0 specification, bundle
// framing and overflow; the VMC bundle's layout and its arm rotations (T-pose direction
// turned onto the captured bone direction, in Unity axes, for both [body] left sides).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "dsp/quat.hpp"
#include "golden.hpp"
#include "wire/osc.hpp"
#include "wire/vmc.hpp"

namespace {

using namespace mocapi;

std::vector<uint8_t> bytes(const wire::OscWriter &w)
{
	return std::vector<uint8_t>(w.data(), w.data() + w.size());
}

TEST(Osc, SpecExampleFrequency)
{
	// "/oscillator/4/frequency" ,f 440.0 (opensoundcontrol.org, OSC 1.0 examples).
	uint8_t buf[64];
	wire::OscWriter w(buf, sizeof(buf));
	w.beginMessage("/oscillator/4/frequency", "f");
	w.addFloat(440.0f);
	w.endMessage();
	const std::vector<uint8_t> want = {'/', 'o', 's', 'c', 'i', 'l', 'l', 'a', 't', 'o', 'r', '/',
					   '4', '/', 'f', 'r', 'e', 'q', 'u', 'e', 'n', 'c', 'y', 0,
					   ',', 'f', 0, 0, 0x43, 0xdc, 0x00, 0x00};
	EXPECT_EQ(bytes(w), want);
	EXPECT_FALSE(w.overflow());
}

TEST(Osc, SpecExampleMixedArguments)
{
	// "/foo" ,iisff 1000 -1 "hello" 1.234 5.678
	uint8_t buf[64];
	wire::OscWriter w(buf, sizeof(buf));
	w.beginMessage("/foo", "iisff");
	w.addInt(1000);
	w.addInt(-1);
	w.addString("hello");
	w.addFloat(1.234f);
	w.addFloat(5.678f);
	w.endMessage();
	const std::vector<uint8_t> want = {0x2f, 0x66, 0x6f, 0x6f, 0x00, 0x00, 0x00, 0x00, 0x2c, 0x69,
					   0x69, 0x73, 0x66, 0x66, 0x00, 0x00, 0x00, 0x00, 0x03, 0xe8,
					   0xff, 0xff, 0xff, 0xff, 0x68, 0x65, 0x6c, 0x6c, 0x6f, 0x00,
					   0x00, 0x00, 0x3f, 0x9d, 0xf3, 0xb6, 0x40, 0xb5, 0xb2, 0x2d};
	EXPECT_EQ(bytes(w), want);
}

TEST(Osc, BundleElementsCarryTheirSize)
{
	uint8_t buf[64];
	wire::OscWriter w(buf, sizeof(buf));
	w.beginBundle();
	w.beginMessage("/a", "i");
	w.addInt(7);
	w.endMessage();
	const std::vector<uint8_t> want = {'#', 'b', 'u', 'n', 'd', 'l', 'e', 0, 0, 0, 0, 0, 0, 0, 0, 1,
					   0, 0, 0, 12, '/', 'a', 0, 0, ',', 'i', 0, 0, 0, 0, 0, 7};
	EXPECT_EQ(bytes(w), want);
}

TEST(Osc, OverflowWritesNothingPastTheBuffer)
{
	uint8_t buf[24];
	std::memset(buf, 0xAA, sizeof(buf));
	wire::OscWriter w(buf, 20);
	w.beginMessage("/oscillator/4/frequency", "f"); // 24-byte address alone
	w.addFloat(1.0f);
	w.endMessage();
	EXPECT_TRUE(w.overflow());
	EXPECT_LE(w.size(), 20u);
	for (int i = 20; i < 24; ++i)
		EXPECT_EQ(buf[i], 0xAA);
}

// Reads the messages of a bundle: (address, type tags, first string argument).
struct Msg {
	std::string addr, types, name;
	std::vector<float> f;
};
std::vector<Msg> parseBundle(const uint8_t *p, size_t n)
{
	auto u32 = [&](size_t o) { return uint32_t(p[o]) << 24 | uint32_t(p[o + 1]) << 16 | uint32_t(p[o + 2]) << 8 | p[o + 3]; };
	auto str = [&](size_t *o) {
		std::string s(reinterpret_cast<const char *>(p + *o));
		*o += (s.size() / 4 + 1) * 4;
		return s;
	};
	std::vector<Msg> out;
	EXPECT_EQ(std::memcmp(p, "#bundle", 8), 0);
	size_t o = 16;
	while (o < n) {
		const size_t len = u32(o), end = o + 4 + len;
		o += 4;
		Msg m;
		m.addr = str(&o);
		m.types = str(&o);
		for (char t : m.types.substr(1)) {
			if (t == 's') {
				m.name = str(&o);
			} else {
				const uint32_t v = u32(o);
				float f;
				std::memcpy(&f, &v, 4);
				m.f.push_back(f);
				o += 4;
			}
		}
		EXPECT_EQ(o, end);
		out.push_back(m);
	}
	EXPECT_EQ(o, n);
	return out;
}

void rotate(const double q[4] /* x y z w */, const double v[3], double out[3])
{
	const double x = q[0], y = q[1], z = q[2], w = q[3];
	const double t[3] = {2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])};
	out[0] = v[0] + w * t[0] + (y * t[2] - z * t[1]);
	out[1] = v[1] + w * t[1] + (z * t[0] - x * t[2]);
	out[2] = v[2] + w * t[2] + (x * t[1] - y * t[0]);
}

TEST(Vmc, BundleLayoutAndSize)
{
	const dsp::PoseFrame pose = test::goldenPoseFrame();
	uint8_t buf[wire::kVmcBundleMax];
	const size_t n = wire::encodeVmcBundle(pose, wire::VmcBody{}, buf, sizeof(buf));
	ASSERT_GT(n, 0u);
	EXPECT_EQ(n, 832u); // PROTOCOL.md, "VMC output"
	const std::vector<Msg> m = parseBundle(buf, n);
	ASSERT_EQ(m.size(), 3u + wire::kVmcBones);
	EXPECT_EQ(m[0].addr, "/VMC/Ext/OK");
	EXPECT_EQ(m[0].types, ",i");
	EXPECT_EQ(m[1].addr, "/VMC/Ext/T");
	EXPECT_NEAR(m[1].f[0], 1.234567f, 1e-6);
	EXPECT_EQ(m[2].addr, "/VMC/Ext/Root/Pos");
	EXPECT_EQ(m[2].name, "root");
	for (int b = 0; b < wire::kVmcBones; ++b) {
		EXPECT_EQ(m[3 + b].addr, "/VMC/Ext/Bone/Pos");
		EXPECT_EQ(m[3 + b].types, ",sfffffff");
		EXPECT_EQ(m[3 + b].name, wire::kVmcBoneNames[b]);
	}
	EXPECT_EQ(wire::encodeVmcBundle(pose, wire::VmcBody{}, buf, n - 1), 0u);
}

TEST(Vmc, ArmRotationsTurnTheTPoseOntoTheBoneDirections)
{
	const dsp::PoseFrame pose = test::goldenPoseFrame();
	static constexpr double kRests[2][3] = {{0, -1, 0}, {0.6, -0.8, 0}};
	for (int leftSign : {+1, -1}) {
		for (const auto &rest : kRests) {
			wire::VmcBody body;
			body.leftSign = leftSign;
			std::copy(rest, rest + 3, body.rest);
			double q[4][4];
			wire::vmcArmRotations(pose, body, q);
			for (int side = 0; side < 2; ++side) {
				// World bone directions from the fixed-point quaternions (dsp/quat.hpp).
				const dsp::Vec3Dir r{int32_t(std::lround(rest[0] * (1 << 30))), int32_t(std::lround(rest[1] * (1 << 30))),
						   int32_t(std::lround(rest[2] * (1 << 30)))};
				// (The worked example's l_fore is not quite unit: both sides normalise.)
				const dsp::QuatQ30 qu = dsp::quatNormalize(pose.joints[side * 2].q);
				const dsp::QuatQ30 qf = dsp::quatNormalize(pose.joints[side * 2 + 1].q);
				const dsp::Vec3Dir du = dsp::quatRotate(qu, r), df = dsp::quatRotate(dsp::quatMul(qu, qf), r);
				// Unity axes: the actor's left on -X, facing +Z.
				auto unity = [&](const dsp::Vec3Dir &v, double o[3]) {
					o[0] = leftSign * -double(v.x) / (1 << 30);
					o[1] = double(v.y) / (1 << 30);
					o[2] = leftSign * double(v.z) / (1 << 30);
				};
				double wantU[3], wantF[3];
				unity(du, wantU);
				unity(df, wantF);
				const double t[3] = {side == 0 ? -1.0 : 1.0, 0, 0};
				double gotU[3], tmp[3], gotF[3];
				rotate(q[side * 2], t, gotU);
				rotate(q[side * 2 + 1], t, tmp);
				rotate(q[side * 2], tmp, gotF);
				for (int i = 0; i < 3; ++i) {
					EXPECT_NEAR(gotU[i], wantU[i], 1e-6) << "side " << side << " left " << leftSign;
					EXPECT_NEAR(gotF[i], wantF[i], 1e-6) << "side " << side << " left " << leftSign;
				}
			}
		}
	}
}

} // namespace
