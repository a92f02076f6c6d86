// collectObservations: the take through the replay pipeline; the observed centroids of
// every marker measured from both views (within 1 px of the drawn disc centre: binary
// discs with 2x-subsampled chroma bias the centroid by up to half a pixel).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "calib/calib_file.hpp"
#include "app/observations.hpp"
#include "tiny_take.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace mocapi;

TEST(Observations, CentroidsOfMeasuredMarkersInBothViews)
{
	const std::string dir = test::tempPath("obs").string();
	test::TinyTakeOptions opt;
	test::writeTinyTake(dir, opt);
	fw::Calibration cal;
	std::string err;
	ASSERT_TRUE(fw::loadCalibration(dir + "/calib.txt", &cal, &err)) << err;
	std::vector<fw::MarkerObservationFrame> frames;
	ASSERT_TRUE(fw::collectObservations(dir, cal, &frames, &err)) << err;
	ASSERT_EQ(frames.size(), size_t(opt.frames));
	int valid = 0;
	for (int k = 0; k < opt.frames; ++k)
		for (int m = 0; m < 6; ++m) {
			if (!frames[size_t(k)].valid[m])
				continue;
			++valid;
			double u, v;
			test::tinyMarkerPixel(opt, 0, k, m, &u, &v);
			EXPECT_NEAR(frames[size_t(k)].left[m].u, u, 1.0)
			    << "frame " << k << " marker " << m;
			EXPECT_NEAR(frames[size_t(k)].left[m].v, v, 1.0)
			    << "frame " << k << " marker " << m;
			test::tinyMarkerPixel(opt, 1, k, m, &u, &v);
			EXPECT_NEAR(frames[size_t(k)].right[m].u, u, 1.0)
			    << "frame " << k << " marker " << m;
			EXPECT_NEAR(frames[size_t(k)].right[m].v, v, 1.0)
			    << "frame " << k << " marker " << m;
		}
	EXPECT_GT(valid, opt.frames * 6 / 2);

	// A broken take is an error, not an empty list.
	std::filesystem::remove(dir + "/right_bg.y4m");
	EXPECT_FALSE(fw::collectObservations(dir, cal, &frames, &err));
	EXPECT_NE(err.find("right_bg.y4m: cannot open"), std::string::npos) << err;
	std::filesystem::remove_all(dir);
}

} // namespace
