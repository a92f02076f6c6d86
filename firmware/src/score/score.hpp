#pragma once
// Scoring a replayed take against the synthesizer's ground truth (truth.csv).
//
// Definitions (the accuracy checks in tests/e2e use exactly these):
//  - A marker is *visible* in a frame when at least `minVisiblePx` of its pixels show
//    in both views (truth columns M_lpx and M_rpx).
//  - A visible marker is *reported* when the poses CSV says M_ok = 1 (measured).
//  - 3D error: |reported - true| in mm, over visible and reported markers:
//    RMS, 95th percentile (nearest rank) and maximum.
//  - A frame has a *correct pose* when every bone whose two markers are visible is
//    reported (its joint's J_ok = 1) and the bone's direction from the reported joint
//    quaternions (upper: q_upper * rest; fore: (q_upper * q_fore) * rest) is within
//    `maxBoneErrDeg` of the true marker-to-marker direction. Frames with no visible
//    bone do not count either way. A forearm counts as reported by its own J_ok alone
//    (q_upper * q_fore turns rest onto elbow -> hand whether or not the upper arm is seen).
//  - An *identity swap*: a reported marker closer to the true position of the other
//    arm's marker of the same colour than to its own (both visible).
//  - A *gross error*: a visible marker reported ok = 1 more than `grossErrMm` from its
//    true position (a confidently wrong marker; the target is none).
//  - *Error cover*: where the poses CSV has M_err columns, the share of visible reported
//    markers whose 3D error is at most their M_err (the estimate is meant to cover ~95 %).
#include <cstddef>
#include <string>
#include <vector>

namespace mocapi::fw {

// A CSV file with a header line, all-numeric cells, looked up by column name.
class CsvTable {
public:
	[[nodiscard]] bool load(const std::string &path, std::string *err);
	[[nodiscard]] int column(const std::string &name) const;  // -1 when absent
	[[nodiscard]] size_t rows() const { return rows_.size(); }
	[[nodiscard]] double at(size_t row, int col) const { return rows_[row][size_t(col)]; }

private:
	std::vector<std::string> names_;
	std::vector<std::vector<double>> rows_;
};

struct ScoreOptions {
	double minVisiblePx = 40;
	double maxBoneErrDeg = 10;
	double grossErrMm = 50;
	double rest[3] = {0, -1, 0};
};

struct PerFrameScore {
	double worstErrMm = -1;  // -1: no visible reported marker
	bool poseCounted = false;
	bool poseCorrect = false;
};

struct ScoreReport {
	size_t frames = 0;
	size_t visibleMarkers = 0;
	size_t reportedMarkers = 0;   // visible and reported
	double rmsMm = 0, p95Mm = 0, maxMm = 0;
	size_t poseFrames = 0;         // frames with at least one visible bone
	size_t correctPoseFrames = 0;
	size_t identitySwaps = 0;      // marker-frames
	size_t grossErrors = 0;        // visible, reported, more than grossErrMm off (marker-frames)
	size_t errEstimated = 0;       // visible, reported, with an M_err column
	size_t errCovered = 0;         // of those, error <= M_err
	std::vector<PerFrameScore> perFrame;

	[[nodiscard]] double reportedShare() const
	{
		return visibleMarkers ? double(reportedMarkers) / double(visibleMarkers) : 0;
	}
	[[nodiscard]] double correctPoseShare() const
	{
		return poseFrames ? double(correctPoseFrames) / double(poseFrames) : 0;
	}
};

// Scores poses against truth (same frame count, rows matched by the frame column).
[[nodiscard]] bool scoreTake(const CsvTable &truth, const CsvTable &poses, const ScoreOptions &opt,
			     ScoreReport *out, std::string *err);

// Human-readable multi-line summary.
[[nodiscard]] std::string formatScore(const ScoreReport &r, const ScoreOptions &opt);

} // namespace mocapi::fw
