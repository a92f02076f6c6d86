#include "io/output_guard.hpp"

#include <algorithm>
#include <cerrno>
#include <filesystem>

#include "hal/files.hpp"

namespace mocapi::fw {

namespace {

namespace fs = std::filesystem;

// The path with every existing symlink resolved (the file a rename would have to replace
// for the link to keep pointing at the new data).
std::string resolved(const std::string &path)
{
	std::error_code ec;
	const fs::path p = fs::weakly_canonical(fs::path(path), ec);
	return ec ? path : p.string();
}

std::string label(const std::string &what, const std::string &path)
{
	return what.empty() ? path : what + " " + path;
}

} // namespace

RunOutputs::~RunOutputs()
{
	discard();
}

void RunOutputs::protect(const std::string &path)
{
	const hal::FileInfo i = hal::fileInfo(path);
	if (i.kind != hal::FileKind::kMissing)
		inputs_.emplace_back(i.device, i.inode);
}

bool RunOutputs::isInput(const std::string &path) const
{
	const hal::FileInfo i = hal::fileInfo(path);
	return i.kind != hal::FileKind::kMissing &&
	       std::find(inputs_.begin(), inputs_.end(), std::make_pair(i.device, i.inode)) !=
		   inputs_.end();
}

bool RunOutputs::add(const std::string &path, std::string *tmpPath, std::string *err,
		     const std::string &what)
{
	if (path.empty()) {
		*err = label(what, "") + ": empty file name";
		return false;
	}
	const std::string target = resolved(path);
	const hal::FileInfo i = hal::fileInfo(target);
	if (i.kind != hal::FileKind::kMissing) {
		if (i.kind != hal::FileKind::kRegular) {
			*err = label(what, path) + ": is " + hal::kindName(i.kind) +
			       ", not a regular file: refusing to replace it";
			return false;
		}
		if (isInput(target)) {
			*err = label(what, path) +
			       ": is an input of this run: refusing to overwrite it";
			return false;
		}
	}
	if (targets_.count(target) ||
	    (i.kind != hal::FileKind::kMissing && existing_.count({i.device, i.inode}))) {
		*err = label(what, path) + ": named twice as an output of this run";
		return false;
	}
	const fs::path tp(target);
	const std::string dir = tp.parent_path().string();
	const hal::FileInfo d = hal::fileInfo(dir.empty() ? "." : dir);
	if (d.kind != hal::FileKind::kDirectory) {
		*err = label(what, path) + ": cannot create: " +
		       (d.kind == hal::FileKind::kMissing
			    ? "directory " + dir + " does not exist"
			    : dir + " is " + hal::kindName(d.kind) + ", not a directory");
		return false;
	}
	std::string tmp;
	if (!hal::createTempBeside(dir, tp.filename().string(), &tmp, err)) {
		*err = label(what, "") + (what.empty() ? "" : ": ") + *err;
		return false;
	}
	outs_.push_back({target, tmp, nullptr});
	targets_.insert(target);
	if (i.kind != hal::FileKind::kMissing)
		existing_.insert({i.device, i.inode});
	*tmpPath = tmp;
	return true;
}

std::FILE *RunOutputs::openFile(const std::string &path, std::string *err, const std::string &what)
{
	std::string tmp;
	if (!add(path, &tmp, err, what))
		return nullptr;
	std::FILE *f = std::fopen(tmp.c_str(), "wb");
	if (!f) {
		*err = label(what, path) + ": cannot write " + tmp + ": " + hal::errorText(errno);
		return nullptr;
	}
	outs_.back().file = f;
	return f;
}

bool RunOutputs::addDirectory(const std::string &dir, std::string *err, const std::string &what)
{
	const hal::FileInfo i = hal::fileInfo(dir);
	if (i.kind == hal::FileKind::kDirectory)
		return true;
	if (i.kind != hal::FileKind::kMissing) {
		*err = label(what, dir) + ": is " + hal::kindName(i.kind) + ", not a directory";
		return false;
	}
	std::error_code ec;
	fs::create_directories(dir, ec);
	if (ec) {
		*err = label(what, dir) + ": cannot create: " + ec.message();
		return false;
	}
	return true;
}

bool RunOutputs::commit(std::string *err)
{
	bool ok = true;
	for (Output &o : outs_) {
		if (!o.file)
			continue;
		const bool good = std::fflush(o.file) == 0 && !std::ferror(o.file);
		const int e = errno;
		const bool closed = std::fclose(o.file) == 0;
		o.file = nullptr;
		if (ok && (!good || !closed)) {
			*err = o.target + ": write failed: " + hal::errorText(good ? errno : e);
			ok = false;
		}
	}
	if (!ok) {
		discard();
		return false;
	}
	for (size_t k = 0; k < outs_.size(); ++k) {
		if (!hal::commitTemp(outs_[k].tmp, outs_[k].target, err)) {
			outs_.erase(outs_.begin(), outs_.begin() + std::ptrdiff_t(k));
			discard();
			return false;
		}
	}
	outs_.clear();
	targets_.clear();
	existing_.clear();
	return true;
}

void RunOutputs::discard()
{
	for (Output &o : outs_) {
		if (o.file)
			std::fclose(o.file);
		hal::discardTemp(o.tmp);
	}
	outs_.clear();
	targets_.clear();
	existing_.clear();
}

bool writeText(const std::string &path, const std::string &text, std::string *err)
{
	std::FILE *f = std::fopen(path.c_str(), "wb");
	if (!f) {
		*err = path + ": cannot write: " + hal::errorText(errno);
		return false;
	}
	const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
	const int e = errno;
	if (std::fclose(f) != 0 || !ok) {
		*err = path + ": write failed: " + hal::errorText(ok ? errno : e);
		return false;
	}
	return true;
}

} // namespace mocapi::fw
