// Scoring against truth: the count of confidently wrong markers (ok = 1, more than 50 mm off).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "dsp/pose.hpp"
#include "score/score.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace mocapi;

// The truth and poses CSVs' header rows; the poses with M_err columns when errColumns.
void writeHeaders(std::ostream &t, std::ostream &p, bool errColumns)
{
	t << "frame,t_us";
	p << "frame,t_us";
	for (int m = 0; m < dsp::kNumMarkers; ++m) {
		const std::string n = dsp::kMarkerNames[m];
		t << "," << n << "_x," << n << "_y," << n << "_z," << n << "_lpx," << n << "_rpx";
		p << "," << n << "_x," << n << "_y," << n << "_z," << n << "_ok";
		if (errColumns)
			p << "," << n << "_err";
	}
	for (int j = 0; j < dsp::kNumJoints; ++j) {
		const std::string n = dsp::kJointNames[j];
		p << "," << n << "_w," << n << "_x," << n << "_y," << n << "_z," << n << "_ok";
	}
	t << "\n";
	p << "\n";
}

// DIR/truth.csv and DIR/poses.csv, loaded.
void loadBoth(const std::string &dir, fw::CsvTable *truth, fw::CsvTable *poses)
{
	std::string err;
	ASSERT_TRUE(truth->load(dir + "/truth.csv", &err)) << err;
	ASSERT_TRUE(poses->load(dir + "/poses.csv", &err)) << err;
}

// Three frames, every marker visible; the poses put l_hand 60 mm off (ok = 1) in frame 1,
// r_elbow 80 mm off but ok = 0 in frame 2, l_shoulder exactly 50 mm off (ok = 1) in frame 0.
// With errMm > 0 the poses carry M_err columns, errMm for every marker.
void writeFiles(const std::string &truth, const std::string &poses, double errMm = 0)
{
	std::ofstream t(truth), p(poses);
	writeHeaders(t, p, errMm > 0);
	for (int f = 0; f < 3; ++f) {
		t << f << "," << f * 16667;
		p << f << "," << f * 16667;
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			const double x = 100.0 * m, y = -50.0 * m, z = 10.0;
			t << "," << x << "," << y << "," << z << ",200,200";
			double dx = 0;
			int ok = 1;
			if (f == 0 && m == 0)
				dx = 50;
			if (f == 1 && m == 2)
				dx = 60;
			if (f == 2 && m == 4) {
				dx = 80;
				ok = 0;
			}
			p << "," << x + dx << "," << y << "," << z << "," << ok;
			if (errMm > 0)
				p << "," << errMm;
		}
		for (int j = 0; j < dsp::kNumJoints; ++j)
			p << ",1,0,0,0,1";
		t << "\n";
		p << "\n";
	}
}

} // namespace

TEST(Score, CountsReportedMarkersBeyondTheGrossLimit)
{
	const std::string dir = mocapi::test::tempPath("score").string();
	std::filesystem::create_directories(dir);
	writeFiles(dir + "/truth.csv", dir + "/poses.csv");
	fw::CsvTable truth, poses;
	ASSERT_NO_FATAL_FAILURE(loadBoth(dir, &truth, &poses));
	std::string err;
	fw::ScoreOptions opt;
	fw::ScoreReport r;
	ASSERT_TRUE(fw::scoreTake(truth, poses, opt, &r, &err)) << err;
	EXPECT_EQ(r.reportedMarkers, 17u);
	EXPECT_EQ(r.grossErrors, 1u); // 60 mm counts; exactly 50 mm and an ok = 0 marker do not
	EXPECT_DOUBLE_EQ(r.maxMm, 60.0);
	const std::string text = fw::formatScore(r, opt);
	EXPECT_NE(text.find("  ok=1 beyond 50 mm  1 marker-frames\n"), std::string::npos) << text;
	EXPECT_NE(text.find("  identity      0 swapped marker-frames\n"), std::string::npos)
	    << text;
	opt.grossErrMm = 40;
	ASSERT_TRUE(fw::scoreTake(truth, poses, opt, &r, &err)) << err;
	EXPECT_EQ(r.grossErrors, 2u);
	EXPECT_EQ(r.errEstimated, 0u); // no M_err columns: no cover line
	EXPECT_EQ(fw::formatScore(r, opt).find("M_err"), std::string::npos);
	std::filesystem::remove_all(dir);
}

TEST(Score, MeasuresHowOftenMErrCoversTheError)
{
	const std::string dir = mocapi::test::tempPath("score_err").string();
	std::filesystem::create_directories(dir);
	writeFiles(dir + "/truth.csv", dir + "/poses.csv", 55);
	fw::CsvTable truth, poses;
	ASSERT_NO_FATAL_FAILURE(loadBoth(dir, &truth, &poses));
	std::string err;
	fw::ScoreOptions opt;
	fw::ScoreReport r;
	ASSERT_TRUE(fw::scoreTake(truth, poses, opt, &r, &err)) << err;
	// 17 reported: the 60 mm one exceeds its 55 mm M_err, the 50 mm one and the exact ones do
	// not.
	EXPECT_EQ(r.errEstimated, 17u);
	EXPECT_EQ(r.errCovered, 16u);
	const std::string text = fw::formatScore(r, opt);
	EXPECT_NE(text.find("  M_err covers  16 of 17 reported markers (94.1 %)\n"),
		  std::string::npos)
	    << text;
	std::filesystem::remove_all(dir);
}

// A forearm whose elbow and hand are visible is judged by its own joint: the shoulder hidden
// (upper arm not counted, its J_ok 0) does not fail it; its own J_ok 0 does.
TEST(Score, JudgesAForearmByItsOwnJoint)
{
	const std::string dir = mocapi::test::tempPath("score_fore").string();
	std::filesystem::create_directories(dir);
	{
		std::ofstream t(dir + "/truth.csv"), p(dir + "/poses.csv");
		writeHeaders(t, p, false);
		// Frame 0: forearms reported (J_ok 1, identity = straight down, as the truth);
		// frame 1: the left forearm not reported.
		for (int f = 0; f < 2; ++f) {
			t << f << "," << f * 16667;
			p << f << "," << f * 16667;
			for (int m = 0; m < dsp::kNumMarkers; ++m) {
				const double x = m < 3 ? 200 : -200,
					     y = 160 - 280.0 * dsp::colourOf(m);
				const int px = dsp::colourOf(m) == 0 ? 0 : 200; // shoulders hidden
				t << "," << x << "," << y << ",0," << px << "," << px;
				p << "," << x << "," << y << ",0,"
				  << (dsp::colourOf(m) == 0 ? 0 : 1);
			}
			for (int j = 0; j < dsp::kNumJoints; ++j)
				p << ",1,0,0,0," << (j % 2 == 0 || (f == 1 && j == 1) ? 0 : 1);
			t << "\n";
			p << "\n";
		}
	}
	fw::CsvTable truth, poses;
	ASSERT_NO_FATAL_FAILURE(loadBoth(dir, &truth, &poses));
	std::string err;
	fw::ScoreOptions opt;
	fw::ScoreReport r;
	ASSERT_TRUE(fw::scoreTake(truth, poses, opt, &r, &err)) << err;
	EXPECT_EQ(r.poseFrames, 2u);
	EXPECT_EQ(r.correctPoseFrames, 1u);
	EXPECT_TRUE(r.perFrame[0].poseCorrect);
	EXPECT_FALSE(r.perFrame[1].poseCorrect);
	std::filesystem::remove_all(dir);
}
