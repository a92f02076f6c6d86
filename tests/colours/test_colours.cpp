// `mocapi colours TAKE` (firmware/src/colours): on a small hostile take (tools/synth --hostile:
// generic boxes per colour name, backdrop patches in the markers' colours, MJPEG, drift), the
// boxes it writes are tighter than the generic ones and replay reports at least as many visible
// markers with them; mocapi.conf is edited in place keeping the user's comments and other keys;
// the preview PNGs decode and show the backdrop's catch; the backdrop warning names the colour,
// camera and share; bad inputs get a clear message and leave the configuration byte-identical.
#include <gtest/gtest.h>

#include <png.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/replay.hpp"
#include "calib/calibrate.hpp"
#include "colours/colours.hpp"
#include "colours/conf_edit.hpp"
#include "score/score.hpp"
#include "take.hpp"
#include "take/config.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"
#include "support/synth_take.hpp"
#include "support/mocapi_command.hpp"
#include "support/report.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mocapi;

struct CmdResult {
	int code = -1;
	std::string out, err;
};

CmdResult mocapi(const std::string &args)
{
	static int n = 0;
	const std::string base = mocapi::test::tempPath("colours-run-" + std::to_string(n++)).string();
	const std::string cmd =
	    mocapi::test::mocapiCommand() + " " + args + " >'" + base + ".out' 2>'" + base + ".err'";
	CmdResult r;
	const int st = std::system(cmd.c_str());
	r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
	r.out = mocapi::test::readFile(base + ".out");
	r.err = mocapi::test::readFile(base + ".err");
	fs::remove(base + ".out");
	fs::remove(base + ".err");
	return r;
}

bool readPng(const std::string &path, int *w, int *h, std::vector<uint8_t> *px)
{
	png_image im{};
	im.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&im, path.c_str()))
		return false;
	im.format = PNG_FORMAT_RGB;
	*w = int(im.width);
	*h = int(im.height);
	px->resize(PNG_IMAGE_SIZE(im));
	const bool ok = png_image_finish_read(&im, nullptr, px->data(), 0, nullptr) != 0;
	png_image_free(&im);
	return ok;
}

// A user's comments around the synthesizer's generic boxes: they must survive the edit.
std::string withUserComments(const std::string &conf)
{
	std::string s = "# my rig, tuned by hand\n; second comment style\n" + conf;
	const std::string key = "[marker.shoulder]\nhue = 180..230\n";
	const size_t p = s.find(key);
	if (p != std::string::npos)
		s.replace(p, key.size(), "[marker.shoulder]\nhue = 180..230   # light blue, roughly\n");
	return s;
}

dsp::ColourBoxDeg boxOf(const fw::TakeConfig &c, int m)
{
	const fw::HsvRange &h = c.marker[m].hsv;
	return {int(h.hueFrom), int(h.hueTo), int(h.satFrom), int(h.satTo), int(h.valFrom), int(h.valTo)};
}

class Colours : public ::testing::Test {
protected:
	static void SetUpTestSuite()
	{
		base_ = mocapi::test::tempPath("colours").string();
		fs::remove_all(base_);
		synth::SynthOptions so;
		so.outDir = base_ + "/take";
		so.frames = 60;
		so.motion = "spread";
		so.calibPoints = 24;
		so.seed = 401;  // no tuning of `mocapi colours` used this seed
		so.quiet = true;
		so.hostile = synth::hostilePreset();
		so.noise = synth::kHostileNoise;
		so.exposureDrift = synth::kHostileExposureDrift;
		std::string err;
		ASSERT_TRUE(mocapi::test::writeCalibratedTake(so, &err)) << err;
		mocapi::test::writeFile(so.outDir + "/mocapi.conf", withUserComments(mocapi::test::readFile(so.outDir + "/mocapi.conf")));
	}
	static void TearDownTestSuite() { fs::remove_all(base_); }

	// A take directory of its own: the frames hard-linked (never written), the text files copied.
	std::string makeTake(const std::string &name)
	{
		const std::string d = base_ + "/" + name;
		fs::remove_all(d);
		fs::create_directories(d);
		for (const auto &e : fs::directory_iterator(base_ + "/take")) {
			const std::string n = e.path().filename().string();
			if (n.size() > 4 && n.substr(n.size() - 4) == ".y4m")
				fs::create_hard_link(e.path(), d + "/" + n);
			else
				fs::copy_file(e.path(), d + "/" + n);
		}
		return d;
	}

	// Visible markers reported by replay of `dir` with its mocapi.conf, scored against truth.
	static fw::ScoreReport replayScore(const std::string &dir)
	{
		fw::ReplayOptions ro;
		ro.inputs.dir = dir;
		ro.csvPath = dir + "/poses.csv";
		ro.progress = false;
		std::string err;
		std::FILE *devnull = std::fopen("/dev/null", "w");
		const int rc = fw::runReplay(ro, devnull, &err);
		std::fclose(devnull);
		EXPECT_EQ(rc, 0) << err;
		fw::CsvTable truth, poses;
		fw::ScoreReport rep;
		EXPECT_TRUE(truth.load(dir + "/truth.csv", &err)) << err;
		EXPECT_TRUE(poses.load(dir + "/poses.csv", &err)) << err;
		EXPECT_TRUE(fw::scoreTake(truth, poses, fw::ScoreOptions{}, &rep, &err)) << err;
		return rep;
	}

	static std::string base_;
};
std::string Colours::base_;

TEST_F(Colours, WritesTighterBoxesInPlaceThatReplayReportsAtLeastAsManyMarkers)
{
	const std::string generic = makeTake("generic");
	const std::string tuned = makeTake("tuned");
	const std::string before = mocapi::test::readFile(tuned + "/mocapi.conf");
	const CmdResult r = mocapi("colours '" + tuned + "'");
	ASSERT_EQ(r.code, 0) << r.err;
	EXPECT_NE(r.out.find("wrote " + tuned + "/mocapi.conf"), std::string::npos) << r.out;
	const std::string after = mocapi::test::readFile(tuned + "/mocapi.conf");
	ASSERT_NE(after, before);

	// Only the nine box lines changed; comments, other keys and the layout are the user's.
	std::vector<std::string> a, b;
	for (std::istringstream s(before); std::getline(s, b.emplace_back());) {}
	for (std::istringstream s(after); std::getline(s, a.emplace_back());) {}
	ASSERT_EQ(a.size(), b.size());
	int changed = 0;
	for (size_t i = 0; i < a.size(); ++i) {
		if (a[i] == b[i])
			continue;
		++changed;
		const std::string key = b[i].substr(0, b[i].find('='));
		EXPECT_TRUE(key == "hue " || key == "saturation " || key == "value ") << b[i] << " -> " << a[i];
	}
	EXPECT_LE(changed, 9);
	EXPECT_NE(after.find("# my rig, tuned by hand\n; second comment style\n"), std::string::npos);
	EXPECT_NE(after.find("   # light blue, roughly\n"), std::string::npos) << after;

	fw::TakeConfig gc, tc;
	std::string err;
	ASSERT_TRUE(fw::parseTakeConfig(before, "before", &gc, &err)) << err;
	ASSERT_TRUE(fw::parseTakeConfig(after, "after", &tc, &err)) << err;
	for (int m = 0; m < 3; ++m) {
		const double vg = fw::colours::boxVolume(boxOf(gc, m)), vt = fw::colours::boxVolume(boxOf(tc, m));
		EXPECT_LT(vt, vg) << "marker " << m << ": " << fw::colours::boxText(boxOf(tc, m));
		EXPECT_EQ(tc.marker[m].radiusMm, gc.marker[m].radiusMm);
	}
	EXPECT_EQ(tc.leftSign, gc.leftSign);

	const fw::ScoreReport sg = replayScore(generic), st = replayScore(tuned);
	ASSERT_GT(sg.visibleMarkers, 0u);
	ASSERT_EQ(sg.visibleMarkers, st.visibleMarkers);
	mocapi::test::report("visible markers reported: generic boxes %zu of %zu (%.1f %%), mocapi colours %zu "
		    "(%.1f %%); ok=1 beyond 50 mm %zu -> %zu\n",
		    sg.reportedMarkers, sg.visibleMarkers, 100 * sg.reportedShare(), st.reportedMarkers,
		    100 * st.reportedShare(), sg.grossErrors, st.grossErrors);
	EXPECT_GE(st.reportedMarkers, sg.reportedMarkers);

	// The previews: both cameras, the sampled frame beside the empty scene, each box's catch
	// tinted; the backdrop patches are caught, so the empty-scene half has tinted pixels too.
	for (const char *v : {"left", "right"}) {
		int w = 0, h = 0;
		std::vector<uint8_t> px;
		ASSERT_TRUE(readPng(tuned + "/colours-" + std::string(v) + ".png", &w, &h, &px)) << v;
		EXPECT_EQ(w, 2 * 640 + 4);
		EXPECT_EQ(h, 480);
		size_t tinted[2] = {0, 0};
		for (int y = 0; y < h; ++y)
			for (int x = 0; x < w; ++x) {
				const uint8_t *p = &px[(size_t(y) * size_t(w) + size_t(x)) * 3];
				if ((x < 640 || x >= 644) && (p[0] != p[1] || p[1] != p[2]))
					++tinted[x < 640 ? 0 : 1];
			}
		EXPECT_GT(tinted[0], 200u) << v;
		EXPECT_GT(tinted[1], 200u) << v << ": the backdrop's catch is not shown";
	}

	// The backdrop warning: colour, camera and share of the empty scene.
	EXPECT_NE(r.err.find("mocapi: warning: colours: shoulder (light blue): the box catches "),
		  std::string::npos)
	    << r.err;
	EXPECT_NE(r.err.find(" of the left camera's empty scene"), std::string::npos) << r.err;
	EXPECT_NE(r.err.find(" of the right camera's empty scene"), std::string::npos) << r.err;
	EXPECT_NE(r.err.find(" %"), std::string::npos);
}

// The cheaper tests: a short clean take (no marker-coloured backdrop) per test.
class ColoursClean : public ::testing::Test {
protected:
	void SetUp() override
	{
		base_ = mocapi::test::tempPath(std::string("colours-clean-") +
					       ::testing::UnitTest::GetInstance()->current_test_info()->name())
			    .string();
		fs::remove_all(base_);
		synth::SynthOptions so;
		so.outDir = base_ + "/take";
		so.frames = 20;
		so.motion = "spread";
		so.seed = 402;
		so.quiet = true;
		std::string err;
		ASSERT_TRUE(mocapi::test::renderTake(so, &err)) << err;
	}
	void TearDown() override { fs::remove_all(base_); }
	std::string makeTake(const std::string &name)
	{
		const std::string d = base_ + "/" + name;
		fs::create_directories(d);
		for (const auto &e : fs::directory_iterator(base_ + "/take"))
			fs::copy_file(e.path(), d + "/" + e.path().filename().string());
		return d;
	}
	std::string base_;
};

TEST_F(ColoursClean, NoBackdropWarningWithoutMarkerColouredPatches)
{
	const std::string d = base_ + "/take";
	const CmdResult r = mocapi("colours '" + d + "' --no-preview");
	ASSERT_EQ(r.code, 0) << r.err;
	EXPECT_EQ(r.err.find("empty scene"), std::string::npos) << r.err;
	EXPECT_FALSE(fs::exists(d + "/colours-left.png"));
}

TEST_F(ColoursClean, DryRunAndOutLeaveTheConfigAlone)
{
	const std::string d = makeTake("dry");
	const std::string conf = mocapi::test::readFile(d + "/mocapi.conf");
	CmdResult r = mocapi("colours '" + d + "' --dry-run --no-preview --frames 20");
	ASSERT_EQ(r.code, 0) << r.err;
	EXPECT_NE(r.out.find("dry run"), std::string::npos);
	EXPECT_EQ(mocapi::test::readFile(d + "/mocapi.conf"), conf);
	r = mocapi("colours '" + d + "' -o '" + d + "/new.conf' --frames 20");
	ASSERT_EQ(r.code, 0) << r.err;
	EXPECT_EQ(mocapi::test::readFile(d + "/mocapi.conf"), conf);
	fw::TakeConfig c;
	std::string err;
	EXPECT_TRUE(fw::loadTakeConfig(d + "/new.conf", &c, &err)) << err;
	EXPECT_TRUE(fs::exists(d + "/colours-left.png"));
}

TEST_F(ColoursClean, BadInputsGetAClearMessageAndLeaveTheConfigByteIdentical)
{
	struct Case {
		const char *name;
		void (*spoil)(const std::string &dir);
		std::string args;   // after TAKE
		std::string expect; // in stderr
	};
	const std::vector<Case> cases = {
	    {"missing_bg", [](const std::string &d) { fs::remove(d + "/left_bg.y4m"); }, "",
	     "left_bg.y4m"},
	    {"malformed_conf",
	     [](const std::string &d) {
		     std::string c = mocapi::test::readFile(d + "/mocapi.conf");
		     c.replace(c.find("[body]"), 6, "[bodyy]");
		     mocapi::test::writeFile(d + "/mocapi.conf", c);
	     },
	     "", "mocapi.conf:"},
	    {"truncated_frames",
	     [](const std::string &d) {
		     mocapi::test::writeFile(d + "/left.y4m", mocapi::test::readFile(d + "/left.y4m").substr(0, 1000));
	     },
	     "", "left.y4m"},
	    {"out_names_an_input", [](const std::string &) {}, " -o LEFT", "is an input of this run"},
	    {"missing_take", [](const std::string &d) { fs::remove_all(d); }, "", "take directory"},
	};
	for (const Case &c : cases) {
		const std::string d = makeTake(std::string("bad_") + c.name);
		c.spoil(d);
		const bool haveConf = fs::exists(d + "/mocapi.conf");
		const std::string conf = haveConf ? mocapi::test::readFile(d + "/mocapi.conf") : "";
		std::string args = c.args;
		if (args == " -o LEFT")
			args = " -o '" + d + "/left.y4m'";
		const CmdResult r = mocapi("colours '" + d + "'" + args + " --frames 10");
		EXPECT_NE(r.code, 0) << c.name;
		EXPECT_NE(r.err.find("mocapi: "), std::string::npos) << c.name << ": " << r.err;
		EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
		if (haveConf) {
			EXPECT_EQ(mocapi::test::readFile(d + "/mocapi.conf"), conf) << c.name;
		}
		if (fs::exists(d)) {
			EXPECT_FALSE(fs::exists(d + "/colours-left.png")) << c.name;
			for (const auto &e : fs::directory_iterator(d))
				EXPECT_NE(e.path().extension().string(), ".tmp")
				    << c.name << ": temporary left behind: " << e.path();
		}
	}
}

TEST(ColoursConfEdit, KeepsEveryOtherByteAndRefusesMissingKeys)
{
	const std::string text =
	    "; top\r\n[marker.shoulder]\r\nhue=180..230\r\nsaturation = 25..100 ; sat\r\nvalue = 30..100\r\n"
	    "[marker.elbow]\nhue = 300..350\nsaturation = 25..100\nvalue = 30..100\nradius_mm = 24 # r\n"
	    "[marker.hand]\nhue = 35..70\nsaturation = 35..100\nvalue = 35..100\n"
	    "[body]\nleft = +x\nrest = 0,-1,0\n";
	const dsp::ColourBoxDeg boxes[3] = {{185, 221, 40, 75, 34, 100},
					    {350, 10, 38, 76, 39, 100},
					    {36, 68, 49, 100, 46, 100}};
	std::string out, err;
	ASSERT_TRUE(fw::colours::setMarkerBoxes(text, "t.conf", boxes, &out, &err)) << err;
	EXPECT_EQ(out,
		  "; top\r\n[marker.shoulder]\r\nhue= 185..221\r\nsaturation = 40..75 ; sat\r\nvalue = 34..100\r\n"
		  "[marker.elbow]\nhue = 350..10\nsaturation = 38..76\nvalue = 39..100\nradius_mm = 24 # r\n"
		  "[marker.hand]\nhue = 36..68\nsaturation = 49..100\nvalue = 46..100\n"
		  "[body]\nleft = +x\nrest = 0,-1,0\n");
	std::string missing = text;
	missing.erase(missing.find("value = 35..100\n"), 16);
	out = "unchanged";
	EXPECT_FALSE(fw::colours::setMarkerBoxes(missing, "t.conf", boxes, &out, &err));
	EXPECT_NE(err.find("t.conf: [marker.hand] has no value line"), std::string::npos) << err;
	EXPECT_EQ(out, "unchanged");
}

} // namespace
