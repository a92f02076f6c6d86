#include "motion.hpp"

#include <algorithm>

namespace mocapi::synth {

namespace {

constexpr double kDeg = M_PI / 180.0;

// 0 -> 1 -> 0 smoothly over one period.
double bump(double t, double period) { return 0.5 * (1.0 - std::cos(2.0 * M_PI * t / period)); }

V3 mirror(V3 v) { return {-v.x, v.y, v.z}; }

ArmDirs mirror(const ArmDirs &a) { return {mirror(a.upper), mirror(a.fore)}; }

// Direction at angle `deg` from straight down, swung towards `towards` (a unit vector
// perpendicular to down).
V3 swing(double deg, V3 towards)
{
	return normalize(V3{0, -std::cos(deg * kDeg), 0} + towards * std::sin(deg * kDeg));
}

// The paper's exercise: both arms raised sideways and lowered again, elbows nearly straight.
class Spread : public Motion {
public:
	ArmsPose at(double t) const override
	{
		const double a = 15.0 + 140.0 * bump(t, 4.0);
		ArmDirs l;
		l.upper = normalize(swing(a, {1, 0, 0}) + V3{0, 0, 0.15});
		l.fore = normalize(swing(a + 12.0, {1, 0, 0}) + V3{0, 0, 0.3});
		return {l, mirror(l)};
	}
};

// Alternating forward reaches: the upper arm lifts forwards while the elbow extends.
class Reach : public Motion {
public:
	ArmsPose at(double t) const override
	{
		ArmsPose p;
		for (int side = 0; side < 2; ++side) {
			const double b = bump(t + side * 1.6, 3.2);
			const double flex = 10.0 + 75.0 * b;   // shoulder flexion from down
			const double elbow = 80.0 - 72.0 * b;  // elbow flexion
			ArmDirs a;
			a.upper = normalize(swing(flex, {0, 0, 1}) + V3{0.12, 0, 0});
			a.fore = normalize(swing(flex + elbow, {0, 0, 1}) + V3{0.05, 0, 0});
			(side == 0 ? p.left : p.right) = side == 0 ? a : mirror(a);
		}
		return p;
	}
};

// The right arm raised sideways, forearm up and waving; the left hand rests on the lap.
class Wave : public Motion {
public:
	ArmsPose at(double t) const override
	{
		const double lift = std::min(1.0, t / 0.8);  // raise the arm over the first 0.8 s
		const double abd = 15.0 + 65.0 * (0.5 - 0.5 * std::cos(M_PI * lift));
		const double w = 28.0 * std::sin(2.0 * M_PI * t / 1.1) * lift;
		ArmDirs r;  // built on the left side, mirrored
		r.upper = normalize(swing(abd, {1, 0, 0}) + V3{0, 0, 0.25});
		const V3 up = normalize(V3{0.1, 1, 0.2});
		const V3 fore = normalize(up * std::cos(w * kDeg) + V3{1, 0, 0} * std::sin(w * kDeg));
		r.fore = normalize(lerp(swing(abd + 15.0, {1, 0, 0}), fore, lift));
		ArmDirs l;
		l.upper = normalize(V3{0.12, -1, 0.3});
		l.fore = normalize(V3{-0.1, -0.25, 1});
		return {l, mirror(r)};
	}
};

// Forearms swing inwards in front of the torso until the hands cross the midline
// (the left arm slightly higher and further forward so the hands pass, not collide).
class Cross : public Motion {
public:
	ArmsPose at(double t) const override
	{
		const double b = bump(t, 3.0);
		ArmsPose p;
		for (int side = 0; side < 2; ++side) {
			ArmDirs a;
			const double dz = side == 0 ? 0.12 : 0.0;
			const double dy = side == 0 ? 0.10 : -0.06;
			a.upper = normalize(V3{-0.1 + 0.05 * b, -0.75 + 0.1 * b, 0.55 + dz});
			a.fore = normalize(lerp(V3{-0.15, dy, 1.0}, V3{-1.0, dy, 0.35 + dz}, b));
			(side == 0 ? p.left : p.right) = side == 0 ? a : mirror(a);
		}
		return p;
	}
};

} // namespace

std::unique_ptr<Motion> makeParametricMotion(const std::string &name)
{
	if (name == "spread")
		return std::make_unique<Spread>();
	if (name == "reach")
		return std::make_unique<Reach>();
	if (name == "wave")
		return std::make_unique<Wave>();
	if (name == "cross")
		return std::make_unique<Cross>();
	return nullptr;
}

bool BvhMotion::load(const std::string &path, int startFrame, std::string *err)
{
	if (!loadBvh(path, &clip_, err))
		return false;
	const char *side[2] = {"L", "R"};
	for (int s = 0; s < 2; ++s) {
		const std::string p = std::string("CC_Base_") + side[s] + "_";
		jUpper_[s] = clip_.find(p + "Upperarm");
		jFore_[s] = clip_.find(p + "Forearm");
		jHand_[s] = clip_.find(p + "Hand");
		jClav_[s] = clip_.find(p + "Clavicle");
		if (jUpper_[s] < 0 || jFore_[s] < 0 || jHand_[s] < 0 || jClav_[s] < 0) {
			*err = "BVH lacks the CC_Base_" + std::string(side[s]) + " arm joints";
			return false;
		}
	}
	jChest_ = clip_.find("CC_Base_Spine02");
	jNeck_ = clip_.find("CC_Base_NeckTwist01");
	if (jChest_ < 0 || jNeck_ < 0) {
		*err = "BVH lacks CC_Base_Spine02 / CC_Base_NeckTwist01";
		return false;
	}
	const int n = static_cast<int>(clip_.frames.size());
	if (startFrame < 0 || startFrame >= n) {
		*err = "start frame outside the clip";
		return false;
	}
	start_ = startFrame;
	return true;
}

ArmsPose BvhMotion::atFrame(int frame) const
{
	const std::vector<V3> p = clip_.positions(frame);
	auto at = [&](int j) { return p[static_cast<size_t>(j)]; };
	const V3 lateral = normalize(at(jClav_[0]) - at(jClav_[1]));
	V3 up = at(jNeck_) - at(jChest_);
	up = normalize(up - lateral * dot(up, lateral));
	const V3 fwd = cross(lateral, up);
	auto local = [&](V3 d) { return normalize(V3{dot(d, lateral), dot(d, up), dot(d, fwd)}); };
	ArmsPose out;
	for (int s = 0; s < 2; ++s) {
		ArmDirs &a = s == 0 ? out.left : out.right;
		a.upper = local(at(jFore_[s]) - at(jUpper_[s]));
		a.fore = local(at(jHand_[s]) - at(jFore_[s]));
	}
	return out;
}

ArmsPose BvhMotion::at(double tSec) const
{
	const int n = static_cast<int>(clip_.frames.size());
	const int span = n - 1 - start_;
	double f = tSec / clip_.frameTime;
	if (span <= 0)
		return atFrame(start_);
	// Ping-pong beyond the end of the clip.
	const double period = 2.0 * span;
	f = std::fmod(f, period);
	if (f > span)
		f = period - f;
	const int f0 = std::min(static_cast<int>(f), span - 1);
	const double a = f - f0;
	const ArmsPose p0 = atFrame(start_ + f0), p1 = atFrame(start_ + f0 + 1);
	auto mix = [a](V3 x, V3 y) { return normalize(lerp(x, y, a)); };
	ArmsPose r;
	r.left = {mix(p0.left.upper, p1.left.upper), mix(p0.left.fore, p1.left.fore)};
	r.right = {mix(p0.right.upper, p1.right.upper), mix(p0.right.fore, p1.right.fore)};
	return r;
}

} // namespace mocapi::synth
