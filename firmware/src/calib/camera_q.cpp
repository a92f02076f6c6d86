#include "calib/camera_q.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace mocapi::fw {

namespace {

using Mat3 = double[3][3];

bool invert3(const Mat3 m, Mat3 inv)
{
	const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
	const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
	const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
	const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
	double scale = 0;
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			scale = std::max(scale, std::fabs(m[i][j]));
	if (!(std::fabs(det) > 1e-12 * scale * scale * scale))
		return false;
	inv[0][0] = c00 / det;
	inv[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
	inv[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
	inv[1][0] = c01 / det;
	inv[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
	inv[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
	inv[2][0] = c02 / det;
	inv[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
	inv[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
	return true;
}

void mul3(const Mat3 a, const Mat3 b, Mat3 out)
{
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

// Scales m by 1 / max|m| (a positive factor, so signs are kept) into q1_30.
void toQ30(const Mat3 m, int32_t out[3][3])
{
	double mx = 0;
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			mx = std::max(mx, std::fabs(m[i][j]));
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j)
			out[i][j] = int32_t(std::llround(m[i][j] / mx * 1073741824.0));  // 2^30
}

int32_t q(double v, int frac) { return int32_t(std::llround(std::ldexp(v, frac))); }

} // namespace

bool makeCameraQ(const CalibCamera &c, dsp::CameraQ *out, std::string *err)
{
	auto fail = [&](const char *msg) {
		if (err)
			*err = "camera '" + c.name + "': " + msg;
		return false;
	};
	if (c.width <= 0 || c.height <= 0 || c.width > 8192 || c.height > 8192)
		return fail("image size out of range");
	for (double v : c.dlt)
		if (!std::isfinite(v))
			return fail("non-finite DLT parameter");
	if (!std::isfinite(c.cx) || !std::isfinite(c.cy) || !std::isfinite(c.k1) || !std::isfinite(c.k2) ||
	    !(c.scale > 0) || !std::isfinite(c.scale))
		return fail("non-finite or non-positive lens parameter");
	if (std::fabs(c.cx) > 16384 || std::fabs(c.cy) > 16384)
		return fail("distortion centre out of range");

	const auto &L = c.dlt;
	const Mat3 M = {{L[0], L[1], L[2]}, {L[4], L[5], L[6]}, {L[8], L[9], L[10]}};
	Mat3 Mi;
	if (!invert3(M, Mi))
		return fail("degenerate DLT (singular 3x3 part)");
	const double p4[3] = {L[3], L[7], 1.0};
	double C[3];
	for (int i = 0; i < 3; ++i)
		C[i] = -(Mi[i][0] * p4[0] + Mi[i][1] * p4[1] + Mi[i][2] * p4[2]);
	for (double v : C)
		if (!(std::fabs(v) < 16000.0))
			return fail("camera centre beyond 16 m of the origin");

	// Internal scale s': distance from c to the farthest image corner (pixel centres at
	// integers, so the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5]).
	double s = 0;
	for (double u : {-0.5, c.width - 0.5})
		for (double v : {-0.5, c.height - 0.5})
			s = std::max(s, std::hypot(u - c.cx, v - c.cy));
	if (!(s >= 1.0 && s < 16384.0))
		return fail("internal lens scale out of range");
	const double ratio = s / c.scale;
	const double k1 = c.k1 * ratio * ratio;
	const double k2 = c.k2 * ratio * ratio * ratio * ratio;
	if (!(std::fabs(k1) <= 2.0) || !(std::fabs(k2) <= 1.0))
		return fail("lens coefficients too strong for the fixed-point model");

	// Valid domain: R = r'^2 from 0 up to the first point where f leaves [0.25, 1.4] or the
	// radial derivative g = f + 2 R f' leaves [0.1, 4], capped at R = 4 (r' = 2).
	const int steps = 4096;
	double maxR = 0;
	for (int i = 0; i <= steps; ++i) {
		const double R = 4.0 * i / steps;
		const double f = 1 + k1 * R + k2 * R * R;
		const double g = f + 2 * R * (k1 + 2 * k2 * R);
		if (f < 0.25 || f > 1.4 || g < 0.1 || g > 4.0)
			break;
		maxR = R;
	}
	const double fMax = 1 + k1 * maxR + k2 * maxR * maxR;
	const double maxRd = maxR * fMax * fMax;
	if (!(maxRd >= 1.0))
		return fail("lens map folds inside the image (distortion too strong)");

	const Mat3 K = {{s, 0, c.cx}, {0, s, c.cy}, {0, 0, 1}};
	const Mat3 Ki = {{1 / s, 0, -c.cx / s}, {0, 1 / s, -c.cy / s}, {0, 0, 1}};
	Mat3 A, B;
	mul3(Mi, K, A);
	mul3(Ki, M, B);

	dsp::CameraQ cq;
	cq.width = c.width;
	cq.height = c.height;
	cq.centreMmQ16 = {q(C[0], 16), q(C[1], 16), q(C[2], 16)};
	toQ30(A, cq.rayQ30);
	toQ30(B, cq.projQ30);
	cq.cxQ16 = q(c.cx, 16);
	cq.cyQ16 = q(c.cy, 16);
	cq.scalePxQ16 = q(s, 16);
	cq.k1Q28 = q(k1, 28);
	cq.k2Q28 = q(k2, 28);
	// Floor so the integer domain never exceeds the checked one; maxRd < 1.4^2 * 4 < 8.
	cq.maxRQ28 = int32_t(std::floor(std::ldexp(maxR, 28)));
	cq.maxRdQ28 = int32_t(std::floor(std::ldexp(maxRd, 28)));
	*out = cq;
	return true;
}

} // namespace mocapi::fw
