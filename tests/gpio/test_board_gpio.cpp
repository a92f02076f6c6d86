// [gpio.ROLE] of board.conf into hal::GpioLineSpec (live/board.hpp), on every board in the
// tree and on broken files.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "live/board.hpp"

using mocapi::fw::BoardConf;
using mocapi::fw::boardGpioLine;
using mocapi::fw::loadBoardConf;
using mocapi::fw::parseBoardConf;
using Bias = mocapi::hal::GpioLineSpec::Bias;

namespace {

BoardConf load(const std::string &board)
{
	BoardConf conf;
	std::string err;
	EXPECT_TRUE(loadBoardConf(
	    std::string(MOCAPI_SOURCE_DIR) + "/boards/" + board + "/board.conf", &conf, &err))
	    << err;
	return conf;
}

std::string parseError(const std::string &text)
{
	BoardConf conf;
	std::string err;
	EXPECT_FALSE(parseBoardConf(text, "t.conf", &conf, &err)) << text;
	return err;
}

std::string lineError(const std::string &text, const std::string &role)
{
	BoardConf conf;
	std::string err;
	EXPECT_TRUE(parseBoardConf(text, "t.conf", &conf, &err)) << err;
	mocapi::hal::GpioLineSpec spec;
	EXPECT_FALSE(boardGpioLine(conf, role, &spec, &err)) << text;
	return err;
}

} // namespace

TEST(BoardGpio, Rpi4LinesAsTheFileSays)
{
	const BoardConf conf = load("rpi4");
	mocapi::hal::GpioLineSpec led, button;
	std::string err;
	ASSERT_TRUE(boardGpioLine(conf, "status-led", &led, &err)) << err;
	ASSERT_TRUE(boardGpioLine(conf, "button", &button, &err)) << err;
	EXPECT_EQ(led.chip, "pinctrl-bcm2711");
	EXPECT_EQ(led.line, "GPIO17");
	EXPECT_FALSE(led.activeLow);
	EXPECT_EQ(led.bias, Bias::kAsIs);
	EXPECT_EQ(button.chip, "pinctrl-bcm2711");
	EXPECT_EQ(button.line, "GPIO27");
	EXPECT_TRUE(button.activeLow);
	EXPECT_EQ(button.bias, Bias::kPullUp);
	EXPECT_EQ(button.consumer, "mocapi");
}

TEST(BoardGpio, HostSimUsesTheFakeChip)
{
	const BoardConf conf = load("host-sim");
	mocapi::hal::GpioLineSpec led, button;
	std::string err;
	ASSERT_TRUE(boardGpioLine(conf, "status-led", &led, &err)) << err;
	ASSERT_TRUE(boardGpioLine(conf, "button", &button, &err)) << err;
	EXPECT_EQ(led.chip, mocapi::hal::kFakeGpioChip);
	EXPECT_EQ(button.chip, mocapi::hal::kFakeGpioChip);
	EXPECT_TRUE(button.activeLow);
}

TEST(BoardGpio, EveryBoardHasBothRoles)
{
	int boards = 0;
	for (const auto &entry :
	     std::filesystem::directory_iterator(std::string(MOCAPI_SOURCE_DIR) + "/boards")) {
		if (!std::filesystem::exists(entry.path() / "board.conf"))
			continue;
		const BoardConf conf = load(entry.path().filename().string());
		for (const char *role : {"status-led", "button"}) {
			mocapi::hal::GpioLineSpec spec;
			std::string err;
			EXPECT_TRUE(boardGpioLine(conf, role, &spec, &err)) << err;
			EXPECT_FALSE(spec.chip.empty());
			EXPECT_FALSE(spec.line.empty());
			// Line names, never numbers.
			EXPECT_EQ(spec.line.find_first_not_of("0123456789") == std::string::npos,
				  false)
			    << spec.line;
		}
		++boards;
	}
	EXPECT_GE(boards, 5);
}

TEST(BoardGpio, BadValuesNameFileLineSectionAndKey)
{
	EXPECT_EQ(lineError("[gpio.button]\nchip = c\nline = l\nactive = down\n", "button"),
		  "t.conf:4: [gpio.button] active: 'down' must be high or low");
	EXPECT_EQ(lineError("[gpio.button]\nchip = c\nline = l\nbias = up\n", "button"),
		  "t.conf:4: [gpio.button] bias: 'up' must be pull-up, pull-down or disable");
	EXPECT_EQ(lineError("[gpio.button]\nchip = c\n", "button"),
		  "t.conf: missing [gpio.button] line");
	EXPECT_EQ(lineError("[gpio.button]\nchip = c\nline =\n", "button"),
		  "t.conf:3: [gpio.button] line: empty");
	EXPECT_EQ(lineError("[gpio.button]\nchip = c\nline = l\n", "status-led"),
		  "t.conf: missing [gpio.status-led] chip");
}

TEST(BoardGpio, AllBiasesAndActiveLevels)
{
	for (const auto &[text, bias] :
	     {std::pair{"pull-up", Bias::kPullUp}, std::pair{"pull-down", Bias::kPullDown},
	      std::pair{"disable", Bias::kDisabled}}) {
		BoardConf conf;
		std::string err;
		ASSERT_TRUE(parseBoardConf(
		    std::string("[gpio.x]\nchip = c\nline = l\nactive = high\nbias = ") + text +
			"\n",
		    "t.conf", &conf, &err));
		mocapi::hal::GpioLineSpec spec;
		ASSERT_TRUE(boardGpioLine(conf, "x", &spec, &err)) << err;
		EXPECT_EQ(spec.bias, bias);
		EXPECT_FALSE(spec.activeLow);
	}
}

TEST(BoardConfReader, SameRulesAsTheConfigureStep)
{
	EXPECT_EQ(parseError("[target]\narch\n"),
		  "t.conf:2: cannot parse 'arch' (expected [section] or key = value)");
	EXPECT_EQ(parseError("arch = host\n"), "t.conf:1: key 'arch' outside of a [section]");
	EXPECT_EQ(parseError("[target]\narch = a\n\narch = b\n"),
		  "t.conf:4: duplicate key 'arch' in [target] (first at line 2)");
	EXPECT_NE(parseError("[Target]\n").find("t.conf:1: bad section header '[Target]'"),
		  std::string::npos);
	EXPECT_NE(parseError("[target\n").find("t.conf:1: bad section header"), std::string::npos);
	EXPECT_NE(parseError("[target]\nArch = x\n").find("t.conf:2: bad key 'Arch'"),
		  std::string::npos);
	// Blank lines, comments, blanks around items, empty values and the same key in two
	// sections are fine.
	BoardConf conf;
	std::string err;
	ASSERT_TRUE(parseBoardConf("# c\n\n  [a.b-c_d]  \n\tk_1 =  v w \nempty =\n[x]\nk_1 = 2\r\n",
				   "t.conf", &conf, &err))
	    << err;
	ASSERT_NE(conf.find("a.b-c_d.k_1"), nullptr);
	EXPECT_EQ(*conf.find("a.b-c_d.k_1"), "v w");
	EXPECT_EQ(*conf.find("a.b-c_d.empty"), "");
	EXPECT_EQ(*conf.find("x.k_1"), "2");
	EXPECT_EQ(conf.find("x.nope"), nullptr);
}
