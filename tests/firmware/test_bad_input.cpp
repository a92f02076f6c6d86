// Bad inputs and command lines against the mocapi program: each case must exit as
// specified with a message naming the file and the problem, leave every input byte for byte
// as it was, leave the old outputs untouched when it fails, and leave no temporaries. The
// case list is also the bad-input table of firmware/src/io/README.md (its first message
// fragment is what the table shows, and each case checks that it is printed); the table
// test fails when the README differs (MOCAPI_UPDATE_DOCS=1 rewrites it).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <thread>

#include "calib/calib_file.hpp"
#include "calib/dlt_fit.hpp"
#include "calib/sanity.hpp"
#include "hal/files.hpp"
#include "io/input_file.hpp"
#include "io/output_guard.hpp"
#include "tiny_take.hpp"
#include "support/temp_dir.hpp"
#include "support/mocapi_command.hpp"

namespace {

using namespace mocapi;
namespace fs = std::filesystem;

const std::string kOldPoses = "old poses, must survive a failed run\n";

struct RunResult {
	int code = -1;
	bool signalled = false;
	std::string out, err;
};

// Runs `mocapi ARGS` in cwd (the take is cwd/T), bounded by `timeout` so a hang fails
// the test instead of stalling it.
RunResult runIn(const std::string &cwd, const std::string &args, const std::string &shellPrefix = "")
{
	const std::string cmd = "cd '" + cwd + "' && " + shellPrefix + "timeout 60 " +
				mocapi::test::mocapiCommand() + " " + args + " >.out 2>.err";
	const int st = std::system(cmd.c_str());
	RunResult r;
	r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
	r.out = test::readFile(cwd + "/.out");
	r.err = test::readFile(cwd + "/.err");
	fs::remove(cwd + "/.out");
	fs::remove(cwd + "/.err");
	return r;
}

// Every regular file under dir (relative name -> bytes), and the kind of everything else.
std::map<std::string, std::string> snapshot(const std::string &dir)
{
	std::map<std::string, std::string> m;
	for (const auto &e : fs::recursive_directory_iterator(dir)) {
		const std::string rel = fs::relative(e.path(), dir).string();
		if (e.is_symlink())
			m[rel] = "symlink -> " + fs::read_symlink(e.path()).string();
		else if (e.is_regular_file())
			m[rel] = test::readFile(e.path().string());
		else
			m[rel] = e.is_directory() ? "<dir>" : "<special>";
	}
	return m;
}

std::vector<std::string> temporaries(const std::string &dir)
{
	std::vector<std::string> t;
	for (const auto &e : fs::recursive_directory_iterator(dir)) {
		const std::string n = e.path().filename().string();
		if (n.size() > 4 && n.compare(n.size() - 4, 4, ".tmp") == 0)
			t.push_back(e.path().string());
	}
	return t;
}

// calib_points.csv for the tiny take's cameras: n points spread in depth, world units
// scaled by `unit` (0.001: metres), optionally with the left and right pixel columns swapped.
void writeCalibPoints(const std::string &take, int n, double unit = 1, bool swapViews = false)
{
	fw::Calibration cal;
	std::string err;
	ASSERT_TRUE(fw::loadCalibration(take + "/calib.txt", &cal, &err)) << err;
	std::string s = "x,y,z,left_u,left_v,right_u,right_v\n";
	uint64_t state = 12345;
	auto next = [&] {
		state = state * 6364136223846793005ull + 1442695040888963407ull;
		return double(state >> 11) / double(1ull << 53);
	};
	char buf[256];
	for (int i = 0; i < n; ++i) {
		const double X[3] = {-300 + 600 * next(), -200 + 400 * next(), -300 + 600 * next()};
		fw::Pixel p[2];
		for (int v = 0; v < 2; ++v)
			ASSERT_TRUE(fw::projectUndistorted(cal.cam[v], X, &p[v]));
		const fw::Pixel &a = p[swapViews ? 1 : 0], &b = p[swapViews ? 0 : 1];
		std::snprintf(buf, sizeof(buf), "%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f\n", X[0] * unit,
			      X[1] * unit, X[2] * unit, a.u, a.v, b.u, b.v);
		s += buf;
	}
	test::writeFile(take + "/calib_points.csv", s);
}

std::string replaceAll(std::string s, const std::string &from, const std::string &to)
{
	for (size_t k = 0; (k = s.find(from, k)) != std::string::npos; k += to.size())
		s.replace(k, from.size(), to);
	return s;
}

enum class Expect { kError, kWarning };

struct Case {
	const char *kind;	 // the table's first column
	const char *args;	 // the command line after `mocapi`; the take is T
	std::function<void(const std::string &take)> setup;
	Expect expect;
	std::vector<std::string> needles; // all must appear in the output (stderr + stdout)
	// Files the command may change (its outputs, on success); everything else must stay.
	std::vector<std::string> mayChange = {};
};

void swapCameraLabels(const std::string &take)
{
	std::string c = test::readFile(take + "/calib.txt");
	c = replaceAll(c, "camera left", "camera @@");
	c = replaceAll(c, "camera right", "camera left");
	c = replaceAll(c, "camera @@", "camera right");
	test::writeFile(take + "/calib.txt", c);
}

void headerOnly(const std::string &take)
{
	for (const char *v : {"left", "right"}) {
		const std::string p = take + "/" + v + ".y4m";
		const std::string y = test::readFile(p);
		test::writeFile(p, y.substr(0, y.find('\n') + 1));
	}
	test::writeFile(take + "/truth.csv", "frame,t_us\n0,0\n1,33333\n");
}

const std::vector<Case> &cases()
{
	static const std::vector<Case> c = {
	    // Outputs that would destroy an input.
	    {"`--csv` names the left video", "replay T --csv T/left.y4m", nullptr, Expect::kError,
	     {"--csv T/left.y4m: is an input of this run"}},
	    {"`--csv` names the calibration", "replay T --csv T/calib.txt", nullptr, Expect::kError,
	     {"--csv T/calib.txt: is an input of this run"}},
	    {"`--csv` names the config", "replay T --csv T/mocapi.conf", nullptr, Expect::kError,
	     {"--csv T/mocapi.conf: is an input of this run"}},
	    {"`--csv` names the ground truth", "replay T --csv T/truth.csv",
	     [](const std::string &t) { test::writeFile(t + "/truth.csv", "frame,t_us\n"); },
	     Expect::kError, {"--csv T/truth.csv: is an input of this run"}},
	    {"`--trace` names the left video", "replay T --trace T/left.y4m", nullptr,
	     Expect::kError, {"--trace T/left.y4m: is an input of this run"}},
	    {"`--capture` names the right video", "replay T --rate max --capture T/right.y4m", nullptr,
	     Expect::kError, {"--capture T/right.y4m: is an input of this run"}},
	    {"`decode --capture` names the file it decodes", "decode T/calib.txt --capture T/calib.txt",
	     nullptr, Expect::kError, {"--capture: T/calib.txt is the input of this run"}},
	    {"`--plot` names the calibration", "replay T --plot T/calib.txt", nullptr,
	     Expect::kError, {"--plot T/calib.txt: is an input of this run"}},
	    {"`-o` names calibrate's own input", "calibrate T -o T/calib_points.csv",
	     [](const std::string &t) { writeCalibPoints(t, 30); }, Expect::kError,
	     {"-o T/calib_points.csv: is an input of this run"}},
	    {"`-o` names the left video", "calibrate T -o T/left.y4m",
	     [](const std::string &t) { writeCalibPoints(t, 30); }, Expect::kError,
	     {"-o T/left.y4m: is an input of this run"}},
	    {"`--csv` is a symlink to an input", "replay T --csv T/link.csv",
	     [](const std::string &t) { fs::create_symlink("calib.txt", t + "/link.csv"); },
	     Expect::kError, {"--csv T/link.csv: is an input of this run"}},
	    {"`--csv` is a hard link to an input", "replay T --csv T/hard.csv",
	     [](const std::string &t) { fs::create_hard_link(t + "/mocapi.conf", t + "/hard.csv"); },
	     Expect::kError, {"--csv T/hard.csv: is an input of this run"}},
	    {"`--csv` names a FIFO (as it would a device node)", "replay T --csv T/fifo",
	     [](const std::string &t) { ASSERT_EQ(::mkfifo((t + "/fifo").c_str(), 0600), 0); },
	     Expect::kError, {"--csv T/fifo: is a FIFO (named pipe), not a regular file"}},
	    {"`--csv` names a directory", "replay T --csv T/sub",
	     [](const std::string &t) { fs::create_directory(t + "/sub"); }, Expect::kError,
	     {"--csv T/sub: is a directory, not a regular file"}},
	    {"`--csv` and `--trace` name the same file", "replay T --csv T/x.txt --trace T/x.txt",
	     nullptr, Expect::kError, {"--trace T/x.txt: named twice as an output"}},
	    // Failed runs must leave the old outputs.
	    {"`--plot` in a directory that does not exist", "replay T --plot /nonexistent/dir/p.svg",
	     nullptr, Expect::kError,
	     {"--plot /nonexistent/dir/p.svg: cannot create: directory /nonexistent/dir does not exist"}},
	    {"corrupt truth.csv", "replay T",
	     [](const std::string &t) { test::writeFile(t + "/truth.csv", "frame,t_us\nx,0\n"); },
	     Expect::kError, {"T/truth.csv:2: not a number"}},
	    {"videos with a header and no frames", "replay T", headerOnly, Expect::kError,
	     {"T/left.y4m and T/right.y4m hold no frames"}},
	    // Hangs and memory.
	    {"a FIFO in place of left.y4m", "replay T",
	     [](const std::string &t) {
		     fs::remove(t + "/left.y4m");
		     ASSERT_EQ(::mkfifo((t + "/left.y4m").c_str(), 0600), 0);
	     },
	     Expect::kError, {"T/left.y4m: is a FIFO (named pipe), not a regular file"}},
	    {"headers claiming 8192x8192 on small files", "replay T",
	     [](const std::string &t) {
		     for (const char *v : {"left", "right"}) {
			     const std::string p = t + "/" + v + ".y4m";
			     const std::string y = test::readFile(p);
			     test::writeFile(p, test::y4mHeader(8192, 8192, "422") + y.substr(y.find('\n') + 1));
		     }
	     },
	     Expect::kError, {"T/left.y4m: the header says 8192x8192", "truncated, or the header is wrong"}},
	    // Messages.
	    {"unknown command", "frobnicate T", nullptr, Expect::kError,
	     {"unknown command 'frobnicate'", "replay"}},
	    {"`--overlay-every 0`", "replay T --overlay-every 0", nullptr, Expect::kError,
	     {"--overlay-every: Value 0 not in range 1 to 1000000"}},
	    {"a directory in place of mocapi.conf", "replay T",
	     [](const std::string &t) {
		     fs::remove(t + "/mocapi.conf");
		     fs::create_directory(t + "/mocapi.conf");
	     },
	     Expect::kError, {"T/mocapi.conf: is a directory, not a regular file"}},
	    {"a directory in place of calib.txt", "replay T",
	     [](const std::string &t) {
		     fs::remove(t + "/calib.txt");
		     fs::create_directory(t + "/calib.txt");
	     },
	     Expect::kError, {"T/calib.txt: is a directory, not a regular file"}},
	    {"a directory in place of left.y4m", "replay T",
	     [](const std::string &t) {
		     fs::remove(t + "/left.y4m");
		     fs::create_directory(t + "/left.y4m");
	     },
	     Expect::kError, {"T/left.y4m: is a directory, not a regular file"}},
	    {"mocapi.conf saved with a UTF-8 byte-order mark", "replay T",
	     [](const std::string &t) {
		     test::writeFile(t + "/mocapi.conf", "\xEF\xBB\xBF" + test::tinyConfig());
	     },
	     Expect::kError, {"T/mocapi.conf: starts with a UTF-8 byte-order mark"}},
	    {"a NUL byte in calib.txt", "replay T",
	     [](const std::string &t) {
		     std::string text = test::readFile(t + "/calib.txt");
		     text.insert(text.find('\n') + 3, 1, '\0');
		     test::writeFile(t + "/calib.txt", text);
	     },
	     Expect::kError, {"T/calib.txt:2: NUL byte at column 3"}},
	    {"a 1 MB value in mocapi.conf", "replay T",
	     [](const std::string &t) {
		     test::writeFile(t + "/mocapi.conf",
				     "[detect]\nmin_area = " + std::string(1 << 20, '7') + "\n");
	     },
	     Expect::kError, {"T/mocapi.conf:2: [detect] min_area: '7777", "...' (1048576 bytes) is not an integer"}},
	    {"terminal escapes in mocapi.conf", "replay T",
	     [](const std::string &t) {
		     test::writeFile(t + "/mocapi.conf", "[detect]\nmin_area = \x1b[31mred\x07\n");
	     },
	     Expect::kError, {"T/mocapi.conf:2: [detect] min_area: '\\x1b[31mred\\x07' is not an integer"}},
	    {"a TAKE that does not exist", "replay T/nope", nullptr, Expect::kError,
	     {"T/nope: cannot open the take directory: No such file or directory"}},
	    // Accepted with a warning.
	    {"calib.txt with the camera labels swapped", "replay T", swapCameraLabels,
	     Expect::kWarning, {"warning: T/calib.txt: camera 'left' sits to the right of camera 'right'"},
	     {"poses.csv"}},
	    {"`--right` the same file as the left view", "replay T --right T/left.y4m", nullptr,
	     Expect::kWarning, {"warning: T/left.y4m: the right view is the same file as the left"},
	     {"poses.csv"}},
	    {"calibration points in metres", "calibrate T --no-distortion",
	     [](const std::string &t) { writeCalibPoints(t, 30, 0.001); }, Expect::kWarning,
	     {"warning: T/calib_points.csv: the points span only", "are these metres?"},
	     {"calib.txt"}},
	    {"calib_points.csv with the left/right pixel columns swapped",
	     "calibrate T --no-distortion", [](const std::string &t) { writeCalibPoints(t, 30, 1, true); },
	     Expect::kWarning,
	     {"warning: T/calib_points.csv: camera 'left' sits to the right of camera 'right'"},
	     {"calib.txt"}},
	};
	return c;
}

std::string caseDir(size_t k)
{
	return test::tempPath("bad_" + std::to_string(k)).string();
}

std::string joined(const std::vector<std::string> &parts)
{
	std::string s;
	for (const std::string &p : parts)
		s += (s.empty() ? "" : " ... ") + p;
	return s;
}

std::string tableCell(std::string s)
{
	s = replaceAll(s, "|", "\\|");
	if (s.size() > 300)
		s = s.substr(0, 300) + "...";
	return s;
}

class BadInput : public ::testing::TestWithParam<size_t> {};

TEST_P(BadInput, NamesTheProblemAndHurtsNothing)
{
	const size_t k = GetParam();
	const Case &c = cases()[k];
	const std::string cwd = caseDir(k), take = cwd + "/T";
	fs::remove_all(cwd);
	fs::create_directories(cwd);
	test::writeTinyTake(take);
	test::writeFile(take + "/poses.csv", kOldPoses);
	if (c.setup)
		c.setup(take);
	if (::testing::Test::HasFatalFailure())
		return;
	const auto before = snapshot(take);
	const RunResult r = runIn(cwd, c.args);
	const std::string all = r.err + r.out;
	if (c.expect == Expect::kError)
		EXPECT_NE(r.code, 0) << all;
	else
		EXPECT_EQ(r.code, 0) << all;
	for (const std::string &n : c.needles)
		EXPECT_NE(all.find(n), std::string::npos) << "expected '" << n << "' in:\n" << all;
	const auto after = snapshot(take);
	for (const auto &[name, bytes] : before) {
		if (std::find(c.mayChange.begin(), c.mayChange.end(), name) != c.mayChange.end())
			continue;
		const auto it = after.find(name);
		ASSERT_NE(it, after.end()) << name << " disappeared";
		EXPECT_TRUE(it->second == bytes) << name << " changed";
	}
	for (const auto &[name, bytes] : after)
		EXPECT_TRUE(before.count(name) ||
			    std::find(c.mayChange.begin(), c.mayChange.end(), name) != c.mayChange.end())
		    << name << " appeared";
	const auto tmps = temporaries(take);
	EXPECT_TRUE(tmps.empty()) << tmps[0];
	if (c.expect == Expect::kError) {
		EXPECT_EQ(test::readFile(take + "/poses.csv"), kOldPoses);
	}
	fs::remove_all(cwd);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::Range(size_t(0), cases().size()));

// The README's table is the case list: kind, command, result, the message each case checks.
TEST(BadInputTable, ReadmeMatchesTheCases)
{
	std::string table =
	    "| bad input | command | result | message (checked by the test) |\n|---|---|---|---|\n";
	for (const Case &c : cases())
		table += "| " + tableCell(c.kind) + " | `mocapi " + tableCell(c.args) + "` | " +
			 (c.expect == Expect::kError ? "error, exit != 0" : "warning, exit 0") + " | `" +
			 tableCell(joined(c.needles)) + "` |\n";
	const std::string path = std::string(MOCAPI_SOURCE_DIR) + "/firmware/src/io/README.md";
	std::string doc = test::readFile(path);
	const std::string begin = "<!-- bad-input-table: generated by tests/firmware/test_bad_input.cpp -->\n";
	const std::string end = "<!-- end of bad-input-table -->";
	const size_t b = doc.find(begin), e = doc.find(end);
	ASSERT_NE(b, std::string::npos) << path;
	ASSERT_NE(e, std::string::npos) << path;
	const std::string current = doc.substr(b + begin.size(), e - b - begin.size());
	if (current != table && std::getenv("MOCAPI_UPDATE_DOCS")) {
		doc.replace(b + begin.size(), e - b - begin.size(), table);
		test::writeFile(path, doc);
		return;
	}
	EXPECT_EQ(current, table) << "update with MOCAPI_UPDATE_DOCS=1 ctest -R BadInput";
}

class Reliability : public ::testing::Test {
protected:
	void SetUp() override
	{
		cwd_ = caseDir(1000 + counter_++);
		take_ = cwd_ + "/T";
		fs::remove_all(cwd_);
		fs::create_directories(cwd_);
	}
	void TearDown() override { fs::remove_all(cwd_); }
	std::string cwd_, take_;
	static inline int counter_ = 0;
};

TEST_F(Reliability, TheTinyRigIsNotReportedSwapped)
{
	test::writeTinyTake(take_);
	fw::Calibration cal;
	std::string err;
	ASSERT_TRUE(fw::loadCalibration(take_ + "/calib.txt", &cal, &err)) << err;
	EXPECT_EQ(fw::cameraOrder(cal), 1);
	std::swap(cal.cam[0], cal.cam[1]);
	EXPECT_EQ(fw::cameraOrder(cal), -1);
	const RunResult r = runIn(cwd_, "replay T --no-progress");
	EXPECT_EQ(r.code, 0) << r.err;
	EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

// A header claiming 8192x8192 must be refused before 2 x 128 MiB of frame buffers exist:
// under a 400 MB address-space limit the run still ends with the message, not a bad_alloc.
TEST_F(Reliability, HugeHeadersAllocateNothingBeforeTheCheck)
{
#ifdef MOCAPI_RUN_PREFIX
	GTEST_SKIP() << "under qemu-user the address-space limit bounds the emulator, not mocapi; "
			"the host run checks this";
#endif
	test::writeTinyTake(take_);
	for (const char *v : {"left", "right"})
		test::writeFile(take_ + "/" + v + ".y4m",
				test::y4mHeader(8192, 8192, "422") + std::string(12 << 20, '\x10'));
#if defined(__SANITIZE_ADDRESS__)
	// AddressSanitizer reserves terabytes of shadow address space, so no address-space limit
	// can hold it: under the asan preset the message is checked, the limit in the plain build.
	const char *limit = "";
#else
	const char *limit = "ulimit -v 400000 && ";
#endif
	const RunResult r = runIn(cwd_, "replay T", limit);
	EXPECT_EQ(r.code, 1) << r.err;
	EXPECT_NE(r.err.find("T/left.y4m: the header says 8192x8192"), std::string::npos) << r.err;
}

// SIGINT/SIGTERM in the middle of a run: the temporaries go, the old outputs stay.
TEST_F(Reliability, InterruptedRunLeavesNoTemporaries)
{
	test::TinyTakeOptions o;
	o.frames = 400;
	test::writeTinyTake(take_, o);
	test::writeFile(take_ + "/poses.csv", kOldPoses);
	int interrupted = 0;
	for (int sig : {SIGINT, SIGTERM}) {
		const pid_t pid = ::fork();
		ASSERT_GE(pid, 0);
		if (pid == 0) {
			if (::chdir(cwd_.c_str()) != 0)
				::_exit(126);
#ifdef MOCAPI_RUN_PREFIX
			// Cross builds: exec keeps the pid, so the signal reaches the emulator, which
			// delivers it to the ARM mocapi.
			const std::string cmd = std::string("exec ") + MOCAPI_RUN_PREFIX + " '" + MOCAPI_BIN +
						"' replay T --no-progress --trace T/trace.txt";
			::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char *>(nullptr));
#else
			::execl(MOCAPI_BIN, MOCAPI_BIN, "replay", "T", "--no-progress", "--trace",
				"T/trace.txt", static_cast<char *>(nullptr));
#endif
			::_exit(127);
		}
		// Wait until the run's temporaries exist, then stop it.
		bool seen = false;
		for (int i = 0; i < 2000 && !seen; ++i) {
			seen = temporaries(take_).size() >= 2;
			if (!seen)
				std::this_thread::sleep_for(std::chrono::milliseconds(2));
		}
		ASSERT_TRUE(seen) << "no temporaries appeared";
		::kill(pid, sig);
		int st = 0;
		ASSERT_EQ(::waitpid(pid, &st, 0), pid);
		if (WIFEXITED(st)) {
			// Finished before the signal: a correct, complete run.
			EXPECT_EQ(WEXITSTATUS(st), 0);
			test::writeFile(take_ + "/poses.csv", kOldPoses);
			fs::remove(take_ + "/trace.txt");
			continue;
		}
		++interrupted;
		EXPECT_TRUE(WIFSIGNALED(st));
		EXPECT_EQ(WTERMSIG(st), sig);
		const auto tmps = temporaries(take_);
		EXPECT_TRUE(tmps.empty()) << tmps[0];
		EXPECT_EQ(test::readFile(take_ + "/poses.csv"), kOldPoses);
		EXPECT_FALSE(fs::exists(take_ + "/trace.txt"));
	}
	// The temporaries exist from before the background is learnt, so the signal lands
	// mid-run: at least one of the two runs must have been stopped by it.
	EXPECT_GT(interrupted, 0);
}

// calibrate is linear in the points: 10000 finish in seconds (a quadratic leave-one-out
// took 15 s for 1000 and never finished 10000 in a minute).
TEST_F(Reliability, CalibrateTenThousandPointsInSeconds)
{
	test::writeTinyTake(take_);
	writeCalibPoints(take_, 10000);
	fs::remove(take_ + "/calib.txt");
	const auto t0 = std::chrono::steady_clock::now();
	const RunResult r = runIn(cwd_, "calibrate T");
	const double s =
	    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	EXPECT_EQ(r.code, 0) << r.err;
	EXPECT_NE(r.out.find("10000 calibration points"), std::string::npos);
	EXPECT_NE(r.out.find(std::to_string(fw::kCrossFolds) + "-fold cross-validated rms"),
		  std::string::npos)
	    << r.out.substr(r.out.size() > 2000 ? r.out.size() - 2000 : 0);
#ifdef MOCAPI_RUN_PREFIX
	EXPECT_LT(s, 300.0); // qemu-user runs the ARM code 10-30x slower than the host
#else
	EXPECT_LT(s, 20.0);
#endif
}

// The duplicate check finds the same first pair as a pairwise scan would.
TEST(CalibPointSet, DuplicateNamedLikeAPairwiseScan)
{
	std::vector<fw::CalibPoint> pts;
	for (int i = 0; i < 3000; ++i) {
		fw::CalibPoint p;
		p.X[0] = (i % 17) * 40.0;
		p.X[1] = (i / 17 % 13) * 35.0 + i * 1e-3;
		p.X[2] = double(i);
		p.line = i + 2;
		pts.push_back(p);
	}
	pts[2500].X[0] = pts[700].X[0] + 0.004;
	pts[2500].X[1] = pts[700].X[1];
	pts[2500].X[2] = pts[700].X[2];
	pts[2900] = pts[100];
	pts[2900].line = 2902;
	std::string err;
	EXPECT_FALSE(fw::checkPointSet(pts, &err));
	EXPECT_NE(err.find("line 102"), std::string::npos) << err;
	EXPECT_NE(err.find("line 2902"), std::string::npos) << err;
}

} // namespace

namespace {

TEST(Printable, EscapesControlBytesAndCutsLongQuotedValues)
{
	EXPECT_EQ(fw::printable("a: 'x\x1b[1m\x07y' bad"), "a: 'x\\x1b[1m\\x07y' bad");
	EXPECT_EQ(fw::printable(std::string("nul '\0' here", 12)), "nul '\\x00' here");
	EXPECT_EQ(fw::printable("caf\xC3\xA9 \xFF"), "caf\xC3\xA9 \\xff"); // UTF-8 kept, stray byte escaped
	const std::string cut = fw::printable("v '" + std::string(5000, 'a') + "' is bad");
	EXPECT_EQ(cut, "v '" + std::string(fw::kMaxQuoted, 'a') + "...' (5000 bytes) is bad");
	EXPECT_LE(fw::printable(std::string(100000, 'b')).size(), fw::kMaxMessage + 20);
}

TEST(RunOutputs, CommitReplacesDiscardKeepsAndNoTemporaryOutlivesEither)
{
	const std::string dir = caseDir(2000);
	fs::remove_all(dir);
	fs::create_directories(dir);
	test::writeFile(dir + "/in.txt", "input");
	test::writeFile(dir + "/out.txt", "old");
	{
		fw::RunOutputs outs;
		outs.protect(dir + "/in.txt");
		std::string err, tmp;
		EXPECT_FALSE(outs.add(dir + "/in.txt", &tmp, &err));
		EXPECT_NE(err.find("is an input of this run"), std::string::npos) << err;
		std::FILE *f = outs.openFile(dir + "/out.txt", &err);
		ASSERT_NE(f, nullptr) << err;
		std::fputs("new", f);
		EXPECT_EQ(hal::pendingTemps(), 1);
		// Destroyed without commit: the old output stays, the temporary goes.
	}
	EXPECT_EQ(test::readFile(dir + "/out.txt"), "old");
	EXPECT_EQ(hal::pendingTemps(), 0);
	EXPECT_TRUE(temporaries(dir).empty());
	{
		fw::RunOutputs outs;
		std::string err;
		std::FILE *f = outs.openFile(dir + "/out.txt", &err);
		ASSERT_NE(f, nullptr) << err;
		std::fputs("new", f);
		EXPECT_EQ(test::readFile(dir + "/out.txt"), "old"); // nothing visible before commit
		ASSERT_TRUE(outs.commit(&err)) << err;
	}
	EXPECT_EQ(test::readFile(dir + "/out.txt"), "new");
	EXPECT_EQ(hal::pendingTemps(), 0);
	EXPECT_TRUE(temporaries(dir).empty());
	fs::remove_all(dir);
}

} // namespace
