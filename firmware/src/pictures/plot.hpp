#pragma once
// Marker trajectories over time as an SVG (like the seed paper's Fig. 6): one panel per
// world axis (x, y, z in mm against time in s), a line per marker, broken where the
// marker was not measured; the true trajectories dashed and, when truth is given, a
// last panel with each frame's worst 3D error.
#include <string>

#include "score/score.hpp"

namespace mocapi::fw {

// truth and score may be null. Writes path directly (replay hands it a RunOutputs
// temporary). False with *err set when the file cannot be written.
[[nodiscard]] bool writeTrajectorySvg(const std::string &path, const CsvTable &poses,
				      const CsvTable *truth, const ScoreReport *score, std::string *err);

} // namespace mocapi::fw
