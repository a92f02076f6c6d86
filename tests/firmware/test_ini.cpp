// io/ini.hpp: the line reader under mocapi.conf, run.conf and board.conf.
#include "io/ini.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

using mocapi::fw::IniComments;
using mocapi::fw::IniLine;
using mocapi::fw::IniReader;
using mocapi::fw::trim;

std::vector<IniLine> readAll(const std::string &text, IniComments comments)
{
	std::vector<IniLine> out;
	IniReader r(text, comments);
	for (IniLine l; r.next(&l);)
		out.push_back(l);
	return out;
}

TEST(Ini, TrimRemovesSpacesTabsAndCarriageReturnsAtBothEnds)
{
	EXPECT_EQ(trim(" \t a b \r"), "a b");
	EXPECT_EQ(trim("x"), "x");
	EXPECT_EQ(trim(" \t\r "), "");
	EXPECT_EQ(trim(""), "");
	EXPECT_EQ(trim("\na\n"), "\na\n"); // only ' ', '\t', '\r' are blanks
}

TEST(Ini, SectionsEntriesAndLineNumbers)
{
	const auto lines = readAll("\n[ cam ]\r\n  key = some value \nnoequals\n\n[x", IniComments::kInline);
	ASSERT_EQ(lines.size(), 4u);
	EXPECT_EQ(lines[0].kind, IniLine::Kind::kSection);
	EXPECT_EQ(lines[0].number, 2);
	EXPECT_TRUE(lines[0].closed);
	EXPECT_EQ(lines[0].inner, " cam "); // not trimmed: the caller decides
	EXPECT_EQ(lines[0].text, "[ cam ]");

	EXPECT_EQ(lines[1].kind, IniLine::Kind::kEntry);
	EXPECT_EQ(lines[1].number, 3);
	EXPECT_EQ(lines[1].key, "key");
	EXPECT_EQ(lines[1].value, "some value");
	EXPECT_EQ(lines[1].text, "key = some value");

	EXPECT_EQ(lines[2].kind, IniLine::Kind::kOther);
	EXPECT_EQ(lines[2].number, 4);
	EXPECT_EQ(lines[2].text, "noequals");

	EXPECT_EQ(lines[3].kind, IniLine::Kind::kSection);
	EXPECT_EQ(lines[3].number, 6);
	EXPECT_FALSE(lines[3].closed); // no ']' and no newline at the end of the text
	EXPECT_EQ(lines[3].inner, "");
}

TEST(Ini, LoneBracketIsAnUnclosedSectionAndEmptyBracketsAClosedOne)
{
	const auto lines = readAll("[\n[]\n", IniComments::kInline);
	ASSERT_EQ(lines.size(), 2u);
	EXPECT_FALSE(lines[0].closed);
	EXPECT_TRUE(lines[1].closed);
	EXPECT_EQ(lines[1].inner, "");
}

TEST(Ini, InlineCommentsStartAtHashOrSemicolonAnywhere)
{
	const auto lines = readAll("# whole\n; whole\na = 1 # note\nb = 2;note\n[s] ; x\n",
				   IniComments::kInline);
	ASSERT_EQ(lines.size(), 3u);
	EXPECT_EQ(lines[0].value, "1");
	EXPECT_EQ(lines[0].number, 3);
	EXPECT_EQ(lines[1].value, "2");
	EXPECT_EQ(lines[2].text, "[s]");
	EXPECT_EQ(lines[2].inner, "s");
}

TEST(Ini, WholeLineCommentsKeepHashAndSemicolonInValues)
{
	const auto lines =
	    readAll("  # comment\na = x#y;z\n; not a comment\n", IniComments::kWholeLine);
	ASSERT_EQ(lines.size(), 2u);
	EXPECT_EQ(lines[0].kind, IniLine::Kind::kEntry);
	EXPECT_EQ(lines[0].value, "x#y;z");
	EXPECT_EQ(lines[1].kind, IniLine::Kind::kOther);
	EXPECT_EQ(lines[1].text, "; not a comment");
	EXPECT_EQ(lines[1].number, 3);
}

TEST(Ini, KeyAndValueSplitAtTheFirstEquals)
{
	const auto lines = readAll("k = a = b\n = v\nk =\n", IniComments::kInline);
	ASSERT_EQ(lines.size(), 3u);
	EXPECT_EQ(lines[0].key, "k");
	EXPECT_EQ(lines[0].value, "a = b");
	EXPECT_EQ(lines[1].key, "");
	EXPECT_EQ(lines[1].value, "v");
	EXPECT_EQ(lines[2].key, "k");
	EXPECT_EQ(lines[2].value, "");
}

TEST(Ini, EmptyAndBlankTextsHaveNoLines)
{
	EXPECT_TRUE(readAll("", IniComments::kInline).empty());
	EXPECT_TRUE(readAll("\n \n\t\r\n", IniComments::kWholeLine).empty());
}

} // namespace
