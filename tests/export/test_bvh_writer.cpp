// The BVH writer on synthetic frames, for both [body] left sides and two rest directions:
// the hierarchy's offsets (learned lengths, rest direction in BVH axes), Frames and Frame
// Time, and each arm joint's Z X Y Euler angles recomposed (R = Rz Rx Ry) turning the rest
// offset onto the frame's bone direction in BVH axes. (tests/viewer/ checks the same through
// three.js's BVHLoader on a replayed take.)
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "take/bvh_writer.hpp"

namespace {

using namespace mocapi;
constexpr double kPi = 3.14159265358979323846;

dsp::QuatQ30 quat(double ax, double ay, double az, double deg)
{
	const double n = std::sqrt(ax * ax + ay * ay + az * az), h = deg * kPi / 360;
	const double s = std::sin(h) / n;
	return {int32_t(std::lround(std::cos(h) * (1 << 30))), int32_t(std::lround(ax * s * (1 << 30))),
		int32_t(std::lround(ay * s * (1 << 30))), int32_t(std::lround(az * s * (1 << 30)))};
}

void rotQ(const dsp::QuatQ30 &q, const double v[3], double out[3])
{
	const double w = q.w / double(1 << 30), x = q.x / double(1 << 30), y = q.y / double(1 << 30), z = q.z / double(1 << 30);
	const double t[3] = {2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])};
	out[0] = v[0] + w * t[0] + (y * t[2] - z * t[1]);
	out[1] = v[1] + w * t[1] + (z * t[0] - x * t[2]);
	out[2] = v[2] + w * t[2] + (x * t[1] - y * t[0]);
}

// v rotated by Rz(a) Rx(b) Ry(c), degrees.
void rotEuler(const double e[3], const double v[3], double out[3])
{
	const double a = e[0] * kPi / 180, b = e[1] * kPi / 180, c = e[2] * kPi / 180;
	double t[3] = {std::cos(c) * v[0] + std::sin(c) * v[2], v[1], -std::sin(c) * v[0] + std::cos(c) * v[2]};
	double u[3] = {t[0], std::cos(b) * t[1] - std::sin(b) * t[2], std::sin(b) * t[1] + std::cos(b) * t[2]};
	out[0] = std::cos(a) * u[0] - std::sin(a) * u[1];
	out[1] = std::sin(a) * u[0] + std::cos(a) * u[1];
	out[2] = u[2];
}

double angleDeg(const double a[3], const double b[3])
{
	const double d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) /
			 std::sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
	return std::acos(std::fmax(-1.0, std::fmin(1.0, d))) * 180 / kPi;
}

TEST(BvhWriter, RotationsReproduceTheBoneDirections)
{
	static constexpr double kRests[2][3] = {{0, -1, 0}, {0.6, -0.8, 0}};
	for (int leftSign : {+1, -1}) {
		for (const auto &rest : kRests) {
			fw::BvhWriter w;
			std::vector<dsp::PoseFrame> frames;
			for (int k = 0; k < 5; ++k) {
				dsp::PoseFrame p;
				p.tUs = uint64_t(k) * 16667 + 1000;
				p.joints[0].q = quat(1, 0.2, 0.3, 20.0 * k);
				p.joints[1].q = quat(0.1, 1, -0.4, 35.0 + 10 * k);
				p.joints[2].q = quat(-0.3, 0.5, 1, -60.0 + 25 * k);
				p.joints[3].q = quat(0, 0, 1, 179.0 - 40 * k); // through gimbal-prone angles
				frames.push_back(p);
				w.add(p);
			}
			fw::BvhBody body;
			body.leftSign = leftSign;
			std::copy(rest, rest + 3, body.rest);
			body.boneMm[0] = 300;
			body.boneMm[1] = 250;
			body.boneMm[2] = 310;
			body.boneMm[3] = 260;
			body.boneMm[4] = 380;
			std::string text;
			ASSERT_TRUE(w.write(body, &text));
			EXPECT_NE(text.find("Frames: 5\nFrame Time: 0.016667\n"), std::string::npos);
			EXPECT_NE(text.find("OFFSET 0.190000 0.000000 0.000000"), std::string::npos); // LeftUpperArm
			EXPECT_NE(text.find("OFFSET -0.190000 0.000000 0.000000"), std::string::npos); // RightUpperArm
			const double rb[3] = {leftSign * rest[0], rest[1], leftSign * rest[2]}; // rest in BVH axes
			char want[64];
			std::snprintf(want, sizeof(want), "OFFSET %.6f %.6f %.6f", rb[0] * 0.3, rb[1] * 0.3, rb[2] * 0.3);
			EXPECT_NE(text.find(want), std::string::npos) << want; // LeftLowerArm

			// Motion lines: Hips 6, Spine 3, Chest 3, then per side Shoulder, UpperArm,
			// LowerArm, Hand (3 each).
			std::istringstream in(text.substr(text.find("Frame Time:")));
			std::string line;
			std::getline(in, line);
			for (const dsp::PoseFrame &p : frames) {
				ASSERT_TRUE(std::getline(in, line));
				std::istringstream ls(line);
				std::vector<double> v;
				double x;
				while (ls >> x)
					v.push_back(x);
				ASSERT_EQ(v.size(), 6u + 6 + 2 * 12);
				for (int side = 0; side < 2; ++side) {
					const double *eu = &v[12 + side * 12 + 3], *ef = &v[12 + side * 12 + 6];
					double r[3] = {rest[0], rest[1], rest[2]};
					const double n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
					for (double &c : r)
						c /= n;
					// World bone directions, then in BVH axes.
					double du[3], tmp[3], df[3];
					rotQ(p.joints[side * 2].q, r, du);
					rotQ(p.joints[side * 2 + 1].q, r, tmp);
					rotQ(p.joints[side * 2].q, tmp, df);
					for (double *d : {du, df}) {
						d[0] *= leftSign;
						d[2] *= leftSign;
					}
					const double rbn[3] = {leftSign * r[0], r[1], leftSign * r[2]};
					double gu[3], t2[3], gf[3];
					rotEuler(eu, rbn, gu);
					rotEuler(ef, rbn, t2);
					rotEuler(eu, t2, gf);
					EXPECT_LT(angleDeg(gu, du), 1e-3) << "left " << leftSign << " side " << side;
					EXPECT_LT(angleDeg(gf, df), 1e-3) << "left " << leftSign << " side " << side;
				}
			}
		}
	}
}

TEST(BvhWriter, NoFramesNoFile)
{
	fw::BvhWriter w;
	std::string text;
	EXPECT_FALSE(w.write(fw::BvhBody{}, &text));
}

} // namespace
