// The libcamera source where no camera exists (the development machine, CI): a clear error.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hal/libcamera_source.hpp"

using namespace mocapi::hal;

TEST(LibcameraHost, NoCameraIsAClearError)
{
	std::string err;
	auto src = makeLibcameraSource("", &err);
#if MOCAPI_HAVE_LIBCAMERA
	ASSERT_TRUE(src) << err;
	FrameFormat got;
	EXPECT_FALSE(src->open(FrameFormat{}, &got, &err));
	EXPECT_NE(err.find("libcamera found no camera"), std::string::npos) << err;
	std::string startErr;
	EXPECT_FALSE(src->start(&startErr));
	EXPECT_NE(startErr.find("start before open"), std::string::npos) << startErr;
	std::vector<std::string> ids{"stale"};
	EXPECT_TRUE(listLibcameraCameras(&ids, &err)) << err;
	EXPECT_TRUE(ids.empty());
	EXPECT_EQ(libcameraBackend().rfind("libcamera ", 0), 0u);
#else
	EXPECT_FALSE(src);
	EXPECT_NE(err.find("built without libcamera"), std::string::npos) << err;
	std::vector<std::string> ids;
	EXPECT_FALSE(listLibcameraCameras(&ids, &err));
#endif
}
