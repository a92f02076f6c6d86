#pragma once
// Result tables of the tests (measured errors against the real-number references, accuracy
// figures): printed only when MOCAPI_TEST_REPORT is set to anything but "" or "0", so that an
// ordinary run shows only what failed. Run e.g.
//   MOCAPI_TEST_REPORT=1 ctest --test-dir build/host -R geometry --output-on-failure -V
// to see them.
namespace mocapi::test {

// Whether MOCAPI_TEST_REPORT asks for the tables.
[[nodiscard]] bool reportWanted();

// printf to stdout when reportWanted().
void report(const char *format, ...) __attribute__((format(printf, 1, 2)));

} // namespace mocapi::test
