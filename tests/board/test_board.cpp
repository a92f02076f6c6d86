// The board and toolchain wiring, checked by the code that runs on the target: under qemu-user
// in cross builds (tools/cross/), natively on a Pi or the development machine otherwise.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>

#include "live/board.hpp"

#if defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace {

// Every board.conf through the firmware's own reader (live/board.hpp); keys come back as
// "section.key".
std::map<std::string, std::string> readBoardConf(const std::string &path, std::string &error)
{
	mocapi::fw::BoardConf conf;
	if (!mocapi::fw::loadBoardConf(path, &conf, &error))
		return {};
	return conf.values;
}

std::map<std::string, std::string> boardConf()
{
	std::string error;
	auto conf = readBoardConf(MOCAPI_BOARD_CONF, error);
	EXPECT_EQ(error, "");
	return conf;
}

long positiveNumber(const std::map<std::string, std::string> &conf, const std::string &key)
{
	const auto it = conf.find(key);
	if (it == conf.end())
		return -1;
	char *end = nullptr;
	const long v = std::strtol(it->second.c_str(), &end, 0);
	return (end && *end == '\0' && v > 0) ? v : -1;
}

constexpr const char *kCompiledArch =
#if defined(__aarch64__)
	"arm64";
#elif defined(__arm__)
	"armhf";
#elif defined(__x86_64__)
	"amd64";
#else
	"other";
#endif

} // namespace

TEST(Board, BuildNamesTheBoardFolder)
{
	const std::string dir = MOCAPI_BOARD_DIR;
	EXPECT_EQ(std::string(MOCAPI_BOARD_CONF), dir + "/board.conf");
	const std::string tail = std::string("/boards/") + MOCAPI_BOARD_NAME;
	ASSERT_GE(dir.size(), tail.size());
	EXPECT_EQ(dir.substr(dir.size() - tail.size()), tail);
}

// Every key the firmware relies on (boards/README.md); adds one failure per missing or bad key.
static void expectComplete(const std::map<std::string, std::string> &conf, const std::string &what)
{
	for (const char *key : { "target.arch", "target.triple", "target.cpu_flags", "gpio.status-led.chip",
				 "gpio.status-led.line", "gpio.button.chip", "gpio.button.line",
				 "serial.device", "udp.host", "video.format" })
		EXPECT_EQ(conf.count(key), 1u) << what << ": " << key;
	for (const char *key : { "video.width", "video.height", "video.fps", "serial.baud", "udp.port" })
		EXPECT_GT(positiveNumber(conf, key), 0) << what << ": " << key;
	EXPECT_LE(positiveNumber(conf, "udp.port"), 65535) << what;
	if (conf.count("target.arch")) {
		const std::string arch = conf.at("target.arch");
		EXPECT_TRUE(arch == "arm64" || arch == "armhf" || arch == "host") << what << ": arch " << arch;
	}
	// Each camera is opened by exactly one of: a V4L2 by-path node, a libcamera id, a replayed stream.
	for (const std::string cam : { "camera.left", "camera.right" }) {
		const int sources = int(conf.count(cam + ".device")) + int(conf.count(cam + ".libcamera")) +
				    int(conf.count(cam + ".replay"));
		EXPECT_EQ(sources, 1) << what << ": " << cam;
		if (conf.count(cam + ".device") && conf.at(cam + ".device") != "fake") {
			EXPECT_EQ(conf.at(cam + ".device").rfind("/dev/v4l/by-path/", 0), 0u) << what << ": " << cam;
		}
	}
}

TEST(Board, ConfHasEveryRoleTheFirmwareNeeds)
{
	expectComplete(boardConf(), MOCAPI_BOARD_CONF);
}

// Not only the board being built: every folder under boards/ stays well formed.
TEST(Board, EveryBoardInTheTreeIsWellFormed)
{
	int boards = 0;
	for (const auto &entry : std::filesystem::directory_iterator(std::string(MOCAPI_SOURCE_DIR) + "/boards")) {
		const auto conf = entry.path() / "board.conf";
		if (!entry.is_directory() || !std::filesystem::exists(conf))
			continue;
		std::string error;
		const auto parsed = readBoardConf(conf.string(), error);
		EXPECT_EQ(error, "");
		expectComplete(parsed, conf.string());
		++boards;
	}
	EXPECT_GE(boards, 5); // rpi4, rpi5, rpi-zero2w, rpi3-armhf, host-sim
}

TEST(Board, ArchitectureMatchesTheCompiledCode)
{
	const auto conf = boardConf();
	ASSERT_EQ(conf.count("target.arch"), 1u);
	const std::string arch = conf.at("target.arch");
	if (arch != "host") {
		EXPECT_EQ(arch, kCompiledArch);
	}
	if (std::string(kCompiledArch) == "arm64") {
		EXPECT_EQ(sizeof(void *), 8u);
	}
	if (std::string(kCompiledArch) == "armhf") {
		// 32-bit: size_t is 32 bits, so image sizes and byte strides overflow earlier than on the host.
		EXPECT_EQ(sizeof(void *), 4u);
		EXPECT_EQ(sizeof(std::size_t), 4u);
		EXPECT_EQ(sizeof(long), 4u);
	}
}

// Plain char is unsigned on ARM (AAPCS) and signed on x86-64: code that means bytes must say
// uint8_t / int8_t. This pins down which world the test binary was built for.
TEST(Target, PlainCharSignedness)
{
	volatile int raw = 0xf0;
	const char c = static_cast<char>(raw);
#if defined(__aarch64__) || defined(__arm__)
	EXPECT_FALSE(std::is_signed_v<char>);
	EXPECT_EQ(static_cast<int>(c), 240);
#elif defined(__x86_64__)
	EXPECT_TRUE(std::is_signed_v<char>);
	EXPECT_EQ(static_cast<int>(c), -16);
#endif
}

// The board's -mcpu/-mfpu reached the compiler of this very file (they apply tree-wide).
TEST(Target, BoardCpuFlagsReachedTheCompiler)
{
	const std::string board = MOCAPI_BOARD_NAME;
#if defined(__ARM_FEATURE_DOTPROD)
	const bool dotprod = true;
#else
	const bool dotprod = false;
#endif
	if (board == "rpi5") {
		EXPECT_TRUE(dotprod) << "-mcpu=cortex-a76 enables the Armv8.2 dot product";
	}
	if (board == "rpi4" || board == "rpi-zero2w") {
		EXPECT_FALSE(dotprod) << "Armv8.0 cores (A72, A53) must not get Armv8.2 code";
	}
	if (board == "rpi3-armhf") {
#if defined(__arm__)
		EXPECT_EQ(__ARM_ARCH, 8);
#if !defined(__ARM_NEON) || !defined(__ARM_PCS_VFP)
		ADD_FAILURE() << "NEON and the hard-float calling convention must be on for rpi3-armhf";
#endif
#else
		ADD_FAILURE() << "rpi3-armhf built for a non-32-bit-ARM target";
#endif
	}
	if (board == "host-sim") {
		// No CPU flags: the host build must run on any developer machine; AVX2 kernels are
		// separate files chosen at start-up, never baked into the whole program.
#if defined(__AVX2__)
		ADD_FAILURE() << "host-sim build assumes AVX2 (a -march flag leaked in)";
#endif
	}
}

#if defined(__ARM_NEON)
// NEON executes (under qemu, or on the Pi) and agrees with plain integer code.
TEST(Target, NeonMatchesScalar)
{
	uint8_t a[16], b[16], neon[16];
	for (int i = 0; i < 16; ++i) {
		a[i] = static_cast<uint8_t>(17 * i + 3);
		b[i] = static_cast<uint8_t>(250 - 13 * i);
	}
	vst1q_u8(neon, vqaddq_u8(vld1q_u8(a), vld1q_u8(b)));
	for (int i = 0; i < 16; ++i) {
		const int sum = a[i] + b[i];
		EXPECT_EQ(neon[i], sum > 255 ? 255 : sum) << i;
	}
}
#endif

#if defined(MOCAPI_TEST_CPU_PART) && defined(__aarch64__)
// The core executing the tests is the board's core (MIDR_EL1 part number; Linux and qemu-user
// both let user space read it): under qemu, an instruction the board lacks traps here too.
TEST(Target, RunsOnTheBoardsCore)
{
	uint64_t midr = 0;
	asm volatile("mrs %0, midr_el1" : "=r"(midr));
	EXPECT_EQ((midr >> 4) & 0xfff, static_cast<uint64_t>(MOCAPI_TEST_CPU_PART)) << std::hex << midr;
}
#endif
