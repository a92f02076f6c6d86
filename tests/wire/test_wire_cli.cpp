// `mocapi replay --udp/--serial/--capture` and `mocapi decode` end to end on independent
// takes (two tiny hand-written takes and, when the synthesizer is built, a rendered one):
// one valid version-1 pose packet per frame pair, sequence numbers without gaps, values
// agreeing with the poses CSV to Q14 and 1 mm rounding; checked by mocapi decode, by
// packet.h directly (serial through a pseudo-terminal) and by the independent Python
// decoder tests/wire/decode_packets.py. The poses CSV is unchanged by the outputs.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../firmware/tiny_take.hpp"
#include "hal/clock.hpp"
#include "mocapi/packet.h"
#include "support/process.hpp"
#include "support/pty.hpp"
#include "support/temp_dir.hpp"
#ifdef MOCAPI_HAVE_SYNTH
#include "support/synth_take.hpp"
#include "take.hpp"
#include "support/mocapi_command.hpp"
#endif

namespace {

using namespace mocapi;
namespace fs = std::filesystem;

const std::string kMocapi = mocapi::test::mocapiCommand();
const std::string kPython = std::string("'") + MOCAPI_PYTHON + "' '" + MOCAPI_SOURCE_DIR +
			    "/tests/wire/decode_packets.py'";

using test::spawnShell;
using test::waitExit;

int run(const std::string &cmd, int timeoutSeconds = 120)
{
	return test::runShell(cmd, timeoutSeconds);
}

std::vector<std::vector<std::string>> readCsv(const std::string &path, std::vector<std::string> *header)
{
	std::ifstream in(path);
	std::string line;
	std::vector<std::vector<std::string>> rows;
	bool first = true;
	while (std::getline(in, line)) {
		std::vector<std::string> cells;
		std::istringstream ls(line);
		std::string c;
		while (std::getline(ls, c, ','))
			cells.push_back(c);
		if (first && header)
			*header = cells;
		else if (!first)
			rows.push_back(cells);
		first = false;
	}
	return rows;
}

// decode's CSV against replay's poses CSV: the same columns but M_err (packets carry no
// error estimate), plus seq,state; one row per frame. Columns are matched by name.
void expectDecodeAgrees(const std::string &decoded, const std::string &poses)
{
	std::vector<std::string> hd, hp;
	const auto d = readCsv(decoded, &hd);
	const auto p = readCsv(poses, &hp);
	ASSERT_FALSE(p.empty());
	std::vector<size_t> poseCol; // decode column -> poses column
	for (const std::string &name : hp)
		if (name.size() < 4 || name.compare(name.size() - 4, 4, "_err") != 0) {
			poseCol.push_back(size_t(&name - hp.data()));
			ASSERT_LT(poseCol.size(), hd.size() + 1);
			EXPECT_EQ(hd[poseCol.size() - 1], name);
		}
	const size_t n = poseCol.size();
	ASSERT_EQ(hd.size(), n + 2);
	EXPECT_EQ(hd[n], "seq");
	EXPECT_EQ(hd[n + 1], "state");
	ASSERT_EQ(d.size(), p.size()) << "one packet per frame pair";
	for (size_t r = 0; r < p.size(); ++r) {
		ASSERT_EQ(d[r].size(), hd.size());
		EXPECT_EQ(d[r][0], std::to_string(r)); // frame = seq, from 0 without gaps
		EXPECT_EQ(d[r][n], std::to_string(r));
		EXPECT_EQ(d[r][1], p[r][1]);           // t_us
		const std::string &states = d[r][n + 1];
		ASSERT_EQ(states.size(), 10u);
		int entry = 0; // markers then joints, in column order: each ends with its _ok column
		for (size_t c = 2; c < n; ++c) {
			const std::string &name = hd[c];
			const std::string &pv = p[r][poseCol[c]];
			if (name.size() > 3 && name.compare(name.size() - 3, 3, "_ok") == 0) {
				EXPECT_EQ(d[r][c], pv) << name << " row " << r;
				// ok = 1 <=> state 1 or 2.
				const bool seen = states[size_t(entry)] == '1' || states[size_t(entry)] == '2';
				EXPECT_EQ(seen, pv == "1") << "row " << r << " entry " << entry;
				++entry;
				continue;
			}
			const double dv = std::strtod(d[r][c].c_str(), nullptr);
			const double pd = std::strtod(pv.c_str(), nullptr);
			const bool quat = entry >= 6;
			const double tol = quat ? 0.5 / 16384 + 1e-6 + 1e-9 : 0.5 + 0.005 + 1e-9;
			const double want = quat ? pd : std::max(-32768.0, std::min(32767.0, pd));
			EXPECT_LE(std::fabs(dv - want), tol) << name << " row " << r << ": " << d[r][c]
							     << " vs " << pv;
		}
		EXPECT_EQ(entry, 10);
	}
}

enum class TakeKind { kTiny, kTinyTimestamps, kRendered };

class WireTake {
protected:
	void makeTake(TakeKind kind)
	{
		std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
		std::replace(name.begin(), name.end(), '/', '_');
		dir_ = mocapi::test::freshTempDir("wire_" + name).string();
		take_ = dir_ + "/take";
		switch (kind) {
		case TakeKind::kTiny:
			test::writeTinyTake(take_);
			break;
		case TakeKind::kTinyTimestamps: {
			test::TinyTakeOptions o;
			o.frames = 30;
			o.timestamps = true;
			o.chroma420 = true;
			test::writeTinyTake(take_, o);
			break;
		}
		case TakeKind::kRendered: {
#ifdef MOCAPI_HAVE_SYNTH
			std::string err;
			ASSERT_TRUE(test::writeCalibratedTake(test::smallReachTake(take_, 24), &err)) << err;
#else
			FAIL() << "no synthesizer in this build";
#endif
			break;
		}
		}
		// The reference CSV: replay without any output.
		ASSERT_EQ(run(kMocapi + " replay '" + take_ + "' --no-progress --csv '" + dir_ +
			      "/ref.csv' >/dev/null"),
			  0);
		rows_ = readCsv(dir_ + "/ref.csv", nullptr).size();
		ASSERT_GT(rows_, 0u);
	}
	void removeTake() { fs::remove_all(dir_); }

	std::string dir_, take_;
	size_t rows_ = 0;
};

class WireCli : public WireTake, public ::testing::TestWithParam<TakeKind> {
protected:
	void SetUp() override { makeTake(GetParam()); }
	void TearDown() override { removeTake(); }
};

class WireCliTiny : public WireTake, public ::testing::Test {
protected:
	void SetUp() override { makeTake(TakeKind::kTiny); }
	void TearDown() override { removeTake(); }
};

std::string slurp(const std::string &path)
{
	std::ifstream in(path, std::ios::binary);
	std::stringstream s;
	s << in.rdbuf();
	return s.str();
}

TEST_P(WireCli, ReplayUdpAgreesWithTheIndependentPythonDecoder)
{
	const std::string csv = dir_ + "/poses.csv", cap = dir_ + "/cap.bin";
	EXPECT_EQ(run(kPython + " --csv '" + csv + "' --udp-listen -- " + kMocapi + " replay '" +
		      take_ + "' --no-progress --rate max --csv '" + csv +
		      "' --udp 127.0.0.1:{port} --capture '" + cap + "'"),
		  0);
	EXPECT_EQ(slurp(csv), slurp(dir_ + "/ref.csv")) << "the outputs changed the poses CSV";
	EXPECT_EQ(run(kPython + " --csv '" + csv + "' '" + cap + "'"), 0);
}

TEST_P(WireCli, ReplayUdpDecodedByMocapiDecode)
{
	const std::string csv = dir_ + "/poses.csv", cap = dir_ + "/cap.bin",
			  dec = dir_ + "/decoded.csv", log = dir_ + "/decode.log";
	const pid_t decoder = spawnShell(kMocapi + " decode --udp 127.0.0.1:0 --count " +
					 std::to_string(rows_) + " --timeout 30 >'" + dec + "' 2>'" +
					 log + "'");
	ASSERT_GT(decoder, 0);
	unsigned port = 0;
	for (int i = 0; i < 1000 && !port; ++i) {
		const std::string l = slurp(log);
		const size_t at = l.find("listening on udp port ");
		if (at != std::string::npos)
			port = unsigned(std::strtoul(l.c_str() + at + 22, nullptr, 10));
		else
			std::this_thread::sleep_for(std::chrono::milliseconds(10));
	}
	ASSERT_NE(port, 0u) << slurp(log);
	EXPECT_EQ(run(kMocapi + " replay '" + take_ + "' --no-progress --rate max --csv '" + csv +
		      "' --udp 127.0.0.1:" + std::to_string(port) + " --capture '" + cap +
		      "' >'" + dir_ + "/replay.out'"),
		  0);
	ASSERT_EQ(waitExit(decoder, 60), 0) << slurp(log);
	const std::string summary = slurp(dir_ + "/replay.out");
	EXPECT_NE(summary.find("udp 127.0.0.1:" + std::to_string(port) + ": " + std::to_string(rows_) +
			       " packets sent, dropped 0"),
		  std::string::npos)
	    << summary;
	EXPECT_NE(slurp(log).find("decode: " + std::to_string(rows_) +
				  " packets, 0 CRC errors, 0 gaps (0 missing), 0 out of order"),
		  std::string::npos)
	    << slurp(log);
	expectDecodeAgrees(dec, csv);
	// The capture decodes to the same rows.
	ASSERT_EQ(run(kMocapi + " decode '" + cap + "' >'" + dir_ + "/file.csv' 2>/dev/null"), 0);
	EXPECT_EQ(slurp(dir_ + "/file.csv"), slurp(dec));
}

TEST_P(WireCli, ReplaySerialThroughAPseudoTerminal)
{
	test::Pty pty;
	ASSERT_TRUE(pty.open(true));
	const std::string csv = dir_ + "/poses.csv";
	// Default rate with an output: realtime, paced by the take's timestamps.
	const uint64_t t0 = hal::monotonicNs();
	const pid_t replay = spawnShell(kMocapi + " replay '" + take_ + "' --no-progress --csv '" +
					csv + "' --serial '" + pty.name + "@921600' >'" + dir_ +
					"/replay.out' 2>&1");
	ASSERT_GT(replay, 0);
	std::string bytes;
	int status = -2;
	const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
	while (std::chrono::steady_clock::now() < end) {
		char buf[4096];
		const ssize_t n = ::read(pty.master, buf, sizeof(buf));
		if (n > 0) {
			bytes.append(buf, size_t(n));
			continue;
		}
		int st = 0;
		if (status == -2 && waitpid(replay, &st, WNOHANG) == replay)
			status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
		if (status != -2 && n <= 0)
			break;
		std::this_thread::sleep_for(std::chrono::milliseconds(2));
	}
	const uint64_t wallNs = hal::monotonicNs() - t0;
	pty.close();
	ASSERT_EQ(status, 0) << slurp(dir_ + "/replay.out");
	// Every packet through packet.h: one per frame, seq 0.., nothing rejected.
	mc_deframer d;
	mc_deframer_init(&d);
	std::vector<mc_pose> got;
	int rejected = 0;
	for (char c : bytes) {
		const int r = mc_deframer_push(&d, uint8_t(c));
		mc_pose p;
		if (r == MC_FRAME && mc_parse(d.buf, d.len, &p) == MC_OK)
			got.push_back(p);
		else if (r != MC_NEED_MORE)
			++rejected;
	}
	EXPECT_EQ(rejected, 0);
	ASSERT_EQ(got.size(), rows_);
	const auto rows = readCsv(csv, nullptr);
	for (size_t i = 0; i < got.size(); ++i) {
		EXPECT_EQ(got[i].seq, i);
		EXPECT_EQ(std::to_string(got[i].t_us), rows[i][1]);
		EXPECT_EQ(got[i].flags, MC_FLAG_TRACKING | MC_FLAG_CALIBRATED | MC_FLAG_BACKGROUND);
	}
	const uint64_t spanUs = got.back().t_us - got.front().t_us;
	EXPECT_GE(wallNs / 1000, spanUs * 9 / 10) << "realtime pacing";
	// decode reads the same bytes back from a serial device.
	std::ofstream(dir_ + "/cap.bin", std::ios::binary) << bytes;
	ASSERT_EQ(run(kMocapi + " decode '" + dir_ + "/cap.bin' >'" + dir_ + "/file.csv' 2>/dev/null"), 0);
	expectDecodeAgrees(dir_ + "/file.csv", csv);
}

TEST_F(WireCliTiny, DecodeReadsASerialDevice)
{
	const std::string csv = dir_ + "/poses.csv", cap = dir_ + "/cap.bin";
	ASSERT_EQ(run(kMocapi + " replay '" + take_ + "' --no-progress --csv '" + csv +
		      "' --capture '" + cap + "' >/dev/null"),
		  0);
	test::Pty pty;
	ASSERT_TRUE(pty.open());
	const std::string dec = dir_ + "/decoded.csv", log = dir_ + "/decode.log";
	const pid_t decoder = spawnShell(kMocapi + " decode --serial '" + pty.name + "' --count " +
					 std::to_string(rows_) + " --timeout 20 --capture '" + dir_ +
					 "/again.bin' >'" + dec + "' 2>'" + log + "'");
	ASSERT_GT(decoder, 0);
	for (int i = 0; i < 1000 && slurp(log).find("reading") == std::string::npos; ++i)
		std::this_thread::sleep_for(std::chrono::milliseconds(10));
	// Line noise first: a partial frame and garbage, then the capture.
	const std::string junk = std::string("\x05\x4d\x43\x01", 4) + std::string(1, '\0') + "xyz";
	const std::string bytes = junk + std::string(1, '\0') + slurp(cap);
	ASSERT_EQ(::write(pty.master, bytes.data(), bytes.size()), ssize_t(bytes.size()));
	const int rc = waitExit(decoder, 60);
	pty.close();
	ASSERT_EQ(rc, 0) << slurp(log);
	expectDecodeAgrees(dec, csv);
	EXPECT_NE(slurp(log).find(" 0 gaps (0 missing)"), std::string::npos) << slurp(log);
	EXPECT_NE(slurp(log).find(" 2 malformed"), std::string::npos) << slurp(log);
	EXPECT_EQ(slurp(dir_ + "/again.bin"), bytes);
}

TEST_F(WireCliTiny, BadOutputsAreErrors)
{
	const std::string out = dir_ + "/err.txt";
	const std::string rep = kMocapi + " replay '" + take_ + "' --no-progress --csv '" + dir_ + "/x.csv' ";
	EXPECT_NE(run(rep + "--serial /nonexistent/tty 2>'" + out + "'"), 0);
	EXPECT_NE(slurp(out).find("--serial: /nonexistent/tty"), std::string::npos) << slurp(out);
	EXPECT_NE(run(rep + "--serial /dev/null@fast 2>'" + out + "'"), 0);
	EXPECT_NE(run(rep + "--udp 127.0.0.1 2>'" + out + "'"), 0);
	EXPECT_NE(slurp(out).find("--udp:"), std::string::npos) << slurp(out);
	EXPECT_NE(run(rep + "--udp 127.0.0.1:5000 --rate slow 2>'" + out + "'"), 0);
	EXPECT_NE(run(kMocapi + " decode 2>'" + out + "'"), 0);
	EXPECT_NE(slurp(out).find("exactly one of"), std::string::npos) << slurp(out);
	EXPECT_NE(run(kMocapi + " decode --udp 0 '" + dir_ + "/x.bin' 2>'" + out + "'"), 0);
}

INSTANTIATE_TEST_SUITE_P(Takes, WireCli,
#ifdef MOCAPI_HAVE_SYNTH
			 ::testing::Values(TakeKind::kTiny, TakeKind::kTinyTimestamps, TakeKind::kRendered),
#else
			 ::testing::Values(TakeKind::kTiny, TakeKind::kTinyTimestamps),
#endif
			 [](const ::testing::TestParamInfo<TakeKind> &i) {
				 return i.param == TakeKind::kTiny ? std::string("tiny")
				       : i.param == TakeKind::kTinyTimestamps ? std::string("tiny_timestamps")
									       : std::string("rendered");
			 });

} // namespace
