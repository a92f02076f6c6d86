#pragma once
// Temporary paths for tests. Everything a test program makes lives under one folder of its
// own, TMPDIR/mocapi_<pid> (so concurrent runs — two build trees, ctest -j, CI beside a
// developer — never share one), and the program's main() (gtest_main.cpp) removes that folder
// when it ends with no test failed. After a failure, or with MOCAPI_KEEP_TEMP=1 in the
// environment, the folder stays and its path is printed. A program killed before main()
// returns leaves it behind; tools/test.sh gives each run a TMPDIR of its own for that case.
#include <filesystem>
#include <string>

namespace mocapi::test {

// TMPDIR/mocapi_<pid>, created on the first call.
[[nodiscard]] std::filesystem::path tempRoot();

// tempRoot()/name; nothing is created below the root.
[[nodiscard]] std::filesystem::path tempPath(const std::string &name);

// tempPath(name), emptied and created: whatever stood there is removed first.
[[nodiscard]] std::filesystem::path freshTempDir(const std::string &name);

// The end of a test program: removes tempRoot() if this process made it, unless keep is true
// or MOCAPI_KEEP_TEMP is set, in which case its path is printed to stderr.
void finishTempRoot(bool keep);

} // namespace mocapi::test
