#include "support/temp_dir.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <system_error>

namespace mocapi::test {

namespace {

std::atomic<bool> rootMade{false};

// Named once per process, so a forked child keeps using its parent's folder.
const std::filesystem::path &rootPath()
{
	static const std::filesystem::path root =
	    std::filesystem::temp_directory_path() / ("mocapi_" + std::to_string(::getpid()));
	return root;
}

} // namespace

std::filesystem::path tempRoot()
{
	const std::filesystem::path &root = rootPath();
	std::filesystem::create_directories(root);
	rootMade = true;
	return root;
}

std::filesystem::path tempPath(const std::string &name)
{
	return tempRoot() / name;
}

std::filesystem::path freshTempDir(const std::string &name)
{
	const std::filesystem::path d = tempPath(name);
	std::filesystem::remove_all(d);
	std::filesystem::create_directories(d);
	return d;
}

void finishTempRoot(bool keep)
{
	if (!rootMade)
		return;
	const std::filesystem::path &root = rootPath();
	const char *env = std::getenv("MOCAPI_KEEP_TEMP");
	if (keep || (env && *env && std::string(env) != "0")) {
		std::fprintf(stderr, "temporary files kept in %s\n", root.c_str());
		return;
	}
	std::error_code ec;
	std::filesystem::remove_all(root, ec);
	if (ec)
		std::fprintf(stderr, "could not remove %s: %s\n", root.c_str(),
			     ec.message().c_str());
}

} // namespace mocapi::test
