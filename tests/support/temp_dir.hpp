#pragma once
// Temporary paths for tests. Names carry the process id, so that concurrent runs (two build
// trees, ctest -j, CI beside a developer) never share one.
#include <filesystem>
#include <string>

namespace mocapi::test {

// TMPDIR/mocapi_<name>_<pid> (the system temporary directory); nothing is created.
[[nodiscard]] std::filesystem::path tempPath(const std::string &name);

// tempPath(name), emptied and created: whatever stood there is removed first.
[[nodiscard]] std::filesystem::path freshTempDir(const std::string &name);

} // namespace mocapi::test
