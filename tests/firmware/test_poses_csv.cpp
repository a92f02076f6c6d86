// Fixed-point formatting of the poses CSV and the atomic file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "take/poses_csv.hpp"
#include "tiny_take.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace mocapi;

std::string fixed(int64_t v, int frac, int dec)
{
	std::string s;
	fw::appendFixed(&s, v, frac, dec);
	return s;
}

TEST(PosesCsv, FixedPointFormatting)
{
	EXPECT_EQ(fixed(98304, 16, 2), "1.50");
	EXPECT_EQ(fixed(-98304, 16, 2), "-1.50");
	EXPECT_EQ(fixed(0, 16, 2), "0.00");
	EXPECT_EQ(fixed(1, 16, 2), "0.00");
	EXPECT_EQ(fixed(-1, 16, 2), "0.00");  // no "-0.00"
	EXPECT_EQ(fixed(655, 16, 2), "0.01"); // 0.009995 mm
	EXPECT_EQ(fixed(-655, 16, 2), "-0.01");
	EXPECT_EQ(fixed(327, 16, 2), "0.00"); // 0.00499 mm
	EXPECT_EQ(fixed(328, 16, 2), "0.01"); // 0.00500 mm rounds away from zero
	EXPECT_EQ(fixed(12345 * 65536 + 6554, 16, 2), "12345.10");
	EXPECT_EQ(fixed(INT32_MAX, 16, 2), "32768.00");
	EXPECT_EQ(fixed(INT32_MIN, 16, 2), "-32768.00");
	EXPECT_EQ(fixed(dsp::kOneQ30, 30, 6), "1.000000");
	EXPECT_EQ(fixed(-dsp::kOneQ30, 30, 6), "-1.000000");
	EXPECT_EQ(fixed(759250125, 30, 6), "0.707107"); // round(sqrt(0.5) * 2^30)
	EXPECT_EQ(fixed(7, 0, 0), "7");
	EXPECT_EQ(fixed(-7, 0, 3), "-7.000");
}

TEST(PosesCsv, HeaderAndRow)
{
	const std::string h = fw::posesCsvHeader();
	EXPECT_EQ(h.substr(0, 60), "frame,t_us,l_shoulder_x,l_shoulder_y,l_shoulder_z,l_shoulder");
	EXPECT_NE(h.find(",r_hand_x,r_hand_y,r_hand_z,r_hand_ok,r_hand_err,l_upper_w,l_upper_x,l_upper_y,l_"
			 "upper_z,l_upper_ok,"),
		  std::string::npos);
	EXPECT_EQ(h.substr(h.size() - 28), "r_fore_y,r_fore_z,r_fore_ok\n");
	EXPECT_EQ(std::count(h.begin(), h.end(), ','), 51);

	dsp::PoseFrame p;
	p.frame = 7;
	p.tUs = 1234567890123ull;
	p.markers[0].posMmQ16 = {65536, -32768, 100 << 16};
	p.markers[0].status = dsp::TrackStatus::kMeasured;
	p.markers[0].errMmQ16 = 819200;  // 12.5 mm
	p.markers[1].status = dsp::TrackStatus::kSingleView;
	p.markers[1].posMmQ16 = {-1, 0, 655};
	p.markers[1].errMmQ16 = dsp::kTrustedErrMmQ16 + 65536;  // beyond the trusted error: ok = 0
	p.markers[2].status = dsp::TrackStatus::kSingleView;  // grazing: depth from the track
	p.markers[2].depthFromTrack = true;
	p.markers[3].status = dsp::TrackStatus::kMeasured;
	p.markers[4].status = dsp::TrackStatus::kMeasured;
	p.markers[4].errMmQ16 = dsp::kTrustedErrMmQ16;  // at the bound: still trusted
	p.joints[2].q = {0, dsp::kOneQ30, 0, -dsp::kOneQ30 / 2};
	p.joints[2].status = dsp::TrackStatus::kMeasured;  // r_upper: markers 3 and 4
	p.joints[3].status = dsp::TrackStatus::kPredicted;
	// ok = 1 for markers seen this frame (both views, or one on the bone sphere) whose M_err is
	// within the trusted bound, 0 when the depth came from the track or M_err exceeds it; a
	// joint when both its markers are. M_err follows each marker's ok, -1 when missing.
	std::string row;
	fw::appendPosesCsvRow(&row, p);
	EXPECT_EQ(row,
		  "7,1234567890123,1.00,-0.50,100.00,1,12.50,0.00,0.00,0.01,0,41.00,"
		  "0.00,0.00,0.00,0,0.00,0.00,0.00,0.00,1,0.00,0.00,0.00,0.00,1,40.00,0.00,0.00,0.00,0,-1,"
		  "1.000000,0.000000,0.000000,0.000000,0,1.000000,0.000000,0.000000,0.000000,0,"
		  "0.000000,1.000000,0.000000,-0.500000,1,1.000000,0.000000,0.000000,0.000000,0\n");
}

TEST(AtomicFile, OnlyCommittedFilesAppear)
{
	const std::string path = mocapi::test::tempPath("atomic").string();
	std::string err;
	{
		fw::AtomicFile f;
		ASSERT_TRUE(f.open(path, &err)) << err;
		ASSERT_TRUE(f.write("partial", &err));
		EXPECT_TRUE(std::filesystem::exists(path + ".tmp"));
		EXPECT_FALSE(std::filesystem::exists(path));
	}
	EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
	EXPECT_FALSE(std::filesystem::exists(path));
	{
		fw::AtomicFile f;
		ASSERT_TRUE(f.open(path, &err)) << err;
		ASSERT_TRUE(f.write("complete\n", &err));
		ASSERT_TRUE(f.commit(&err)) << err;
	}
	EXPECT_EQ(test::readFile(path), "complete\n");
	EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
	std::filesystem::remove(path);
	fw::AtomicFile bad;
	EXPECT_FALSE(bad.open("/nonexistent/dir/x.csv", &err));
	EXPECT_NE(err.find("/nonexistent/dir/x.csv.tmp: cannot create"), std::string::npos);
}

} // namespace
