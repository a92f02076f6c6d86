#include "wire/vmc.hpp"

#include <cmath>
#include <initializer_list>

#include "wire/osc.hpp"

namespace mocapi::wire {

namespace {

struct Q {
	double w, x, y, z;
};

Q mul(const Q &a, const Q &b)
{
	return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
		a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Q conj(const Q &q)
{
	return {q.w, -q.x, -q.y, -q.z};
}

Q normalized(const Q &q)
{
	const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
	return n > 0 ? Q{q.w / n, q.x / n, q.y / n, q.z / n} : Q{1, 0, 0, 0};
}

// Shortest arc taking unit a onto unit b; antiparallel: a half turn about an axis normal to a.
Q arc(const double a[3], const double b[3])
{
	const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
	const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
	if (d < -1 + 1e-12) {
		// a x e for the world axis e least aligned with a.
		const double e[3] = {std::fabs(a[0]) <= std::fabs(a[1]) && std::fabs(a[0]) <= std::fabs(a[2]) ? 1.0 : 0.0,
				     std::fabs(a[1]) < std::fabs(a[0]) && std::fabs(a[1]) <= std::fabs(a[2]) ? 1.0 : 0.0,
				     std::fabs(a[2]) < std::fabs(a[0]) && std::fabs(a[2]) < std::fabs(a[1]) ? 1.0 : 0.0};
		return normalized({0, a[1] * e[2] - a[2] * e[1], a[2] * e[0] - a[0] * e[2], a[0] * e[1] - a[1] * e[0]});
	}
	return normalized({1 + d, c[0], c[1], c[2]});
}

// World -> Unity: the reflection M of vmc.hpp applied to a vector and to a rotation.
void toUnity(const VmcBody &b, const double v[3], double out[3])
{
	out[0] = b.leftSign > 0 ? -v[0] : v[0];
	out[1] = v[1];
	out[2] = b.leftSign > 0 ? v[2] : -v[2];
}

Q toUnity(const VmcBody &b, const Q &q)
{
	const double v[3] = {q.x, q.y, q.z};
	double m[3];
	toUnity(b, v, m);
	return {q.w, -m[0], -m[1], -m[2]};
}

Q fromQ30(const dsp::QuatQ30 &q)
{
	constexpr double k = 1.0 / double(1 << 30);
	return normalized({q.w * k, q.x * k, q.y * k, q.z * k});
}

} // namespace

void vmcArmRotations(const dsp::PoseFrame &pose, const VmcBody &body, double (*xyzw)[4])
{
	double r[3];
	const double n = std::sqrt(body.rest[0] * body.rest[0] + body.rest[1] * body.rest[1] + body.rest[2] * body.rest[2]);
	const double rw[3] = {body.rest[0] / n, body.rest[1] / n, body.rest[2] / n};
	toUnity(body, rw, r);
	for (int side = 0; side < 2; ++side) {
		const double t[3] = {side == 0 ? -1.0 : 1.0, 0, 0};
		const Q a = arc(t, r);
		const Q qu = toUnity(body, fromQ30(pose.joints[side * 2].q));
		const Q qf = toUnity(body, fromQ30(pose.joints[side * 2 + 1].q));
		const Q upper = normalized(mul(qu, a));
		const Q lower = normalized(mul(mul(conj(a), qf), a));
		for (int k = 0; k < 2; ++k) {
			const Q &q = k == 0 ? upper : lower;
			double *o = xyzw[side * 2 + k];
			o[0] = q.x;
			o[1] = q.y;
			o[2] = q.z;
			o[3] = q.w;
		}
	}
}

size_t encodeVmcBundle(const dsp::PoseFrame &pose, const VmcBody &body, uint8_t *buf, size_t cap)
{
	double arms[4][4];
	vmcArmRotations(pose, body, arms);
	OscWriter w(buf, cap);
	w.beginBundle();
	w.beginMessage("/VMC/Ext/OK", "i");
	w.addInt(1);
	w.endMessage();
	w.beginMessage("/VMC/Ext/T", "f");
	w.addFloat(float(double(pose.tUs) * 1e-6));
	w.endMessage();
	w.beginMessage("/VMC/Ext/Root/Pos", "sfffffff");
	w.addString("root");
	for (float v : {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 1.f})
		w.addFloat(v);
	w.endMessage();
	for (int b = 0; b < kVmcBones; ++b) {
		// Local positions: the T-pose offsets of the arm bones from their parents.
		double p[3] = {0, 0, 0};
		double q[4] = {0, 0, 0, 1};
		if (b >= 5) {
			const int arm = b - 5;             // 0 LeftUpper, 1 LeftLower, 2 RightUpper, 3 RightLower
			const double sx = arm < 2 ? -1 : 1; // the actor's left is Unity -X
			p[0] = sx * (arm % 2 == 0 ? body.shoulderHalfM : body.upperArmM);
			for (int i = 0; i < 4; ++i)
				q[i] = arms[arm][i];
		}
		w.beginMessage("/VMC/Ext/Bone/Pos", "sfffffff");
		w.addString(kVmcBoneNames[b]);
		for (double v : {p[0], p[1], p[2], q[0], q[1], q[2], q[3]})
			w.addFloat(float(v));
		w.endMessage();
	}
	return w.overflow() ? 0 : w.size();
}

} // namespace mocapi::wire
