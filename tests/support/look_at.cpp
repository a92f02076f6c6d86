#include "support/look_at.hpp"

#include <cmath>

namespace mocapi::test {

namespace {

void cross(const double a[3], const double b[3], double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

void normalize(double v[3])
{
	const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	for (int i = 0; i < 3; ++i)
		v[i] /= n;
}

} // namespace

void lookAtRotation(const double eye[3], const double target[3], const double up[3], double R[3][3])
{
	for (int i = 0; i < 3; ++i)
		R[2][i] = target[i] - eye[i];
	normalize(R[2]);
	cross(R[2], up, R[0]);
	normalize(R[0]);
	cross(R[2], R[0], R[1]);
}

void pinholeDlt(double f, double cx, double cy, const double R[3][3], const double eye[3],
		double dlt[11])
{
	double P[3][4];
	for (int i = 0; i < 3; ++i) {
		for (int j = 0; j < 3; ++j)
			P[i][j] = R[i][j];
		P[i][3] = -(R[i][0] * eye[0] + R[i][1] * eye[1] + R[i][2] * eye[2]);
	}
	double KP[3][4];
	for (int j = 0; j < 4; ++j) {
		KP[0][j] = f * P[0][j] + cx * P[2][j];
		KP[1][j] = f * P[1][j] + cy * P[2][j];
		KP[2][j] = P[2][j];
	}
	const double n = KP[2][3];
	for (int i = 0; i < 11; ++i)
		dlt[i] = KP[i / 4][i % 4] / n;
}

} // namespace mocapi::test
