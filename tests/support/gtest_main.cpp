// The main() of the test programs that ctest runs one test at a time (mocapi_add_test).
// ctest must tell a skipped test from a failed one without reading gtest's output: a test
// suite whose SetUpTestSuite fails leaves its tests "[  SKIPPED ]" in the output while the run
// fails, and an output regex would report that failure as a skip. So the exit code says it:
// 0 passed, 77 every selected test skipped and nothing failed, anything else failed.
// The program's temporary folder (support/temp_dir.hpp) is removed at the end unless a test
// failed.
#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

int main(int argc, char **argv)
{
	testing::InitGoogleTest(&argc, argv);
	const int rc = RUN_ALL_TESTS();
	const testing::UnitTest &run = *testing::UnitTest::GetInstance();
	mocapi::test::finishTempRoot(rc != 0);
	if (rc == 0 && run.test_to_run_count() > 0 &&
	    run.skipped_test_count() == run.test_to_run_count())
		return 77;
	return rc;
}
