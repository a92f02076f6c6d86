#pragma once
// Reading the files of a take safely: never block on a FIFO or device put where a file
// should be, say what a path is when it is not a file, and refuse text files that are not
// text (a UTF-8 byte-order mark, NUL bytes) with the file, line and byte named.
#include <cstdio>
#include <string>

namespace mocapi::fw {

// Opens an input for reading (hal::openRegularForReading): "PATH: cannot open: REASON",
// "PATH: is a directory, not a regular file", ... on failure.
[[nodiscard]] std::FILE *openInput(const std::string &path, std::string *err);

// Reads a whole text input. Refused: what openInput refuses, a leading UTF-8 byte-order
// mark ("PATH: starts with a UTF-8 byte-order mark ..."), a NUL byte
// ("PATH:LINE: NUL byte at column C ..."), files over maxBytes.
[[nodiscard]] bool readTextFile(const std::string &path, std::string *text, std::string *err,
				size_t maxBytes = size_t(256) << 20);

// A take directory that can be read: "DIR: cannot open the take directory: REASON" or
// "DIR: is a regular file, not a take directory".
[[nodiscard]] bool checkTakeDir(const std::string &dir, std::string *err);

// A message made safe for a terminal: control bytes and bytes that are not UTF-8 become
// \xNN, a quoted 'value' longer than kMaxQuoted bytes is cut ("...' (N bytes)"), and the
// whole message is cut at kMaxMessage bytes.
inline constexpr size_t kMaxQuoted = 80;
inline constexpr size_t kMaxMessage = 1000;
[[nodiscard]] std::string printable(const std::string &message);

// Prints "mocapi: warning: MESSAGE" (made printable) to stderr.
void printWarning(const std::string &message);

} // namespace mocapi::fw
