// Planted outcomes for tests/support/check_gtest_main.sh: one suite passes, one skips, and one
// fails in SetUpTestSuite (its tests then print "[  SKIPPED ]" although the run failed).
#include <gtest/gtest.h>

TEST(ProbePasses, Passes)
{
	EXPECT_EQ(1 + 1, 2);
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
