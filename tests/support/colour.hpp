#pragma once
// The colour reference of the tests: BT.601 limited range (Y 16..235, U and V 16..240 around
// 128) of an RGB colour with components 0..255, in real numbers, unrounded. Written out as the
// textbook has it, so the integer converters under test are checked against it, not against
// themselves.
namespace mocapi::test {

void bt601Yuv(double r, double g, double b, double *y, double *u, double *v);

} // namespace mocapi::test
