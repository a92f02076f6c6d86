#pragma once
// File-system queries and the pieces of safe output the firmware's io/ layer builds on:
// what a path names (without opening it), a read-only open that cannot block on a FIFO,
// temporary files created beside their target, and removal of those temporaries when the
// process is stopped by SIGINT/SIGTERM/SIGHUP.
#include <cstdint>
#include <cstdio>
#include <string>

namespace mocapi::hal {

enum class FileKind { kMissing, kRegular, kDirectory, kFifo, kCharDevice, kBlockDevice, kSocket, kOther };

struct FileInfo {
	FileKind kind = FileKind::kMissing;
	uint64_t device = 0, inode = 0; // identity of the file (symlinks followed)
	uint64_t size = 0;		// bytes, regular files only
	int error = 0;			// errno of stat() when kind is kMissing
};

// stat() of path (symlinks followed). Never opens it.
[[nodiscard]] FileInfo fileInfo(const std::string &path);
// "a directory", "a FIFO (named pipe)", "a character device", ... for messages.
[[nodiscard]] const char *kindName(FileKind kind);
// strerror(err) as a string.
[[nodiscard]] std::string errorText(int err);
// The directory of the running program (/proc/self/exe), "" when unknown.
[[nodiscard]] std::string executableDir();
// True when path is a directory.
[[nodiscard]] bool isDirectory(const std::string &path);

// Opens an existing regular file for reading with O_NONBLOCK, so a FIFO or device put in
// its place cannot block open(); refuses anything that fstat() does not call a regular
// file. On failure returns nullptr and *err = "PATH: reason".
[[nodiscard]] std::FILE *openRegularForReading(const std::string &path, FileInfo *info,
					       std::string *err);

// Creates a new, empty temporary file in dir, named .BASE.XXXXXX.tmp (mkstemp, mode 0666
// less the umask), and registers it for removal on SIGINT/SIGTERM/SIGHUP. *tmpPath is its
// name. False with *err set on failure.
[[nodiscard]] bool createTempBeside(const std::string &dir, const std::string &base,
				    std::string *tmpPath, std::string *err);
// Renames a registered temporary over target and forgets it. False with *err set.
[[nodiscard]] bool commitTemp(const std::string &tmpPath, const std::string &target,
			      std::string *err);
// Removes a registered temporary and forgets it (no error if it is already gone).
void discardTemp(const std::string &tmpPath);
// Number of temporaries currently registered (tests).
[[nodiscard]] int pendingTemps();

} // namespace mocapi::hal
