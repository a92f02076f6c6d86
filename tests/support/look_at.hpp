#pragma once
// The look-at pinhole camera of the tests, in real numbers: a camera at `eye` (mm) turned
// towards `target`, and the 11-coefficient DLT of calib_model.hpp for it.
namespace mocapi::test {

// Rows of the world-to-camera rotation R, i.e. the camera axes in world coordinates: z
// forward (unit(target - eye)), x right (unit(z x up)), y down (z x x, so image v grows
// downwards when up is the world's up). up must not be parallel to target - eye.
void lookAtRotation(const double eye[3], const double target[3], const double up[3], double R[3][3]);

// P = K [R | -R eye] with K = [[f, 0, cx], [0, f, cy], [0, 0, 1]], divided by P[2][3]: the
// first 11 entries, row by row, into dlt (P[2][3] is then 1).
void pinholeDlt(double f, double cx, double cy, const double R[3][3], const double eye[3],
		double dlt[11]);

} // namespace mocapi::test
