// BVH parsing and motion retargeting of mocapi-synth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <string>

#include "bvh.hpp"
#include "motion.hpp"
#include "scene.hpp"
#include "take.hpp"
#include "support/temp_dir.hpp"

using namespace mocapi::synth;

namespace {

const char *kClips[] = {"002_05", "002_10", "005_02"};

double angleDeg(V3 a, V3 b)
{
	return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.0, 1.0)) * 180.0 / M_PI;
}

} // namespace

TEST(SynthBvh, ShippedClipsParseWithArmChain)
{
	for (const char *name : kClips) {
		const std::string path = resolveBvh(name);
		ASSERT_FALSE(path.empty()) << name;
		BvhClip clip;
		std::string err;
		ASSERT_TRUE(loadBvh(path, &clip, &err)) << err;
		EXPECT_EQ(clip.frames.size(), 400u) << name;
		EXPECT_NEAR(clip.frameTime, 1.0 / 60.0, 1e-5);
		for (const char *j : {"CC_Base_Hip", "CC_Base_Spine02", "CC_Base_L_Upperarm", "CC_Base_L_Forearm",
				      "CC_Base_L_Hand", "CC_Base_R_Upperarm", "CC_Base_R_Forearm", "CC_Base_R_Hand"})
			EXPECT_GE(clip.find(j), 0) << j;
		EXPECT_EQ(clip.joints[0].channels.size(), 6u);  // root: 3 positions + 3 rotations
		EXPECT_EQ(clip.channelCount, 6 + 12 * 3);
	}
}

TEST(SynthBvh, BoneLengthsConstantOverFrames)
{
	for (const char *name : kClips) {
		BvhClip clip;
		std::string err;
		ASSERT_TRUE(loadBvh(resolveBvh(name), &clip, &err)) << err;
		for (const char *side : {"L", "R"}) {
			const std::string p = std::string("CC_Base_") + side + "_";
			const int u = clip.find(p + "Upperarm"), f = clip.find(p + "Forearm"), h = clip.find(p + "Hand");
			double umin = 1e9, umax = 0, fmin = 1e9, fmax = 0;
			for (size_t k = 0; k < clip.frames.size(); ++k) {
				const auto pos = clip.positions(static_cast<int>(k));
				const double lu = norm(pos[static_cast<size_t>(f)] - pos[static_cast<size_t>(u)]);
				const double lf = norm(pos[static_cast<size_t>(h)] - pos[static_cast<size_t>(f)]);
				umin = std::min(umin, lu), umax = std::max(umax, lu);
				fmin = std::min(fmin, lf), fmax = std::max(fmax, lf);
			}
			// The rig's bones: upper arm 25.2 cm, forearm 25.7 cm, rigid through every frame.
			EXPECT_NEAR(umin, 25.2, 0.06) << name << side;
			EXPECT_NEAR(fmin, 25.7, 0.06) << name << side;
			EXPECT_LT(umax - umin, 1e-6) << name << side;
			EXPECT_LT(fmax - fmin, 1e-6) << name << side;
		}
	}
}

TEST(SynthBvh, RootPositionChannelsAddToOffset)
{
	BvhClip clip;
	std::string err;
	ASSERT_TRUE(loadBvh(resolveBvh("002_05"), &clip, &err)) << err;
	const auto pos = clip.positions(0);
	const auto &row = clip.frames[0];
	EXPECT_NEAR(pos[0].x, clip.joints[0].offset.x + row[0], 1e-9);
	EXPECT_NEAR(pos[0].y, clip.joints[0].offset.y + row[1], 1e-9);
	EXPECT_NEAR(pos[0].z, clip.joints[0].offset.z + row[2], 1e-9);
	// A seated-height hip: the clip's root is about a metre above the floor (cm, Y up).
	EXPECT_GT(pos[0].y, 60);
	EXPECT_LT(pos[0].y, 140);
}

TEST(SynthBvh, RejectsBrokenFiles)
{
	BvhClip clip;
	std::string err;
	EXPECT_FALSE(loadBvh("/nonexistent.bvh", &clip, &err));
	const std::string path = mocapi::test::tempPath("synth_bvh").string() + "_broken.bvh";
	FILE *f = std::fopen(path.c_str(), "w");
	ASSERT_NE(f, nullptr);
	std::fputs("HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\n"
		   "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3\n4 5\n", f);
	std::fclose(f);
	EXPECT_FALSE(loadBvh(path, &clip, &err));
	EXPECT_NE(err.find("truncated"), std::string::npos) << err;
}

TEST(SynthMotion, BvhDirectionsAreSensible)
{
	for (const char *name : kClips) {
		BvhMotion m;
		std::string err;
		ASSERT_TRUE(m.load(resolveBvh(name), 0, &err)) << err;
		double lx = 0, rx = 0;
		ArmsPose prev = m.atFrame(0);
		for (int k = 0; k < 400; ++k) {
			const ArmsPose p = m.atFrame(k);
			for (const ArmDirs *a : {&p.left, &p.right}) {
				EXPECT_NEAR(norm(a->upper), 1.0, 1e-9);
				EXPECT_NEAR(norm(a->fore), 1.0, 1e-9);
				// The elbow bends one way: the forearm never folds back onto the upper arm.
				EXPECT_LT(angleDeg(a->upper, a->fore), 165.0) << name << " frame " << k;
			}
			// 60 fps capture: bones turn by well under 20 degrees per frame.
			EXPECT_LT(angleDeg(prev.left.upper, p.left.upper), 20.0) << name << " frame " << k;
			EXPECT_LT(angleDeg(prev.right.fore, p.right.fore), 20.0) << name << " frame " << k;
			prev = p;
			lx += p.left.upper.x;
			rx += p.right.upper.x;
		}
		// The left upper arm hangs on the actor's left (+x), the right one on -x.
		EXPECT_GT(lx / 400, 0.0) << name;
		EXPECT_LT(rx / 400, 0.0) << name;
	}
}

TEST(SynthMotion, BvhInterpolatesAndPingPongs)
{
	BvhMotion m;
	std::string err;
	ASSERT_TRUE(m.load(resolveBvh("005_02"), 10, &err)) << err;
	const double dt = m.clip().frameTime;
	const ArmsPose a = m.at(0.0), b = m.atFrame(10);
	EXPECT_LT(angleDeg(a.left.upper, b.left.upper), 1e-6);
	// Past the end the clip plays backwards: t = span + 5 frames shows frame end - 5.
	const int span = 399 - 10;
	const ArmsPose c = m.at((span + 5) * dt), d = m.atFrame(399 - 5);
	EXPECT_LT(angleDeg(c.right.fore, d.right.fore), 1e-3);
	EXPECT_FALSE(m.load(resolveBvh("005_02"), 400, &err));
}

TEST(SynthMotion, ParametricMotionsDoWhatTheySay)
{
	const Actor actor;
	V3 m[kMarkers];
	auto spread = makeParametricMotion("spread");
	ASSERT_TRUE(spread);
	actor.markers(spread->at(0.0), m);
	EXPECT_LT(m[2].y, m[1].y);        // hands hang below the elbows
	EXPECT_LT(m[1].y, m[0].y);
	actor.markers(spread->at(2.0), m);  // the top of the spread
	EXPECT_GT(m[2].y, m[0].y + 200);  // left hand raised well above the shoulder
	EXPECT_GT(m[5].y, m[3].y + 200);
	EXPECT_GT(m[2].x, 0);
	EXPECT_LT(m[5].x, 0);

	auto cross = makeParametricMotion("cross");
	ASSERT_TRUE(cross);
	actor.markers(cross->at(1.5), m);  // hands past the midline
	EXPECT_LT(m[2].x, -50);
	EXPECT_GT(m[5].x, 50);
	EXPECT_GT(m[2].z, 150);  // in front of the torso

	auto reach = makeParametricMotion("reach");
	ASSERT_TRUE(reach);
	double maxZ = 0;
	for (double t = 0; t < 3.2; t += 0.05) {
		actor.markers(reach->at(t), m);
		maxZ = std::max(maxZ, m[2].z);
	}
	EXPECT_GT(maxZ, 450);

	auto wave = makeParametricMotion("wave");
	ASSERT_TRUE(wave);
	actor.markers(wave->at(2.0), m);
	EXPECT_GT(m[5].y, m[3].y + 100);  // right hand up
	EXPECT_LT(m[2].y, m[0].y);        // left hand down

	EXPECT_FALSE(makeParametricMotion("moonwalk"));
	// Bone lengths are the actor's own in every motion.
	for (const char *name : {"spread", "reach", "wave", "cross"}) {
		auto mo = makeParametricMotion(name);
		for (double t = 0; t < 4; t += 0.37) {
			actor.markers(mo->at(t), m);
			EXPECT_NEAR(norm(m[1] - m[0]), actor.upperLen, 1e-9);
			EXPECT_NEAR(norm(m[5] - m[4]), actor.foreLen, 1e-9);
		}
	}
}
