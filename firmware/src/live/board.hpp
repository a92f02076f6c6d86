#pragma once
// boards/*/board.conf at run time: the format of boards/README.md ("[section]" and
// "key = value" lines, '#' comment lines), the same rules tools/cmake/MocapiBoard.cmake
// applies at configure time, so a file the build accepted is read alike here. Values stay
// text; the lookups below turn the parts the live board needs into hal types.
#include <map>
#include <string>

#include "hal/gpio.hpp"

namespace mocapi::fw {

struct BoardConf {
	std::string path;			   // the file, for messages
	std::map<std::string, std::string> values; // "section.key" -> value
	std::map<std::string, int> lines;	   // "section.key" -> line number
	// The value of "section.key", or null when the file does not have it.
	[[nodiscard]] const std::string *find(const std::string &key) const;
};

// Parses `text` (the contents of `fileName`). False with *err "FILE:LINE: what is wrong" on a
// line that is neither a section, a key = value in a section, a comment nor blank, on a bad
// section or key name, and on a key given twice in one section.
[[nodiscard]] bool parseBoardConf(const std::string &text, const std::string &fileName,
				  BoardConf *out, std::string *err);
// Reads (fw::readTextFile) and parses a file.
[[nodiscard]] bool loadBoardConf(const std::string &path, BoardConf *out, std::string *err);

// The line of [gpio.ROLE] (roles in use: "status-led", "button"): chip and line required,
// active = high (default) | low, bias = pull-up | pull-down | disable (default: as is).
// False with *err "FILE:LINE: [gpio.ROLE] key: what is wrong" or "FILE: missing ...".
[[nodiscard]] bool boardGpioLine(const BoardConf &conf, const std::string &role,
				 hal::GpioLineSpec *out, std::string *err);

} // namespace mocapi::fw
