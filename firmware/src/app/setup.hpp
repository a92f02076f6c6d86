#pragma once
// `mocapi setup`: from a fresh board to tracking. It lists the cameras, lets the user pick the
// left and the right one (prompts, or --left/--right), writes a udev rule that gives them the
// stable names /dev/mocapi/cam-left and cam-right (matched by USB port or serial number),
// names those in the run configuration (an edit that keeps every other line), triggers udev,
// prints the calibration, colour and background steps and enables the service on request.
// Nothing is written before every check passed (and the user confirmed); files are replaced
// by renaming a finished temporary over them, and a rules file setup did not write is never
// replaced.
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "hal/udev_info.hpp"
#include "hal/v4l2_io.hpp"

namespace mocapi::fw {

enum class CameraMatch { kPath, kSerial };

struct SetupOptions {
	std::string configPath = "/etc/mocapi/mocapi.conf";
	std::string rulesPath = "/etc/udev/rules.d/61-mocapi-cameras.rules";
	std::string left, right; // camera nodes or links; both empty: list and ask
	std::string by;		 // "path" or "serial"; empty: ask (default path)
	bool yes = false;	 // no confirmation prompt
	bool enable = false;	 // run systemctl enable (--now when the calibration exists)
	std::string devDir = "/dev"; // where cameras are listed
	hal::DeviceDirs dirs;	     // sysfs, udev database, /dev/v4l
	// Starts a helper program (udevadm, systemctl): hal::runProgram by default.
	std::function<int(const std::vector<std::string> &, std::string *)> run;
	// True when the helper program exists: hal::programOnPath by default.
	std::function<bool(const std::string &)> have;
};

// Returns the exit code; prompts read `in`, every step's report goes to `out`.
[[nodiscard]] int runSetup(const SetupOptions &opt, hal::V4l2Io &io, std::FILE *in,
			   std::FILE *out, std::string *err);

// One camera's udev rule: SUBSYSTEM video4linux, ATTR{index} 0, ENV{ID_PATH} or ENV{ID_SERIAL}
// equal to value, SYMLINK mocapi/<name>, GROUP video.
struct CameraRule {
	CameraMatch by = CameraMatch::kPath;
	std::string value; // the ID_PATH or ID_SERIAL
	std::string name;  // cam-left, cam-right
};
// The whole rules file (a header naming its writer, then one line per camera).
[[nodiscard]] std::string cameraRulesText(const std::vector<CameraRule> &rules);
// The header's first line: a rules file starting with it was written by setup.
[[nodiscard]] const char *cameraRulesMarker();

// INI edit that keeps every other byte: sets `key = value` in [section] (the key's line
// rewritten with its trailing comment kept; a missing key inserted after a commented-out
// example of it, else after the section header; a missing section appended). *old is the
// previous value ("" when absent); returns whether the text changed.
bool setIniValue(std::string *text, const std::string &section, const std::string &key,
		 const std::string &value, std::string *old);
// The value of key in [section] ("" when absent).
[[nodiscard]] std::string iniValue(const std::string &text, const std::string &section,
				   const std::string &key);

} // namespace mocapi::fw
