#pragma once
// RunOutputs: every file a command writes goes through one of these, so no output can
// destroy an input and a failed or interrupted run leaves the old outputs as they were.
//
//   RunOutputs out;
//   out.protect(inputPath);               // each file the run reads (missing ones are fine)
//   std::FILE *f = out.openFile(path, &err);   // or: out.add(path, &tmp, &err), write tmp
//   ... the whole run ...
//   if (!out.commit(&err)) ...            // renames every temporary over its target
//
// add()/openFile() refuse a path that names an input (same device and inode, symlinks
// resolved), an output already declared, something that exists and is not a regular file
// (directory, FIFO, device, socket), or a file in a directory that does not exist. The data
// goes to a temporary created beside the target (.NAME.XXXXXX.tmp); commit() renames them
// all. Without commit() (error, early return, exception) the destructor removes them, and
// SIGINT/SIGTERM/SIGHUP remove them too (hal/files.hpp). A live capture (`--capture FILE`)
// adopts it the same way: openFile() up front, fwrite() per packet, commit() at a clean stop.
#include <cstdint>
#include <cstdio>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace mocapi::fw {

class RunOutputs {
public:
	RunOutputs() = default;
	~RunOutputs();
	RunOutputs(const RunOutputs &) = delete;
	RunOutputs &operator=(const RunOutputs &) = delete;

	// Records a file the run reads. A path that does not exist is ignored.
	void protect(const std::string &path);
	// True when path names a protected input (tests, warnings).
	[[nodiscard]] bool isInput(const std::string &path) const;

	// Declares the output `path`; *tmpPath is the temporary to write instead. `what` names
	// the option in messages ("--csv", "-o"); empty for none.
	[[nodiscard]] bool add(const std::string &path, std::string *tmpPath, std::string *err,
			       const std::string &what = {});
	// add() and fopen(tmp, "wb"); the stream is closed (and its errors reported) by
	// commit(). nullptr with *err set on failure.
	[[nodiscard]] std::FILE *openFile(const std::string &path, std::string *err,
					  const std::string &what = {});
	// An output directory (--overlay): created when missing; refused when it exists and is
	// not a directory. Files in it are then declared one by one with add().
	[[nodiscard]] bool addDirectory(const std::string &dir, std::string *err,
					const std::string &what = {});

	// Closes the streams and renames every temporary over its target, in declaration
	// order. On failure the remaining temporaries are removed.
	[[nodiscard]] bool commit(std::string *err);
	// Removes every temporary; the targets stay as they were.
	void discard();
	[[nodiscard]] size_t size() const { return outs_.size(); }

private:
	struct Output {
		std::string target, tmp;
		std::FILE *file = nullptr;
	};
	std::vector<std::pair<uint64_t, uint64_t>> inputs_; // (device, inode)
	std::vector<Output> outs_;
	std::set<std::string> targets_;			     // resolved target paths
	std::set<std::pair<uint64_t, uint64_t>> existing_; // (device, inode) of targets that exist
};

// Writes text to path (a temporary from RunOutputs::add), truncating. False with *err set.
[[nodiscard]] bool writeText(const std::string &path, const std::string &text, std::string *err);

} // namespace mocapi::fw
