#pragma once
// `mocapi colours TAKE`: the marker colours' HSV boxes from the take's empty scene and its
// first frames of the actor moving, written into TAKE/mocapi.conf (colours/README.md).
#include <cstdio>
#include <string>

#include "colours/colours.hpp"
#include "take/take.hpp"

namespace mocapi::fw {

struct ColoursOptions {
	TakeInputs inputs;
	int frames = 180;        // first N frame pairs of the actor (3 s at 60 fps)
	bool dryRun = false;     // print the boxes, write no configuration
	std::string outPath;     // -o FILE: write the edited configuration there instead
	std::string previewDir;  // empty = the take directory (or -o's directory)
	bool preview = true;     // colours-left.png, colours-right.png
	colours::Params params;
};

// Returns the process exit code; the report goes to `out`, warnings to stderr, errors to
// *err. On any error no file is written or changed.
[[nodiscard]] int runColours(const ColoursOptions &opt, std::FILE *out, std::string *err);

} // namespace mocapi::fw
