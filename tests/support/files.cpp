#include "support/files.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mocapi::test {

std::string readFile(const std::string &path)
{
	std::ifstream f(path, std::ios::binary);
	std::ostringstream s;
	s << f.rdbuf();
	return s.str();
}

void writeFile(const std::string &path, const std::string &data)
{
	const std::filesystem::path parent = std::filesystem::path(path).parent_path();
	std::error_code ec;
	if (!parent.empty())
		std::filesystem::create_directories(parent, ec);
	std::ofstream f(path, std::ios::binary | std::ios::trunc);
	f.write(data.data(), std::streamsize(data.size()));
	if (!f)
		throw std::runtime_error("cannot write " + path);
}

} // namespace mocapi::test
