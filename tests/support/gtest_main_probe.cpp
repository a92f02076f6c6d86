// Planted outcomes for tests/support/check_gtest_main.sh: one suite passes, one skips, and one
// fails in SetUpTestSuite (its tests then print "[  SKIPPED ]" although the run failed); the
// passing and the failing test each leave a file in the program's temporary folder.
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>

TEST(ProbePasses, Passes)
{
	std::ofstream(mocapi::test::tempPath("passed")) << "x";
	EXPECT_EQ(1 + 1, 2);
}

TEST(ProbeFails, LeavesItsFiles)
{
	std::ofstream(mocapi::test::tempPath("failed")) << "x";
	FAIL() << "planted failure";
}

TEST(ProbeSkips, Skips)
{
	GTEST_SKIP() << "planted skip";
}

class ProbeSetUpFails : public ::testing::Test {
protected:
	static void SetUpTestSuite() { FAIL() << "planted set-up failure"; }
};

TEST_F(ProbeSetUpFails, NeverRunsItsBody)
{
	EXPECT_TRUE(true);
}
