// The mocapi program end to end on tiny generated takes: exit codes, messages, the
// poses CSV contract, determinism, atomic output, raw YUYV input, bench output.
#include <gtest/gtest.h>

#include <unistd.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

#include "take/convert.hpp"
#include "take/poses_csv.hpp"
#include "take/y4m.hpp"
#include "tiny_take.hpp"
#include "support/temp_dir.hpp"
#include "support/mocapi_command.hpp"

namespace {

using namespace mocapi;
namespace fs = std::filesystem;

struct Result {
	int code = -1;
	std::string out, err;
};

std::string tmpDir(const std::string &name)
{
	return test::tempPath("cli_" + name).string();
}

Result mocapi(const std::string &args)
{
	static int n = 0;
	const std::string base = tmpDir("run" + std::to_string(n++));
	const std::string cmd = mocapi::test::mocapiCommand() + " " + args + " >'" + base +
				".out' 2>'" + base + ".err'";
	Result r;
	const int st = std::system(cmd.c_str());
	r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
	r.out = test::readFile(base + ".out");
	r.err = test::readFile(base + ".err");
	fs::remove(base + ".out");
	fs::remove(base + ".err");
	return r;
}

std::vector<std::string> lines(const std::string &s)
{
	std::vector<std::string> v;
	std::istringstream in(s);
	std::string l;
	while (std::getline(in, l))
		v.push_back(l);
	return v;
}

class CliTest : public ::testing::Test {
protected:
	void SetUp() override
	{
		dir_ = tmpDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
		test::writeTinyTake(dir_, opt_);
	}
	void TearDown() override { fs::remove_all(dir_); }
	std::string dir_;
	test::TinyTakeOptions opt_;
};

TEST_F(CliTest, ReplayWritesTheContractCsvAndIsDeterministic)
{
	const Result a = mocapi("replay " + dir_ + " --csv " + dir_ + "/a.csv");
	ASSERT_EQ(a.code, 0) << a.err;
	const Result b = mocapi("replay " + dir_ + " --csv " + dir_ + "/b.csv");
	ASSERT_EQ(b.code, 0) << b.err;
	const std::string csvA = test::readFile(dir_ + "/a.csv"),
			  csvB = test::readFile(dir_ + "/b.csv");
	EXPECT_EQ(csvA, csvB);
	const auto rows = lines(csvA);
	ASSERT_EQ(rows.size(), size_t(opt_.frames) + 1);
	EXPECT_EQ(rows[0] + "\n", fw::posesCsvHeader());
	EXPECT_EQ(rows[0].substr(0, 40), "frame,t_us,l_shoulder_x,l_shoulder_y,l_s");
	int measured = 0;
	for (size_t i = 1; i < rows.size(); ++i) {
		// 2 + 6 * 5 + 4 * 5 = 52 cells; frame index and t = k / 30 s.
		std::vector<std::string> cells;
		std::stringstream ss(rows[i]);
		std::string c;
		while (std::getline(ss, c, ','))
			cells.push_back(c);
		ASSERT_EQ(cells.size(), 52u) << rows[i];
		EXPECT_EQ(cells[0], std::to_string(i - 1));
		EXPECT_EQ(cells[1], std::to_string(((i - 1) * 1000000 + 15) / 30));
		for (int m = 0; m < 6; ++m) {
			measured += cells[size_t(2 + 5 * m + 3)] == "1";
			// M_err: -1 for a missing marker, else a non-negative estimate.
			const std::string &e = cells[size_t(2 + 5 * m + 4)];
			EXPECT_TRUE(e == "-1" || (!e.empty() && e[0] != '-')) << rows[i];
		}
	}
	// The discs are plain and big: the pipeline must measure most of them.
	EXPECT_GT(measured, opt_.frames * 6 / 2) << csvA;
	EXPECT_NE(a.out.find("frames: 12"), std::string::npos) << a.out;
	EXPECT_NE(a.out.find("markers measured: " + std::to_string(measured) + " of 72"),
		  std::string::npos)
	    << a.out;
	EXPECT_NE(a.out.find("reprojection error: mean "), std::string::npos);
	// Piped: no progress bar on stderr.
	EXPECT_EQ(a.err.find('\r'), std::string::npos);
}

TEST_F(CliTest, ReplayDefaultsToTakePosesCsvAndLeavesNoTmp)
{
	const Result r = mocapi("replay " + dir_);
	ASSERT_EQ(r.code, 0) << r.err;
	EXPECT_TRUE(fs::exists(dir_ + "/poses.csv"));
	EXPECT_FALSE(fs::exists(dir_ + "/poses.csv.tmp"));
}

TEST_F(CliTest, TimestampsFilesDriveTheTimeColumn)
{
	opt_.timestamps = true;
	test::writeTinyTake(dir_, opt_);
	const Result r = mocapi("replay " + dir_);
	ASSERT_EQ(r.code, 0) << r.err;
	const auto rows = lines(test::readFile(dir_ + "/poses.csv"));
	ASSERT_EQ(rows.size(), 13u);
	EXPECT_EQ(rows[1].substr(0, 10), "0,1000000,");
	EXPECT_EQ(rows[3].substr(0, 10), "2,1066866,"); // 1e6 + 2 * 33333 + 200 (left.ts)
}

TEST_F(CliTest, TruncatedInputFailsAndKeepsTheOldCsv)
{
	ASSERT_EQ(mocapi("replay " + dir_).code, 0);
	const std::string good = test::readFile(dir_ + "/poses.csv");
	const auto size = fs::file_size(dir_ + "/right.y4m");
	fs::resize_file(dir_ + "/right.y4m", size - 1000);
	const Result r = mocapi("replay " + dir_);
	EXPECT_NE(r.code, 0);
	EXPECT_NE(r.err.find("right.y4m"), std::string::npos) << r.err;
	EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
	EXPECT_EQ(test::readFile(dir_ + "/poses.csv"), good); // not replaced by a partial file
	EXPECT_FALSE(fs::exists(dir_ + "/poses.csv.tmp"));
}

TEST_F(CliTest, FrameCountMismatchIsAnError)
{
	test::TinyTakeOptions shorter = opt_;
	shorter.frames = 7;
	test::writeTinyTake(dir_ + "_short", shorter);
	fs::copy_file(dir_ + "_short/left.y4m", dir_ + "/left.y4m",
		      fs::copy_options::overwrite_existing);
	fs::remove_all(dir_ + "_short");
	const Result r = mocapi("replay " + dir_);
	EXPECT_NE(r.code, 0);
	EXPECT_NE(r.err.find("frame count mismatch"), std::string::npos) << r.err;
	EXPECT_NE(r.err.find("left.y4m has 7 frames"), std::string::npos) << r.err;
	EXPECT_FALSE(fs::exists(dir_ + "/poses.csv"));
	EXPECT_FALSE(fs::exists(dir_ + "/poses.csv.tmp"));
}

TEST_F(CliTest, SizeAndChromaMismatchAreErrors)
{
	test::TinyTakeOptions other = opt_;
	other.width = 322;
	test::writeTinyTake(dir_ + "_o", other);
	fs::copy_file(dir_ + "_o/right.y4m", dir_ + "/right.y4m",
		      fs::copy_options::overwrite_existing);
	Result r = mocapi("replay " + dir_);
	EXPECT_NE(r.code, 0);
	EXPECT_NE(r.err.find("size mismatch"), std::string::npos) << r.err;
	EXPECT_NE(r.err.find("322x240"), std::string::npos) << r.err;

	other = opt_;
	other.chroma420 = true;
	test::writeTinyTake(dir_ + "_o", other);
	fs::copy_file(dir_ + "_o/right.y4m", dir_ + "/right.y4m",
		      fs::copy_options::overwrite_existing);
	fs::remove_all(dir_ + "_o");
	r = mocapi("replay " + dir_);
	EXPECT_NE(r.code, 0);
	EXPECT_NE(r.err.find("chroma mismatch"), std::string::npos) << r.err;
	EXPECT_FALSE(fs::exists(dir_ + "/poses.csv"));
}

TEST_F(CliTest, CorruptAndAbsurdHeadersAreErrorsNotCrashes)
{
	const std::string body = test::readFile(dir_ + "/left.y4m");
	const size_t nl = body.find('\n');
	const struct {
		std::string header, expect;
	} cases[] = {
	    {"YUV4MPEG2 W0 H240 F30:1 C422", "bad width W0"},
	    {"YUV4MPEG2 W1000000000 H240 F30:1 C422", "bad width"},
	    {"YUV4MPEG2 W16384 H16384 F30:1 C422", "absurd frame size"},
	    {"YUV4MPEG2 W99999999999999999999999 H2 C422", "bad width"},
	    {"YUV4MPEG2 W320 F30:1 C422", "header has no height"},
	    {"YUV4MPEG2 W320 H240 F30:1 C444", "unsupported chroma C444"},
	    {"YUV4MPEG2 W320 H240 Fx C422", "bad frame rate"},
	    {"GARBAGE", "not a Y4M file"},
	};
	for (const auto &c : cases) {
		test::writeFile(dir_ + "/left.y4m", c.header + body.substr(nl));
		const Result r = mocapi("replay " + dir_);
		EXPECT_EQ(r.code, 1) << c.header << ": " << r.err;
		EXPECT_NE(r.err.find("left.y4m: " + c.expect), std::string::npos)
		    << c.header << ": " << r.err;
	}
	test::writeFile(dir_ + "/left.y4m", "");
	const Result r = mocapi("replay " + dir_);
	EXPECT_EQ(r.code, 1);
	EXPECT_NE(r.err.find("left.y4m: empty file"), std::string::npos) << r.err;
	EXPECT_FALSE(fs::exists(dir_ + "/poses.csv"));
}

TEST_F(CliTest, ConfigErrorsNameFileLineAndKey)
{
	test::writeFile(dir_ + "/mocapi.conf", test::tinyConfig() + "[tracker]\nmax_ray_gap = 3\n");
	const Result r = mocapi("replay " + dir_);
	EXPECT_EQ(r.code, 1);
	EXPECT_NE(r.err.find("mocapi.conf:21: [tracker] max_ray_gap: unknown key"),
		  std::string::npos)
	    << r.err;
}

TEST_F(CliTest, RawYuyvDumpsGiveTheSameCsvAsTheY4mFiles)
{
	ASSERT_EQ(mocapi("replay " + dir_ + " --csv " + dir_ + "/y4m.csv").code, 0);
	for (const char *view : {"left", "right"}) {
		fw::Y4mReader rd;
		std::string err;
		ASSERT_TRUE(rd.open(dir_ + "/" + view + ".y4m", &err)) << err;
		std::string raw;
		dsp::ImageView v, out;
		std::vector<uint8_t> buf;
		while (rd.next(&v, &err) == fw::FrameReader::Result::kFrame) {
			fw::convertFrame(v, dsp::PixelFormat::kYuyv, &buf, &out);
			raw.append(reinterpret_cast<const char *>(buf.data()), buf.size());
		}
		test::writeFile(dir_ + "/" + view + ".yuyv", raw);
	}
	const Result r =
	    mocapi("replay " + dir_ + " --left " + dir_ + "/left.yuyv --right " + dir_ +
		   "/right.yuyv --size 320x240 --fps 30 --csv " + dir_ + "/raw.csv");
	ASSERT_EQ(r.code, 0) << r.err;
	EXPECT_EQ(test::readFile(dir_ + "/raw.csv"), test::readFile(dir_ + "/y4m.csv"));

	// A dump that is not a whole number of frames.
	fs::resize_file(dir_ + "/right.yuyv", fs::file_size(dir_ + "/right.yuyv") - 7);
	const Result t =
	    mocapi("replay " + dir_ + " --left " + dir_ + "/left.yuyv --right " + dir_ +
		   "/right.yuyv --size 320x240 --fps 30 --csv " + dir_ + "/raw.csv");
	EXPECT_EQ(t.code, 1);
	EXPECT_NE(t.err.find("right.yuyv: frame 11: truncated"), std::string::npos) << t.err;
	// --size without files, and a bad size.
	EXPECT_NE(mocapi("replay " + dir_ + " --size 320x240").code, 0);
	EXPECT_NE(mocapi("replay " + dir_ + " --left a --right b --size 0x240").code, 0);
}

TEST_F(CliTest, ReplayWritingPacketsReportsItsLatency)
{
	const std::string cap = dir_ + "/packets.bin";
	const Result r = mocapi("replay " + dir_ + " --rate max --no-progress --capture " + cap);
	ASSERT_EQ(r.code, 0) << r.err;
	const std::regex line("latency: p50 [0-9]+\\.[0-9] ms, p99 [0-9]+\\.[0-9] ms \\(pair ready to packet written, "
			      "as fast as possible\\)");
	bool found = false;
	for (const std::string &l : lines(r.out))
		found = found || std::regex_match(l, line);
	EXPECT_TRUE(found) << r.out;
	// Without packets there is no latency to report.
	const Result plain = mocapi("replay " + dir_ + " --no-progress");
	ASSERT_EQ(plain.code, 0) << plain.err;
	EXPECT_EQ(plain.out.find("latency:"), std::string::npos) << plain.out;
}

TEST_F(CliTest, BenchPrintsTheFixedLastLineForEveryLayout)
{
	const std::regex last("per-frame: [0-9]+ ns detect, [0-9]+ ns pipeline");
	for (const char *layout : {"yuyv", "i422", "nv12", "i420"}) {
		const Result r = mocapi(std::string("bench ") + dir_ + " --layout " + layout +
					" --frames 4 --seconds 0 --passes 1");
		ASSERT_EQ(r.code, 0) << layout << ": " << r.err;
		const auto ls = lines(r.out);
		ASSERT_FALSE(ls.empty());
		EXPECT_TRUE(std::regex_match(ls.back(), last)) << ls.back();
		EXPECT_NE(r.out.find(std::string("layout ") + layout), std::string::npos);
		// The two-thread pipeline is measured too, and gave the single thread's poses.
		EXPECT_NE(r.out.find("poses identical"), std::string::npos) << r.out;
		EXPECT_NE(r.out.find("state: "), std::string::npos) << r.out;
	}
	// --only detect: no pipeline figure (0) and no two-thread run.
	const Result only = mocapi("bench " + dir_ + " --frames 4 --seconds 0 --passes 1 --only detect");
	ASSERT_EQ(only.code, 0) << only.err;
	EXPECT_NE(only.out.find(" ns detect, 0 ns pipeline"), std::string::npos) << only.out;
	EXPECT_EQ(only.out.find("two threads"), std::string::npos) << only.out;
	const Result bad = mocapi("bench " + dir_ + " --layout rgb");
	EXPECT_NE(bad.code, 0);
	EXPECT_NE(bad.err.find("--layout"), std::string::npos);
}

TEST(Cli, VersionHelpAndUsageErrors)
{
	Result r = mocapi("--version");
	EXPECT_EQ(r.code, 0);
	EXPECT_EQ(r.out.rfind("mocapi ", 0), 0u) << r.out;
	r = mocapi("--help");
	EXPECT_EQ(r.code, 0);
	for (const char *cmd : {"calibrate", "replay", "bench"})
		EXPECT_NE(r.out.find(cmd), std::string::npos) << r.out;
	EXPECT_NE(mocapi("").code, 0);
	EXPECT_NE(mocapi("frobnicate").code, 0);
	r = mocapi("replay /nonexistent/take");
	EXPECT_EQ(r.code, 1);
	EXPECT_NE(r.err.find("/nonexistent/take: cannot open the take directory: No such file"),
		  std::string::npos)
	    << r.err;
}

} // namespace
