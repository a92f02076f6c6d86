#include "support/colour.hpp"

namespace mocapi::test {

void bt601Yuv(double r, double g, double b, double *y, double *u, double *v)
{
	const double ey = (0.299 * r + 0.587 * g + 0.114 * b) / 255.0;
	*y = 16.0 + 219.0 * ey;
	*u = 128.0 + 224.0 * (b / 255.0 - ey) / 1.772;
	*v = 128.0 + 224.0 * (r / 255.0 - ey) / 1.402;
}

} // namespace mocapi::test
