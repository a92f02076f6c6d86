// End to end on recorded frames: a take in, accurate joint rotations out.
//
// Each case renders a stereo take with ground truth (tools/synth), calibrates it from its
// calibration points (mocapi calibrate), replays it through the board's pipeline (mocapi
// replay: detection -> geometry -> tracker -> poses CSV) and scores the CSV against
// truth.csv with firmware/src/score (definitions there).
//
// Bars: each case asserts the targets (markers with >= 40 px in both views:
// 8-point calibration RMS <= 10 mm / p95 <= 25 mm / max <= 50 mm, 24-point RMS <= 7 /
// p95 <= 15 / max <= 40 mm, >= 95 % of visible markers reported, >= 95 % of frames with a
// correct pose, no identity swaps) and, tighter, the regression floor of what the pipeline
// gives today, so that a change that loses accuracy fails here before it reaches a target.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "app/replay.hpp"
#include "calib/calibrate.hpp"
#include "score/score.hpp"
#include "take.hpp"
#include "support/files.hpp"
#include "support/synth_take.hpp"
#include "support/temp_dir.hpp"
#include "support/report.hpp"

namespace fs = std::filesystem;
using namespace mocapi;

namespace {

struct Floor {
	double rmsMm, p95Mm, maxMm, reported, correctPose;
	size_t swaps;
};

struct Case {
	const char *name;
	const char *bvh;         // "" = parametric motion
	const char *motion;
	const char *background;
	int calibPoints;
	double exposureDrift;
	double camDistanceMm;
	fw::Y4mChroma chroma;
	Floor floor;             // regression floor: what the pipeline gives today
	Floor target;            // the bar
};

void PrintTo(const Case &c, std::ostream *os) { *os << c.name; }

class EndToEnd : public ::testing::TestWithParam<Case> {};

TEST_P(EndToEnd, AccuracyAgainstTruth)
{
	const Case &c = GetParam();
	// The process id keeps concurrent runs (two build trees, CI beside a developer) apart.
	const fs::path dir = mocapi::test::tempPath("e2e_" + std::string(c.name));
	fs::remove_all(dir);

	synth::SynthOptions so;
	so.outDir = dir.string();
	so.frames = 120;
	so.bvh = c.bvh;
	so.motion = c.motion;
	so.background = c.background;
	so.calibPoints = c.calibPoints;
	so.exposureDrift = c.exposureDrift;
	so.camDistance = c.camDistanceMm;
	so.chroma = c.chroma;
	so.quiet = true;
	std::string err;
	ASSERT_TRUE(mocapi::test::writeCalibratedTake(so, &err)) << err;

	fw::ReplayOptions ro;
	ro.inputs.dir = dir.string();
	ro.progress = false;
	std::FILE *devnull = std::fopen("/dev/null", "w");
	ASSERT_NE(devnull, nullptr);
	const int rc = fw::runReplay(ro, devnull, &err);
	ASSERT_EQ(rc, 0) << err;

	// Replay is the test: a second run gives a byte-identical CSV.
	const std::string first = mocapi::test::readFile((dir / "poses.csv").string());
	ASSERT_EQ(fw::runReplay(ro, devnull, &err), 0) << err;
	std::fclose(devnull);
	EXPECT_EQ(first, mocapi::test::readFile((dir / "poses.csv").string())) << "replay is not deterministic";

	fw::CsvTable truth, poses;
	ASSERT_TRUE(truth.load((dir / "truth.csv").string(), &err)) << err;
	ASSERT_TRUE(poses.load((dir / "poses.csv").string(), &err)) << err;
	ASSERT_EQ(poses.rows(), size_t(so.frames));
	fw::ScoreOptions opt;
	fw::ScoreReport r;
	ASSERT_TRUE(fw::scoreTake(truth, poses, opt, &r, &err)) << err;

	mocapi::test::report("[%s] %s", c.name, fw::formatScore(r, opt).c_str());
	mocapi::test::report("[%s] target: RMS <= %.0f, p95 <= %.0f, max <= %.0f mm, reported >= %.0f %%, "
		    "correct pose >= %.0f %%, swaps %zu\n",
		    c.name, c.target.rmsMm, c.target.p95Mm, c.target.maxMm, 100 * c.target.reported,
		    100 * c.target.correctPose, c.target.swaps);
	EXPECT_GT(r.reportedMarkers, 0u);
	for (const Floor *b : {&c.target, &c.floor}) {
		const char *what = b == &c.target ? "issue target" : "regression floor";
		EXPECT_LE(r.rmsMm, b->rmsMm) << what;
		EXPECT_LE(r.p95Mm, b->p95Mm) << what;
		EXPECT_LE(r.maxMm, b->maxMm) << what;
		EXPECT_GE(r.reportedShare(), b->reported) << what;
		EXPECT_GE(r.correctPoseShare(), b->correctPose) << what;
		EXPECT_LE(r.identitySwaps, b->swaps) << what;
	}
	fs::remove_all(dir);
}

constexpr Floor kTarget24{7, 15, 40, 0.95, 0.95, 0};
constexpr Floor kTarget8{10, 25, 50, 0.95, 0.95, 0};

constexpr fw::Y4mChroma k422 = fw::Y4mChroma::k422;
constexpr fw::Y4mChroma k420 = fw::Y4mChroma::k420jpeg;

INSTANTIATE_TEST_SUITE_P(
	Takes, EndToEnd,
	::testing::Values(
		// The paper's motion: arms spread up and down, procedural room, 24 points.
		Case{"spread24", "", "spread", "procedural", 24, 0.0, 1800, k422, {3, 5, 8, 0.99, 0.99, 0}, kTarget24},
		// Real CMU motion over a real photo with exposure drift, 24 points.
		Case{"punch24", "002_05", "spread", "coffee", 24, 0.1, 1800, k422, {5, 10, 25, 0.99, 0.99, 0}, kTarget24},
		// Real CMU dance with the paper's kind of calibration (8 points).
		Case{"dance8", "005_02", "spread", "chelsea", 8, 0.1, 1800, k422, {5.5, 10, 24, 0.99, 0.97, 0}, kTarget8},
		// Real CMU washing, 4:2:0 chroma, cameras nearer (1.7 m), stronger drift, 8 points.
		Case{"wash8", "002_10", "spread", "coffee", 8, 0.15, 1700, k420, {5.5, 13, 20, 0.99, 0.97, 0}, kTarget8}),
	[](const ::testing::TestParamInfo<Case> &i) { return std::string(i.param.name); });

} // namespace
