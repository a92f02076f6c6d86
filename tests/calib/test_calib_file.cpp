// calib.txt round trip and malformed files; calib_points.csv and y4m parsing; the
// calibrateTake entry on a temporary take folder.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "calib/calib_file.hpp"
#include "calib/calibrate.hpp"
#include "calib/calibrate_cmd.hpp"
#include "take/y4m.hpp"
#include "synth.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"

namespace mocapi::fw {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string &name)
{
	return mocapi::test::freshTempDir("calib_" + name);
}

Calibration sampleCalibration()
{
	const auto rig = test::makeRig(-0.0061234567, 0.000123);
	Calibration c = rig.truth();
	c.cam[0].rmsPx = 0.3141592653589793;
	c.cam[0].looRmsPx = 0.41;
	c.cam[0].points = 24;
	c.cam[1].rmsPx = 0.27;
	c.cam[1].looRmsPx = 1.0 / 3.0;
	c.cam[1].points = 24;
	return c;
}

TEST(CalibFile, RoundTripIsExact)
{
	const Calibration c = sampleCalibration();
	const fs::path dir = tempDir("roundtrip");
	const std::string path = (dir / "calib.txt").string();
	std::string err;
	ASSERT_TRUE(saveCalibration(path, c, &err)) << err;
	EXPECT_FALSE(fs::exists(path + ".tmp"));
	Calibration back;
	ASSERT_TRUE(loadCalibration(path, &back, &err)) << err;
	for (int v = 0; v < 2; ++v) {
		const CalibCamera &a = c.cam[v], &b = back.cam[v];
		EXPECT_EQ(a.name, b.name);
		EXPECT_EQ(a.width, b.width);
		EXPECT_EQ(a.height, b.height);
		for (int i = 0; i < 11; ++i)
			EXPECT_EQ(a.dlt[i], b.dlt[i]) << i;  // %.17g: bit exact
		EXPECT_EQ(a.cx, b.cx);
		EXPECT_EQ(a.cy, b.cy);
		EXPECT_EQ(a.scale, b.scale);
		EXPECT_EQ(a.k1, b.k1);
		EXPECT_EQ(a.k2, b.k2);
		EXPECT_EQ(a.rmsPx, b.rmsPx);
		EXPECT_EQ(a.looRmsPx, b.looRmsPx);
		EXPECT_EQ(a.points, b.points);
	}
	// Saving again over the file replaces it atomically with the same text.
	ASSERT_TRUE(saveCalibration(path, back, &err)) << err;
	std::ifstream in(path);
	std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
	EXPECT_EQ(text, formatCalibration(c));
	EXPECT_EQ(text.rfind("mocapi-calib 1\n", 0), 0u);
	fs::remove_all(dir);
}

TEST(CalibFile, AcceptsCommentsBlankLinesAndAnyFieldOrder)
{
	std::string text = formatCalibration(sampleCalibration());
	// Move "size" after "points" in the left block and add comments.
	const auto a = text.find("size 640 480\n");
	text.erase(a, 13);
	const auto b = text.find("points 24\n");
	text.insert(b + 10, "\n# moved\nsize 640 480\n");
	Calibration c;
	std::string err;
	ASSERT_TRUE(parseCalibration(text, "x.txt", &c, &err)) << err;
	EXPECT_EQ(c.cam[0].width, 640);
}

struct Malformed {
	const char *what;
	std::string from, to;  // replace the first `from` with `to` in a valid file
	const char *expect;    // "x.txt:LINE:" prefix and a phrase
	const char *phrase;
};

TEST(CalibFile, MalformedFilesGiveLineNumberedErrors)
{
	const std::string good = formatCalibration(sampleCalibration());
	// Line numbers in the good file: 1 version, 2 comment, 3 camera left, 4 size, 5 dlt,
	// 6 distortion, 7 rms_px, 8 loo_rms_px, 9 points, 10 camera right, ...
	const Malformed cases[] = {
		{"bad version", "mocapi-calib 1", "mocapi-calib 2", "x.txt:1:", "unsupported calibration version 2"},
		{"not a calib file", "mocapi-calib 1", "hello", "x.txt:1:", "not a mocapi calibration file"},
		{"absurd size", "size 640 480", "size 640 0", "x.txt:4:", "absurd image size"},
		{"short dlt", "dlt ", "dlt 1 ", "x.txt:5:", "needs 11 values"},
		{"bad number", "rms_px ", "rms_px abc", "x.txt:7:", "not a finite number"},
		{"absurd k1", "distortion 319.5 239.5 320 -", "distortion 319.5 239.5 320 -5", "x.txt:6:",
		 "absurd distortion"},
		{"zero scale", "distortion 319.5 239.5 320", "distortion 319.5 239.5 0", "x.txt:6:", "must be positive"},
		{"negative rms", "loo_rms_px ", "loo_rms_px -", "x.txt:8:", "absurd residual"},
		{"unknown keyword", "points 24", "pointz 24", "x.txt:9:", "unknown keyword 'pointz'"},
		{"missing field", "points 24\n", "", "x.txt:9:", "lacks 'points'"},
		{"bad camera", "camera right", "camera middle", "x.txt:10:", "expected 'camera left' or 'camera right'"},
		{"repeated camera", "camera right", "camera left", "x.txt:10:", "appears twice"},
		{"repeated field", "rms_px ", "rms_px 1\nrms_px ", "x.txt:8:", "repeated"},
		{"nan", "loo_rms_px ", "loo_rms_px nan ", "x.txt:8:", "needs 1 values"},
		{"infinite", "rms_px ", "rms_px inf", "x.txt:7:", "not a finite number"},
	};
	for (const auto &m : cases) {
		std::string text = good;
		const auto at = text.find(m.from);
		ASSERT_NE(at, std::string::npos) << m.what;
		text.replace(at, m.from.size(), m.to);
		Calibration c;
		std::string err;
		EXPECT_FALSE(parseCalibration(text, "x.txt", &c, &err)) << m.what;
		EXPECT_EQ(err.rfind(m.expect, 0), 0u) << m.what << ": " << err;
		EXPECT_NE(err.find(m.phrase), std::string::npos) << m.what << ": " << err;
	}
	// Missing right camera, empty file, singular DLT.
	Calibration c;
	std::string err;
	EXPECT_FALSE(parseCalibration(good.substr(0, good.find("camera right")), "x.txt", &c, &err));
	EXPECT_NE(err.find("missing 'camera right'"), std::string::npos) << err;
	EXPECT_FALSE(parseCalibration("# nothing\n", "x.txt", &c, &err));
	EXPECT_NE(err.find("empty"), std::string::npos) << err;
	std::string singular = good;
	const auto d = singular.find("dlt ");
	singular.replace(d, singular.find('\n', d) - d, "dlt 0 0 0 1 0 0 0 1 0 0 0");
	EXPECT_FALSE(parseCalibration(singular, "x.txt", &c, &err));
	EXPECT_EQ(err.rfind("x.txt:3:", 0), 0u) << err;
	EXPECT_NE(err.find("singular DLT"), std::string::npos) << err;
	EXPECT_FALSE(loadCalibration("/nonexistent/calib.txt", &c, &err));
	EXPECT_NE(err.find("cannot open"), std::string::npos);
}

TEST(CalibPoints, ParsesAndReportsLineNumbers)
{
	const fs::path dir = tempDir("points");
	const std::string path = (dir / "calib_points.csv").string();
	mocapi::test::writeFile(path, "x,y,z,left_u,left_v,right_u,right_v\n# comment\n\n1,2,3,4.5,5.5,6,7\r\n-1e2, 0 ,3,4,5,6,7\n");
	std::vector<CalibPoint> pts;
	std::string err;
	ASSERT_TRUE(loadCalibPoints(path, &pts, &err)) << err;
	ASSERT_EQ(pts.size(), 2u);
	EXPECT_EQ(pts[0].line, 4);
	EXPECT_EQ(pts[0].obs[0].u, 4.5);
	EXPECT_EQ(pts[0].obs[1].v, 7.0);
	EXPECT_EQ(pts[1].X[0], -100.0);
	const struct {
		std::string text, expect;
	} bad[] = {
		{"x,y,z,u,v,right_u,right_v\n", ":1: expected header"},
		{"x,y,z,left_u,left_v,right_u,right_v\n1,2,3,4,5,6\n", ":2: expected 7 comma-separated values, got 6"},
		{"x,y,z,left_u,left_v,right_u,right_v\n1,2,3,4,5,6,7\n1,2,zz,4,5,6,7\n", ":3: column 'z': not a finite number"},
		{"x,y,z,left_u,left_v,right_u,right_v\n1,2,3,4,5,6,inf\n", ":2: column 'right_v'"},
		{"x,y,z,left_u,left_v,right_u,right_v\n1,2,3e6,4,5,6,7\n", ":2: column 'z': world coordinate beyond 100 m"},
		{"", ": empty file"},
	};
	for (const auto &b : bad) {
		mocapi::test::writeFile(path, b.text);
		EXPECT_FALSE(loadCalibPoints(path, &pts, &err)) << b.text;
		EXPECT_EQ(err.rfind(path, 0), 0u) << err;
		EXPECT_NE(err.find(b.expect), std::string::npos) << err;
	}
	fs::remove_all(dir);
}

TEST(CalibPoints, ImageSizeFromY4mOrOption)
{
	const fs::path dir = tempDir("y4m");
	CalibrateOptions opt;
	opt.takeDir = dir.string();
	int w = 0, h = 0;
	std::string err;
	EXPECT_FALSE(takeImageSize(opt, &w, &h, &err));
	EXPECT_NE(err.find("--size"), std::string::npos) << err;
	ASSERT_TRUE(parseSize("320x240", &opt.width, &opt.height));
	ASSERT_TRUE(takeImageSize(opt, &w, &h, &err)) << err;
	EXPECT_EQ(w, 320);
	EXPECT_FALSE(parseSize("320by240", &w, &h));
	EXPECT_FALSE(parseSize("x240", &w, &h));
	mocapi::test::writeFile(dir / "left.y4m", std::string("YUV4MPEG2 W640 H480 F20:1 Ip A1:1 C420jpeg\nFRAME\n") + std::string(10, '\0'));
	EXPECT_FALSE(takeImageSize(opt, &w, &h, &err));  // disagrees with --size 320x240
	EXPECT_NE(err.find("disagrees"), std::string::npos) << err;
	opt.width = opt.height = 0;
	ASSERT_TRUE(takeImageSize(opt, &w, &h, &err)) << err;
	EXPECT_EQ(w, 640);
	EXPECT_EQ(h, 480);
	mocapi::test::writeFile(dir / "right.y4m", "YUV4MPEG2 W320 H480\n");
	EXPECT_FALSE(takeImageSize(opt, &w, &h, &err));
	EXPECT_NE(err.find("differs"), std::string::npos) << err;
	mocapi::test::writeFile(dir / "right.y4m", "P5 640 480\n");
	EXPECT_FALSE(takeImageSize(opt, &w, &h, &err));
	EXPECT_NE(err.find("not a YUV4MPEG2"), std::string::npos) << err;
	fs::remove_all(dir);
}

TEST(CalibrateTake, WritesALoadableCalibration)
{
	const fs::path dir = tempDir("take");
	const auto rig = test::makeRig(-0.006, 0.0);
	const auto pts = test::makePoints(rig, 24, 0.3, 3, 800, 600, 400);
	{
		std::FILE *f = std::fopen((dir / "calib_points.csv").c_str(), "w");
		ASSERT_NE(f, nullptr);
		std::fprintf(f, "x,y,z,left_u,left_v,right_u,right_v\n");
		for (const auto &p : pts)
			std::fprintf(f, "%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f\n", p.X[0], p.X[1], p.X[2], p.obs[0].u,
				     p.obs[0].v, p.obs[1].u, p.obs[1].v);
		std::fclose(f);
	}
	mocapi::test::writeFile(dir / "left.y4m", "YUV4MPEG2 W640 H480 F20:1\n");
	CalibrateOptions opt;
	opt.takeDir = dir.string();
	Calibration cal, back;
	std::vector<CalibPoint> read;
	std::string log, err;
	ASSERT_TRUE(calibrateTake(opt, &cal, &read, &log, &err)) << err;
	EXPECT_EQ(read.size(), 24u);
	EXPECT_NE(log.find("image size 640x480"), std::string::npos);
	EXPECT_NE(log.find("leave-one-out"), std::string::npos);
	ASSERT_TRUE(loadCalibration((dir / "calib.txt").string(), &back, &err)) << err;
	for (int v = 0; v < 2; ++v) {
		EXPECT_EQ(back.cam[v].points, 24);
		EXPECT_LT(back.cam[v].rmsPx, 0.6);
		EXPECT_GT(back.cam[v].looRmsPx, back.cam[v].rmsPx);
		EXPECT_EQ(back.cam[v].dlt, cal.cam[v].dlt);
	}
	// A degenerate set fails with the file named and writes nothing.
	fs::remove(dir / "calib.txt");
	mocapi::test::writeFile(dir / "calib_points.csv", "x,y,z,left_u,left_v,right_u,right_v\n1,2,3,4,5,6,7\n");
	EXPECT_FALSE(calibrateTake(opt, &cal, &read, &log, &err));
	EXPECT_NE(err.find("calib_points.csv: need at least 6"), std::string::npos) << err;
	EXPECT_FALSE(fs::exists(dir / "calib.txt"));
	fs::remove_all(dir);
}

// `mocapi ARGS...` as the program parses it: calibrate is a subcommand of one CLI11 parser.
int run(std::vector<std::string> args)
{
	CLI::App app{"mocapi"};
	app.require_subcommand(1);
	CalibrateArgs parsed;
	(void)addCalibrateCommand(&app, &parsed);
	args.insert(args.begin(), "mocapi");
	std::vector<char *> argv;
	for (auto &a : args)
		argv.push_back(a.data());
	try {
		app.parse(static_cast<int>(argv.size()), argv.data());
	} catch (const CLI::ParseError &e) {
		return app.exit(e);
	}
	return runCalibrate(parsed);
}

TEST(CalibrateCmd, ExitCodes)
{
	const fs::path dir = tempDir("cmd");
	const auto rig = test::makeRig();
	const auto pts = test::makePoints(rig, 12, 0.2, 4);
	{
		std::FILE *f = std::fopen((dir / "calib_points.csv").c_str(), "w");
		ASSERT_NE(f, nullptr);
		std::fprintf(f, "x,y,z,left_u,left_v,right_u,right_v\n");
		for (const auto &p : pts)
			std::fprintf(f, "%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f\n", p.X[0], p.X[1], p.X[2], p.obs[0].u,
				     p.obs[0].v, p.obs[1].u, p.obs[1].v);
		std::fclose(f);
	}
	EXPECT_NE(run({"calibrate"}), 0);                                   // TAKE missing
	EXPECT_NE(run({"calibrate", (dir / "nope").string()}), 0);           // not a directory
	EXPECT_NE(run({"calibrate", dir.string()}), 0);                      // size unknown
	EXPECT_NE(run({"calibrate", "--size", "640", dir.string()}), 0);     // bad size
	EXPECT_FALSE(fs::exists(dir / "calib.txt"));
	EXPECT_EQ(run({"calibrate", "--size", "640x480", "--no-distortion", dir.string()}), 0);
	Calibration c;
	std::string err;
	ASSERT_TRUE(loadCalibration((dir / "calib.txt").string(), &c, &err)) << err;
	EXPECT_EQ(c.cam[0].k1, 0.0);
	EXPECT_EQ(c.cam[1].width, 640);
	const std::string other = (dir / "other.txt").string();
	EXPECT_EQ(run({"calibrate", "--size", "640x480", "-o", other, dir.string()}), 0);
	EXPECT_TRUE(loadCalibration(other, &c, &err)) << err;
	// --refine without the take's streams fails cleanly and leaves calib.txt alone.
	const auto before = fs::last_write_time(dir / "calib.txt");
	EXPECT_NE(run({"calibrate", "--refine", "--size", "640x480", dir.string()}), 0);
	EXPECT_EQ(fs::last_write_time(dir / "calib.txt"), before);
	fs::remove_all(dir);
}

} // namespace
} // namespace mocapi::fw
