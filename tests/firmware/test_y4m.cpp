// Y4M / raw YUYV readers, stereo pairing, timestamps and layout conversion.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "dsp/classify.hpp"
#include "take/convert.hpp"
#include "take/take.hpp"
#include "take/y4m.hpp"
#include "tiny_take.hpp"
#include "support/temp_dir.hpp"

namespace {

using namespace mocapi;
namespace fs = std::filesystem;

std::string tmp(const std::string &name)
{
	return mocapi::test::tempPath("y4m_" + name).string();
}

// A w x h frame whose every byte encodes its plane and position.
std::string planes(int w, int h, bool is420, int k)
{
	const int cw = (w + 1) / 2, ch = is420 ? (h + 1) / 2 : h;
	std::string s;
	for (int i = 0; i < w * h; ++i)
		s.push_back(char((i * 3 + k) & 0xff));
	for (int i = 0; i < cw * ch; ++i)
		s.push_back(char((100 + i + k) & 0xff));
	for (int i = 0; i < cw * ch; ++i)
		s.push_back(char((200 - i - k) & 0xff));
	return s;
}

TEST(Y4mHeader, EveryTagAndChroma)
{
	fw::Y4mHeader h;
	std::string err;
	ASSERT_TRUE(fw::parseY4mHeader(
	    "YUV4MPEG2 W640 H480 F30000:1001 It A128:117 C420mpeg2 XYSCSS=420 XCOLORRANGE=FULL", &h,
	    &err))
	    << err;
	EXPECT_EQ(h.width, 640);
	EXPECT_EQ(h.height, 480);
	EXPECT_EQ(h.fpsNum, 30000);
	EXPECT_EQ(h.fpsDen, 1001);
	EXPECT_EQ(h.aspectNum, 128);
	EXPECT_EQ(h.aspectDen, 117);
	EXPECT_EQ(h.interlace, 't');
	EXPECT_EQ(h.chroma, "420mpeg2");
	ASSERT_EQ(h.extensions.size(), 2u);
	EXPECT_EQ(h.extensions[1], "COLORRANGE=FULL");
	EXPECT_EQ(h.format, dsp::PixelFormat::kI420);

	const struct {
		const char *tag;
		dsp::PixelFormat f;
	} chroma[] = {
	    {" C422", dsp::PixelFormat::kI422},	     {" C420jpeg", dsp::PixelFormat::kI420},
	    {" C420", dsp::PixelFormat::kI420},	     {" C420mpeg2", dsp::PixelFormat::kI420},
	    {" C420paldv", dsp::PixelFormat::kI420}, {"", dsp::PixelFormat::kI420}};
	for (const auto &c : chroma) {
		ASSERT_TRUE(
		    fw::parseY4mHeader(std::string("YUV4MPEG2 W5 H3 F25:1") + c.tag, &h, &err))
		    << c.tag;
		EXPECT_EQ(h.format, c.f) << c.tag;
	}
}

TEST(Y4mHeader, BadHeadersSayWhatIsWrong)
{
	const struct {
		const char *line, *expect;
	} cases[] = {
	    {"", "not a Y4M file"},
	    {"YUV4MPEG W2 H2", "not a Y4M file"},
	    {"YUV4MPEG2X W2 H2", "bad signature"},
	    {"YUV4MPEG2 H2", "no width"},
	    {"YUV4MPEG2 W2", "no height"},
	    {"YUV4MPEG2 W0 H2", "bad width W0"},
	    {"YUV4MPEG2 W-4 H2", "bad width W-4"},
	    {"YUV4MPEG2 W2 H1000000000", "bad height H1000000000"},
	    {"YUV4MPEG2 W2 H99999999999999999999999999", "bad height"},
	    {"YUV4MPEG2 W16384 H8192", "absurd frame size 16384x8192"},
	    {"YUV4MPEG2 W2x H2", "bad width"},
	    {"YUV4MPEG2 W2 H2 F30", "bad frame rate F30"},
	    {"YUV4MPEG2 W2 H2 F0:1", "bad frame rate"},
	    {"YUV4MPEG2 W2 H2 Ax:y", "bad pixel aspect"},
	    {"YUV4MPEG2 W2 H2 Iq", "bad interlace"},
	    {"YUV4MPEG2 W2 H2 Cmono", "unsupported chroma Cmono"},
	    {"YUV4MPEG2 W2 H2 C444", "unsupported chroma C444"},
	    {"YUV4MPEG2 W2 H2 Z9", "unknown tag 'Z'"},
	};
	for (const auto &c : cases) {
		fw::Y4mHeader h;
		std::string err;
		EXPECT_FALSE(fw::parseY4mHeader(c.line, &h, &err)) << c.line;
		EXPECT_NE(err.find(c.expect), std::string::npos) << c.line << " -> " << err;
	}
}

TEST(Y4mReader, StreamsFramesWithParamsIntoOneBuffer)
{
	for (bool is420 : {false, true}) {
		const int w = 5, h = 3; // odd sizes: chroma 3 x 2 (4:2:0) or 3 x 3 (4:2:2)
		const std::string path = tmp(is420 ? "s420.y4m" : "s422.y4m");
		std::string file = test::y4mHeader(w, h, is420 ? "420paldv" : "422");
		file += "FRAME\n" + planes(w, h, is420, 0);
		file += "FRAME Ixyz XFOO=1\n" + planes(w, h, is420, 1);
		file += "FRAME\n" + planes(w, h, is420, 2);
		test::writeFile(path, file);

		fw::Y4mReader r;
		std::string err;
		ASSERT_TRUE(r.open(path, &err)) << err;
		EXPECT_EQ(r.format(), is420 ? dsp::PixelFormat::kI420 : dsp::PixelFormat::kI422);
		const int cw = 3, ch = is420 ? 2 : 3;
		const uint8_t *first = nullptr;
		for (int k = 0; k < 3; ++k) {
			dsp::ImageView v;
			ASSERT_EQ(r.next(&v, &err), fw::FrameReader::Result::kFrame) << err;
			if (k == 0)
				first = v.plane0;
			EXPECT_EQ(v.plane0, first); // the same buffer every frame
			EXPECT_EQ(r.frameParams(), k == 1 ? "Ixyz XFOO=1" : "");
			EXPECT_EQ(v.width, w);
			EXPECT_EQ(v.height, h);
			EXPECT_EQ(v.stride0, w);
			EXPECT_EQ(v.stride1, cw);
			EXPECT_EQ(v.stride2, cw);
			EXPECT_EQ(v.plane0[2 * w + 4], uint8_t(14 * 3 + k));
			EXPECT_EQ(v.plane1[(ch - 1) * cw + 2], uint8_t(100 + ch * cw - 1 + k));
			EXPECT_EQ(v.plane2[(ch - 1) * cw + 2], uint8_t(200 - (ch * cw - 1) - k));
		}
		dsp::ImageView v;
		EXPECT_EQ(r.next(&v, &err), fw::FrameReader::Result::kEnd);
		EXPECT_EQ(r.framesRead(), 3);
		fs::remove(path);
	}
}

TEST(Y4mReader, TruncatedAndCorruptFramesAreErrors)
{
	const std::string path = tmp("bad.y4m");
	const std::string head = test::y4mHeader(4, 2, "422");
	const std::string frame = "FRAME\n" + planes(4, 2, false, 0);
	const struct {
		std::string body, expect;
	} cases[] = {
	    {frame + frame.substr(0, 10), "frame 1: truncated (4 of 16 bytes)"},
	    {frame + "FRA", "frame 1: truncated or corrupt FRAME line"},
	    {frame + "JUNK\n" + planes(4, 2, false, 0), "frame 1: corrupt data: expected FRAME"},
	    {"FRAMES\n" + planes(4, 2, false, 0), "frame 0: corrupt data: expected FRAME"},
	    {"FRAME " + std::string(5000, 'x') + "\n", "frame 0: truncated or corrupt FRAME line"},
	};
	for (const auto &c : cases) {
		test::writeFile(path, head + c.body);
		fw::Y4mReader r;
		std::string err;
		ASSERT_TRUE(r.open(path, &err)) << err;
		dsp::ImageView v;
		fw::FrameReader::Result res;
		while ((res = r.next(&v, &err)) == fw::FrameReader::Result::kFrame) {
		}
		EXPECT_EQ(res, fw::FrameReader::Result::kError) << c.expect;
		EXPECT_EQ(err, path + ": " + c.expect);
	}
	test::writeFile(path, "YUV4MPEG2 W4 H2"); // no end of header line
	fw::Y4mReader r;
	std::string err;
	EXPECT_FALSE(r.open(path, &err));
	EXPECT_EQ(err, path + ": corrupt header: no end of line");
	EXPECT_FALSE(r.open(path + ".missing", &err));
	EXPECT_NE(err.find("cannot open"), std::string::npos);
	fs::remove(path);
}

TEST(RawYuyv, FramesAndTruncation)
{
	const std::string path = tmp("raw.yuyv");
	std::string data;
	for (int i = 0; i < 2 * 4 * 2 * 2 + 3; ++i)
		data.push_back(char(i));
	test::writeFile(path, data);
	fw::RawYuyvReader r;
	std::string err;
	EXPECT_FALSE(r.open(path, 3, 2, 30, 1, &err)); // odd width
	ASSERT_TRUE(r.open(path, 4, 2, 30, 1, &err)) << err;
	dsp::ImageView v;
	for (int k = 0; k < 2; ++k) {
		ASSERT_EQ(r.next(&v, &err), fw::FrameReader::Result::kFrame);
		EXPECT_EQ(v.format, dsp::PixelFormat::kYuyv);
		EXPECT_EQ(v.stride0, 8);
		EXPECT_EQ(v.plane0[0], uint8_t(16 * k));
	}
	EXPECT_EQ(r.next(&v, &err), fw::FrameReader::Result::kError);
	EXPECT_EQ(err, path + ": frame 2: truncated (3 of 16 bytes)");
	fs::remove(path);
}

TEST(TakeInputs, SizeFpsAndTimeParsing)
{
	int w = 0, h = 0, n = 0, d = 0;
	EXPECT_TRUE(fw::parseSize("640x480", &w, &h));
	EXPECT_EQ(w * 1000 + h, 640480);
	EXPECT_FALSE(fw::parseSize("640", &w, &h));
	EXPECT_FALSE(fw::parseSize("0x480", &w, &h));
	EXPECT_FALSE(fw::parseSize("16384x16384", &w, &h));
	EXPECT_FALSE(fw::parseSize("64ax48", &w, &h));
	EXPECT_TRUE(fw::parseFps("30", &n, &d));
	EXPECT_EQ(n * 10 + d, 301);
	EXPECT_TRUE(fw::parseFps("30000:1001", &n, &d));
	EXPECT_EQ(n, 30000);
	EXPECT_TRUE(fw::parseFps("29.97", &n, &d));
	EXPECT_EQ(n, 29970);
	EXPECT_EQ(d, 1000);
	EXPECT_FALSE(fw::parseFps("0", &n, &d));
	EXPECT_FALSE(fw::parseFps("-5", &n, &d));
	EXPECT_FALSE(fw::parseFps("abc", &n, &d));
	EXPECT_EQ(fw::frameTimeUs(0, 30, 1), 0u);
	EXPECT_EQ(fw::frameTimeUs(1, 30, 1), 33333u);
	EXPECT_EQ(fw::frameTimeUs(2, 30, 1), 66667u);
	EXPECT_EQ(fw::frameTimeUs(3, 30000, 1001), 100100u);
	EXPECT_EQ(fw::frameTimeUs(1000000, 60, 1), 16666666667u); // no overflow over long takes
}

TEST(StereoReader, PairsFramesAndUsesTimestamps)
{
	const std::string dir = tmp("stereo");
	test::TinyTakeOptions opt;
	opt.width = 16;
	opt.height = 8;
	opt.frames = 3;
	opt.timestamps = true;
	test::writeTinyTake(dir, opt);
	fw::TakeInputs in;
	in.dir = dir;
	fw::StereoReader sr;
	std::string err;
	ASSERT_TRUE(sr.open(in, &err)) << err;
	EXPECT_EQ(sr.expectedFrames(), 3);
	dsp::ImageView l, r;
	uint64_t t = 0;
	for (int k = 0; k < 3; ++k) {
		ASSERT_EQ(sr.next(&l, &r, &t, &err), fw::StereoReader::Result::kFrame) << err;
		EXPECT_EQ(t, uint64_t(1000000 + k * 33333 + (k % 3) * 100));
	}
	EXPECT_EQ(sr.next(&l, &r, &t, &err), fw::StereoReader::Result::kEnd) << err;

	// Too few timestamps, non-increasing timestamps, one .ts missing.
	test::writeFile(dir + "/right.ts", "5\n6\n");
	fw::StereoReader a;
	ASSERT_TRUE(a.open(in, &err)) << err;
	fw::StereoReader::Result res;
	while ((res = a.next(&l, &r, &t, &err)) == fw::StereoReader::Result::kFrame) {
	}
	EXPECT_EQ(res, fw::StereoReader::Result::kError);
	EXPECT_EQ(err, dir + "/right.ts: no timestamp for frame 2");
	test::writeFile(dir + "/right.ts", "5\n5\n6\n");
	fw::StereoReader b;
	EXPECT_FALSE(b.open(in, &err));
	EXPECT_EQ(err, dir + "/right.ts:2: timestamp 5 does not increase");
	fs::remove(dir + "/right.ts");
	fw::StereoReader c;
	EXPECT_FALSE(c.open(in, &err));
	EXPECT_EQ(err, dir + "/right.ts: missing (the other view has timestamps)");
	fs::remove_all(dir);
}

TEST(Convert, LayoutsKeepLumaAndChroma)
{
	test::TinyTakeOptions opt;
	opt.width = 7; // odd width
	opt.height = 5;
	const std::vector<uint8_t> p = test::tinyFramePlanes(opt, 0, 0, false);
	// Put a distinct value at every sample.
	std::vector<uint8_t> q(p.size());
	for (size_t i = 0; i < q.size(); ++i)
		q[i] = uint8_t(i * 37 + 11);
	const dsp::ImageView src = fw::tightView(dsp::PixelFormat::kI422, q.data(), 7, 5);
	for (dsp::PixelFormat f : {dsp::PixelFormat::kYuyv, dsp::PixelFormat::kI422,
				   dsp::PixelFormat::kNv12, dsp::PixelFormat::kI420}) {
		std::vector<uint8_t> buf;
		dsp::ImageView out;
		fw::convertFrame(src, f, &buf, &out);
		EXPECT_EQ(buf.size(), size_t(fw::frameBytes(f, 7, 5)));
		const bool sub = f == dsp::PixelFormat::kNv12 || f == dsp::PixelFormat::kI420;
		for (int r = 0; r < 5; ++r)
			for (int c = 0; c < 7; ++c) {
				const dsp::Yuv8 a = dsp::sampleYuv(src, c, sub ? r & ~1 : r);
				const dsp::Yuv8 b = dsp::sampleYuv(out, c, r);
				EXPECT_EQ(dsp::sampleYuv(src, c, r).y, b.y);
				EXPECT_EQ(a.u, b.u);
				EXPECT_EQ(a.v, b.v);
			}
	}
	dsp::PixelFormat f;
	EXPECT_TRUE(fw::parseLayout("nv12", &f));
	EXPECT_EQ(f, dsp::PixelFormat::kNv12);
	EXPECT_FALSE(fw::parseLayout("rgb", &f));
}

} // namespace
