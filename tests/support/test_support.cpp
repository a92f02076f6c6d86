// tests/support: the shared helpers do what their headers say.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "support/colour.hpp"
#include "support/look_at.hpp"
#include "support/process.hpp"
#include "support/pty.hpp"
#include "support/temp_dir.hpp"
#include "support/thread_allocs.hpp"

namespace {

using namespace mocapi::test;
namespace fs = std::filesystem;

TEST(Support, PtyCarriesBytesBothWaysAndTheRawReaderDoesNotBlock)
{
	Pty pty;
	ASSERT_TRUE(pty.open(true));
	ASSERT_EQ(pty.name.rfind("/dev/pts/", 0), 0u) << pty.name;
	char buf[16];
	EXPECT_LT(::read(pty.master, buf, sizeof(buf)), 0);  // nothing yet: no wait
	ASSERT_EQ(::write(pty.slave, "a\nb\0c", 5), 5);
	ssize_t n = -1;
	for (int i = 0; i < 200 && n < 0; ++i) {
		n = ::read(pty.master, buf, sizeof(buf));
		if (n < 0)
			::usleep(5000);
	}
	ASSERT_EQ(n, 5);
	EXPECT_EQ(std::string(buf, 5), std::string("a\nb\0c", 5));  // raw: no CR added
	pty.close();
	EXPECT_EQ(pty.master, -1);
	EXPECT_TRUE(pty.name.empty());
}

TEST(Support, ThreadAllocationsCountsThisThreadsNewOnly)
{
	const long before = threadAllocations();
	auto *p = new int(3);
	EXPECT_EQ(threadAllocations(), before + 1);
	delete p;
	long other = -1;
	std::thread t([&] {  // its own count starts at its start
		const long b = threadAllocations();
		std::vector<int> v(100);
		other = threadAllocations() - b;
	});
	t.join();
	EXPECT_EQ(other, 1);  // the other thread's vector, counted there
}

TEST(Support, RunShellGivesTheExitStatusAndSeesTheExtraEnvironment)
{
	EXPECT_EQ(runShell("exit 0", 10), 0);
	EXPECT_EQ(runShell("exit 7", 10), 7);
	EXPECT_EQ(runShell("kill -9 $$", 10), -1);
	const pid_t pid = spawnShell("test \"$MOCAPI_SUPPORT_X\" = yes", {"MOCAPI_SUPPORT_X=yes"});
	ASSERT_GT(pid, 0);
	EXPECT_EQ(waitExit(pid, 10), 0);
}

TEST(Support, WaitExitKillsAChildPastItsDeadline)
{
	const pid_t pid = spawnShell("exec sleep 30");
	ASSERT_GT(pid, 0);
	const auto t0 = std::chrono::steady_clock::now();
	EXPECT_EQ(waitExit(pid, 1), -1);
	EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

TEST(Support, TempPathsAreNamedPerProcessAndFreshDirsStartEmpty)
{
	const fs::path p = tempPath("support");
	EXPECT_EQ(p.parent_path(), tempRoot());
	EXPECT_EQ(tempRoot().parent_path(), fs::temp_directory_path());
	EXPECT_EQ(tempRoot().filename().string(), "mocapi_" + std::to_string(::getpid()));
	EXPECT_EQ(p.filename().string(), "support");
	fs::create_directories(p);
	std::ofstream(p / "old") << "x";
	const fs::path d = freshTempDir("support");
	EXPECT_EQ(d, p);
	EXPECT_TRUE(fs::is_directory(d));
	EXPECT_TRUE(fs::is_empty(d));
	fs::remove_all(d);
}

TEST(Support, Bt601LimitedRangeOfGreysAndPrimaries)
{
	double y, u, v;
	bt601Yuv(255, 255, 255, &y, &u, &v);
	EXPECT_NEAR(y, 235, 1e-9);
	EXPECT_NEAR(u, 128, 1e-9);
	EXPECT_NEAR(v, 128, 1e-9);
	bt601Yuv(0, 0, 0, &y, &u, &v);
	EXPECT_NEAR(y, 16, 1e-9);
	EXPECT_NEAR(u, 128, 1e-9);
	EXPECT_NEAR(v, 128, 1e-9);
	bt601Yuv(0, 0, 255, &y, &u, &v); // blue: U at its top
	EXPECT_NEAR(y, 16 + 219 * 0.114, 1e-9);
	EXPECT_NEAR(u, 240, 1e-9);
	bt601Yuv(255, 0, 0, &y, &u, &v); // red: V at its top
	EXPECT_NEAR(y, 16 + 219 * 0.299, 1e-9);
	EXPECT_NEAR(v, 240, 1e-9);
}

// Projects X with the DLT of calib_model.hpp.
void project(const double dlt[11], const double X[3], double *u, double *v)
{
	const double w = dlt[8] * X[0] + dlt[9] * X[1] + dlt[10] * X[2] + 1;
	*u = (dlt[0] * X[0] + dlt[1] * X[1] + dlt[2] * X[2] + dlt[3]) / w;
	*v = (dlt[4] * X[0] + dlt[5] * X[1] + dlt[6] * X[2] + dlt[7]) / w;
}

TEST(Support, LookAtPutsTheTargetAtThePrincipalPointWithUpAtTheTop)
{
	const double eye[3] = {300, 200, -2000}, target[3] = {10, -20, 30}, up[3] = {0, 1, 0};
	double R[3][3], dlt[11];
	lookAtRotation(eye, target, up, R);
	for (int i = 0; i < 3; ++i)
		for (int j = 0; j < 3; ++j) {
			const double d = R[i][0] * R[j][0] + R[i][1] * R[j][1] + R[i][2] * R[j][2];
			EXPECT_NEAR(d, i == j ? 1.0 : 0.0, 1e-12) << i << " " << j;
		}
	pinholeDlt(550, 319.5, 239.5, R, eye, dlt);
	double u, v;
	project(dlt, target, &u, &v);
	EXPECT_NEAR(u, 319.5, 1e-9);
	EXPECT_NEAR(v, 239.5, 1e-9);
	const double above[3] = {target[0], target[1] + 100, target[2]};
	project(dlt, above, &u, &v);
	EXPECT_LT(v, 239.5); // world up is image up (v grows downwards)
	// A point 100 mm along the camera's x axis at the target's depth: f * 100 / depth px right.
	const double depth = std::sqrt((target[0] - eye[0]) * (target[0] - eye[0]) +
				       (target[1] - eye[1]) * (target[1] - eye[1]) +
				       (target[2] - eye[2]) * (target[2] - eye[2]));
	const double right[3] = {target[0] + 100 * R[0][0], target[1] + 100 * R[0][1],
				 target[2] + 100 * R[0][2]};
	project(dlt, right, &u, &v);
	EXPECT_NEAR(u, 319.5 + 550 * 100 / depth, 1e-6);
	EXPECT_NEAR(v, 239.5, 1e-6);
}

} // namespace
