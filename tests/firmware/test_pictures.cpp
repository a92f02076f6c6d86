// Pictures of a replay (issue: "people would rather look than read"): `--overlay DIR` PNGs and
// the `--plot FILE.svg` trajectories, on a small rendered take with ground truth (tools/synth).
//
// Overlay: one PNG per chosen frame (frame_NNNNNN.png, every Nth), both camera images side by
// side at full size (a thin separator between); away from anything drawn the pixels are the camera's own (BT.601), and
// each measured marker gets its green status circle (radius 9-10 px) around its reprojected
// position in both halves. Plot: a well-formed SVG with one solid line per marker and axis,
// the truth dashed, and the per-frame error panel only when truth.csv is there.
#include <gtest/gtest.h>

#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/replay.hpp"
#include "calib/calibrate.hpp"
#include "dsp/geometry.hpp"
#include "pictures/overlay.hpp"
#include "take.hpp"
#include "tiny_take.hpp"
#include "support/synth_take.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using namespace mocapi;

struct Rgb8 {
	int w = 0, h = 0;
	std::vector<uint8_t> px;  // RGB rows
	const uint8_t *at(int x, int y) const { return &px[(size_t(y) * size_t(w) + size_t(x)) * 3]; }
};

// Reads an 8-bit RGB PNG with libpng's simplified API.
bool readPng(const std::string &path, Rgb8 *out)
{
	png_image im{};
	im.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&im, path.c_str()))
		return false;
	im.format = PNG_FORMAT_RGB;
	out->w = int(im.width);
	out->h = int(im.height);
	out->px.resize(PNG_IMAGE_SIZE(im));
	const bool ok = png_image_finish_read(&im, nullptr, out->px.data(), 0, nullptr) != 0;
	png_image_free(&im);
	return ok;
}

size_t count(const std::string &s, const std::string &what)
{
	size_t n = 0;
	for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1))
		++n;
	return n;
}

// What the test expects of one overlay frame, captured while the frame's buffers are live.
struct FrameSeen {
	uint32_t index = 0;
	double u[2][dsp::kNumMarkers] = {}, v[2][dsp::kNumMarkers] = {};
	bool measured[dsp::kNumMarkers] = {};
	// A pixel of each view far from every blob box and marker, and its camera colour.
	int qx[2] = {-1, -1}, qy[2] = {-1, -1};
	uint8_t qrgb[2][3] = {};
};

class Pictures : public ::testing::Test {
protected:
	void SetUp() override
	{
		dir_ = mocapi::test::tempPath("pictures").string();
		fs::remove_all(dir_);
		synth::SynthOptions so;
		so.outDir = dir_ + "/take";
		so.frames = 9;
		so.bvh = "002_05";
		so.background = "coffee";
		so.calibPoints = 24;
		so.quiet = true;
		std::string err;
		ASSERT_TRUE(mocapi::test::writeCalibratedTake(so, &err)) << err;
	}
	void TearDown() override { fs::remove_all(dir_); }

	int replay(fw::ReplayOptions ro)
	{
		ro.inputs.dir = dir_ + "/take";
		ro.csvPath = dir_ + "/poses.csv";
		ro.progress = false;
		std::FILE *devnull = std::fopen("/dev/null", "w");
		const int rc = fw::runReplay(ro, devnull, &err_);
		std::fclose(devnull);
		return rc;
	}

	std::string dir_, err_;
};

bool farFromDrawing(const dsp::DetectResult &det, const FrameSeen &s, int view, int x, int y)
{
	for (int c = 0; c < det.numClasses; ++c)
		for (int b = 0; b < det.cls[c].count; ++b) {
			const dsp::Blob &bl = det.cls[c].blob[b];
			const int r = int(bl.rim.rQ16 >> 16) + 4;  // rim circle, box, cross
			if (x >= bl.x0 - r && x <= bl.x1 + r && y >= bl.y0 - r && y <= bl.y1 + r)
				return false;
		}
	for (int m = 0; m < dsp::kNumMarkers; ++m)  // circles, labels to the right
		if (x >= s.u[view][m] - 14 && x <= s.u[view][m] + 40 && std::abs(y - s.v[view][m]) <= 14)
			return false;
	return true;
}

TEST_F(Pictures, OverlayShowsTheCameraImagesAndTheMeasuredMarkers)
{
	std::vector<FrameSeen> seen;
	fw::ReplayOptions ro;
	ro.overlayDir = dir_ + "/overlay";
	ro.overlayEvery = 4;
	ro.callbacks.push_back([&](const fw::FrameContext &ctx, std::string *) {
		if (ctx.index % 4 != 0)
			return true;
		FrameSeen s;
		s.index = ctx.index;
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			const dsp::MarkerEstimate &e = ctx.pose->markers[m];
			s.measured[m] = e.status == dsp::TrackStatus::kMeasured;
			for (int v = 0; v < 2; ++v) {
				int32_t u = 0, w = 0;
				EXPECT_TRUE(dsp::projectPoint(ctx.pipeline->camera(v), e.posMmQ16, &u, &w));
				s.u[v][m] = u / 65536.0;
				s.v[v][m] = w / 65536.0;
			}
		}
		for (int v = 0; v < 2; ++v) {
			const dsp::ImageView &im = ctx.view[v];
			for (int y = 20; y < im.height - 20 && s.qx[v] < 0; y += 37)
				for (int x = 20; x < im.width - 20; x += 41)
					if (farFromDrawing(*ctx.detect[v], s, v, x, y)) {
						s.qx[v] = x;
						s.qy[v] = y;
						fw::viewPixelRgb(im, x, y, s.qrgb[v]);
						break;
					}
		}
		seen.push_back(s);
		return true;
	});
	ASSERT_EQ(replay(ro), 0) << err_;

	ASSERT_EQ(seen.size(), 3u);  // frames 0, 4, 8 of 9
	size_t files = 0;
	for (const auto &e : fs::directory_iterator(dir_ + "/overlay"))
		files += e.path().extension() == ".png";
	EXPECT_EQ(files, 3u) << "one PNG per chosen frame, no others";
	for (const FrameSeen &s : seen) {
		char name[32];
		std::snprintf(name, sizeof(name), "/frame_%06u.png", unsigned(s.index));
		Rgb8 png;
		ASSERT_TRUE(readPng(dir_ + "/overlay" + name, &png)) << name;
		// Left | right at full size, a thin separator between them.
		const int gap = png.w - 2 * 640;
		ASSERT_GE(gap, 0);
		ASSERT_LE(gap, 16);
		ASSERT_EQ(png.h, 480);
		for (int v = 0; v < 2; ++v) {
			const int x0 = v * (640 + gap);
			// The camera image itself, untouched away from the drawing.
			ASSERT_GE(s.qx[v], 0) << "no undrawn pixel found, view " << v;
			const uint8_t *q = png.at(x0 + s.qx[v], s.qy[v]);
			for (int k = 0; k < 3; ++k)
				EXPECT_EQ(q[k], s.qrgb[v][k]) << name << " view " << v << " channel " << k;
			// A green ring around each measured marker: most of the points at radius 9.5 px.
			int measured = 0;
			for (int m = 0; m < dsp::kNumMarkers; ++m) {
				if (!s.measured[m])
					continue;
				++measured;
				int green = 0, n = 0;
				for (int a = 0; a < 32; ++a) {
					const double th = a * M_PI / 16;
					const int x = int(std::lround(s.u[v][m] + 9.5 * std::cos(th)));
					const int y = int(std::lround(s.v[v][m] + 9.5 * std::sin(th)));
					if (x < 0 || y < 0 || x >= 640 || y >= 480)
						continue;
					++n;
					const uint8_t *p = png.at(x0 + x, y);
					green += p[0] == 0 && p[1] == 255 && p[2] == 0;
				}
				EXPECT_GE(green * 4, n * 3) << name << " view " << v << " marker " << m << ": " << green
							    << " of " << n << " ring points green";
			}
			EXPECT_GE(measured, 4) << name << ": the take's markers are mostly in plain view";
		}
	}
}

TEST_F(Pictures, PlotHasALinePerMarkerAndAxisAndTheErrorPanelWithTruth)
{
	fw::ReplayOptions ro;
	ro.plotPath = dir_ + "/with-truth.svg";
	ASSERT_EQ(replay(ro), 0) << err_;
	fs::remove(dir_ + "/take/truth.csv");
	ro.plotPath = dir_ + "/no-truth.svg";
	ASSERT_EQ(replay(ro), 0) << err_;
	EXPECT_FALSE(fs::exists(dir_ + "/no-truth.svg.tmp"));

	for (const bool truth : {true, false}) {
		const std::string svg = test::readFile(dir_ + (truth ? "/with-truth.svg" : "/no-truth.svg"));
		ASSERT_EQ(svg.rfind("<svg ", 0), 0u) << "starts with the svg element";
		ASSERT_GE(svg.size(), 7u);
		EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
		EXPECT_EQ(count(svg, "<svg"), count(svg, "</svg>"));
		EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
		const size_t dashed = count(svg, "stroke-dasharray");
		const size_t lines = count(svg, "<polyline");
		EXPECT_EQ(dashed, truth ? 18u : 0u) << "the truth: 6 markers x 3 axes, dashed";
		// Every marker is measured in this take: at least one solid run per marker and axis.
		EXPECT_GE(lines - dashed, 18u + (truth ? 1u : 0u));
		for (const char *name : {"l_shoulder", "l_elbow", "l_hand", "r_shoulder", "r_elbow", "r_hand"})
			EXPECT_NE(svg.find(std::string(">") + name + "<"), std::string::npos) << name << " in the legend";
		EXPECT_EQ(svg.find("worst error (mm)") != std::string::npos, truth);
		EXPECT_EQ(count(svg, "points=''"), 0u) << "no empty lines";
	}
}

} // namespace
