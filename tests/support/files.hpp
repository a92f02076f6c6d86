#pragma once
// Whole-file reads and writes for the tests (takes, configs, CSVs, captured output).
#include <string>

namespace mocapi::test {

// The file's bytes; "" when it cannot be read.
[[nodiscard]] std::string readFile(const std::string &path);

// Replaces the file with data, creating missing parent directories; throws
// std::runtime_error naming the path when it cannot.
void writeFile(const std::string &path, const std::string &data);

} // namespace mocapi::test
