// Device identity from sysfs and udev's database; starting helper programs (udevadm, systemctl).
#include "hal/udev_info.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hal/v4l2_source.hpp"

extern char **environ;

namespace mocapi::hal {

namespace fs = std::filesystem;

namespace {

bool firstLine(const fs::path &p, std::string *line)
{
	std::ifstream f(p);
	return f && std::getline(f, *line);
}

} // namespace

bool identifyDevice(const std::string &path, const DeviceDirs &dirs, DeviceIdentity *out,
		    std::string *err)
{
	*out = DeviceIdentity{};
	std::error_code ec;
	const fs::path node = fs::canonical(path, ec);
	if (ec) {
		*err = path + ": " + ec.message();
		return false;
	}
	out->node = node.string();
	const fs::path cls = fs::path(dirs.sys) / "class/video4linux" / node.filename();
	std::string dev, index;
	if (!firstLine(cls / "dev", &dev)) {
		*err = path + ": not a video4linux device (no " + (cls / "dev").string() + ")";
		return false;
	}
	if (firstLine(cls / "index", &index) && !index.empty() &&
	    index.find_first_not_of("0123456789") == std::string::npos && index.size() < 6)
		out->index = std::atoi(index.c_str());
	std::ifstream db(fs::path(dirs.udev) / "data" / ("c" + dev));
	for (std::string line; db && std::getline(db, line);) {
		auto take = [&](const char *key, std::string *v) {
			const std::string k = std::string("E:") + key + "=";
			if (line.compare(0, k.size(), k) == 0)
				*v = line.substr(k.size());
		};
		take("ID_PATH", &out->idPath);
		take("ID_SERIAL", &out->idSerial);
		take("ID_SERIAL_SHORT", &out->idSerialShort);
	}
	out->fromDatabase = !out->idPath.empty();
	if (out->idPath.empty() && out->index >= 0) {
		const std::string suffix = "-video-index" + std::to_string(out->index);
		for (const std::string &s : stableNames(out->node, dirs.v4l)) {
			const fs::path p(s);
			const std::string name = p.filename().string();
			if (p.parent_path().filename() == "by-path" && name.size() > suffix.size() &&
			    name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
				out->idPath = name.substr(0, name.size() - suffix.size());
				break;
			}
		}
	}
	return true;
}

bool programOnPath(const std::string &name)
{
	const char *env = std::getenv("PATH");
	const std::string path = env ? env : "/usr/bin:/bin";
	for (size_t a = 0; a <= path.size();) {
		size_t b = path.find(':', a);
		if (b == std::string::npos)
			b = path.size();
		const std::string dir = b > a ? path.substr(a, b - a) : ".";
		if (::access((dir + "/" + name).c_str(), X_OK) == 0)
			return true;
		a = b + 1;
	}
	return false;
}

int runProgram(const std::vector<std::string> &argv, std::string *err)
{
	std::vector<char *> args;
	for (const std::string &a : argv)
		args.push_back(const_cast<char *>(a.c_str()));
	args.push_back(nullptr);
	pid_t pid = 0;
	if (argv.empty() || ::posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) {
		*err = (argv.empty() ? std::string("(none)") : argv[0]) + ": cannot start it";
		return 127;
	}
	int status = 0;
	while (::waitpid(pid, &status, 0) < 0) {
		if (errno != EINTR) {
			*err = argv[0] + ": waitpid: " + std::strerror(errno);
			return 127;
		}
	}
	if (WIFEXITED(status))
		return WEXITSTATUS(status);
	return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

} // namespace mocapi::hal
