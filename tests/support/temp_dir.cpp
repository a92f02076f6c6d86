#include "support/temp_dir.hpp"

#include <unistd.h>

namespace mocapi::test {

std::filesystem::path tempPath(const std::string &name)
{
	return std::filesystem::temp_directory_path() /
	       ("mocapi_" + name + "_" + std::to_string(::getpid()));
}

std::filesystem::path freshTempDir(const std::string &name)
{
	const std::filesystem::path d = tempPath(name);
	std::filesystem::remove_all(d);
	std::filesystem::create_directories(d);
	return d;
}

} // namespace mocapi::test
