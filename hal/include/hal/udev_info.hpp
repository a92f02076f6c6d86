#pragma once
// What udev knows of a V4L2 device node, for `mocapi setup`, which writes udev rules that give
// the two cameras stable names: the node's sysfs `index` attribute (0 is a camera's capture
// node; a UVC camera's second node is its metadata) and the udev properties a rule can match,
// ID_PATH (the USB port) and ID_SERIAL (vendor, model and serial number).
#include <string>
#include <vector>

namespace mocapi::hal {

struct DeviceIdentity {
	std::string node;	// the node the path resolves to (/dev/videoN)
	int index = -1;		// sysfs attribute `index`; -1 when unreadable
	std::string idPath;	// udev ID_PATH ("" when unknown)
	std::string idSerial;	// udev ID_SERIAL
	std::string idSerialShort; // udev ID_SERIAL_SHORT: the device's own serial number, if any
	// True when ID_PATH came from udev's database; false when it was read off the node's
	// /dev/v4l/by-path/<ID_PATH>-video-index<N> link (udev's own naming, 60-persistent-v4l.rules).
	bool fromDatabase = false;
};

// Where the lookups go: the real system by default, folders of a test otherwise.
struct DeviceDirs {
	std::string sys = "/sys";
	std::string udev = "/run/udev";
	std::string v4l = "/dev/v4l";
};

// Resolves path (a node or a link to one) and reads its identity: the sysfs class entry
// (SYS/class/video4linux/NAME: `dev` gives major:minor, `index`), the udev database entry
// (UDEV/data/c<major>:<minor>, lines E:KEY=VALUE) and, without ID_PATH there, the by-path link.
// False with *err when path does not resolve or is not a video4linux node.
[[nodiscard]] bool identifyDevice(const std::string &path, const DeviceDirs &dirs,
				  DeviceIdentity *out, std::string *err);

// Runs a program found on PATH with these arguments (argv[0] is its name), stdin, stdout and
// stderr inherited, and waits for it. Returns its exit status, 127 when it could not be
// started (*err says why) and 128 + N when signal N ended it.
[[nodiscard]] int runProgram(const std::vector<std::string> &argv, std::string *err);
// True when name is an executable file in a PATH folder.
[[nodiscard]] bool programOnPath(const std::string &name);

} // namespace mocapi::hal
