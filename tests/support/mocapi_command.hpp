#pragma once
// The shell command that starts the mocapi program under test, quoted for /bin/sh: MOCAPI_BIN,
// behind MOCAPI_RUN_PREFIX in cross builds (the emulator this test runs under, so the ARM
// mocapi runs too). Both macros come from mocapi_test_runs_mocapi() in tests/CMakeLists.txt;
// without MOCAPI_BIN (no mocapi target in this build) the header declares nothing.
#include <string>

#ifdef MOCAPI_BIN
namespace mocapi::test {

inline std::string mocapiCommand()
{
#ifdef MOCAPI_RUN_PREFIX
	return std::string(MOCAPI_RUN_PREFIX) + " '" + MOCAPI_BIN + "'";
#else
	return std::string("'") + MOCAPI_BIN + "'";
#endif
}

} // namespace mocapi::test
#endif
