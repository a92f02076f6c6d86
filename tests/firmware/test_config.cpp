// mocapi.conf parsing: defaults, every kind of value, every error with file:line.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "app/dsp_config.hpp"
#include "take/config.hpp"
#include "tiny_take.hpp"

namespace {

using namespace mocapi;

const std::string kMinimal = test::tinyConfig();

std::string parseErr(const std::string &text)
{
	fw::TakeConfig c;
	std::string err;
	EXPECT_FALSE(fw::parseTakeConfig(text, "take/mocapi.conf", &c, &err)) << text;
	return err;
}

TEST(TakeConfig, MinimalFileGetsDocumentedDefaults)
{
	fw::TakeConfig c;
	std::string err;
	ASSERT_TRUE(fw::parseTakeConfig(kMinimal, "mocapi.conf", &c, &err)) << err;
	EXPECT_EQ(c.marker[0].hsv.hueFrom, 190);
	EXPECT_EQ(c.marker[0].hsv.hueTo, 225);
	EXPECT_EQ(c.marker[2].hsv.satFrom, 40);
	EXPECT_EQ(c.marker[0].radiusMm, 20);
	EXPECT_EQ(c.marker[2].radiusMm, 35);
	EXPECT_EQ(c.leftSign, 1);
	EXPECT_EQ(c.rest[1], -1);
	EXPECT_EQ(c.bgThreshold, 20);
	EXPECT_EQ(c.openIterations, 0);  // off: it erases the thin ring of a partly hidden ball
	EXPECT_EQ(c.minAreaPx, 12);
	EXPECT_EQ(c.maxRayGapMm, 15);
	EXPECT_EQ(c.predictMs, 150);
	EXPECT_TRUE(c.oneEuro);
	// The defaults match the tracker's documented ones.
	const dsp::TrackerConfig t = fw::makeTrackerConfig(c);
	const dsp::TrackerConfig d;
	EXPECT_EQ(t.maxRayGapMmQ16, d.maxRayGapMmQ16);
	EXPECT_EQ(t.maxReprojPxQ16, d.maxReprojPxQ16);
	EXPECT_EQ(t.predictUs, d.predictUs);
	EXPECT_EQ(t.dampUs, d.dampUs);
	EXPECT_EQ(t.predGateMmQ16, d.predGateMmQ16);
	EXPECT_EQ(t.boneTolMinMmQ16, d.boneTolMinMmQ16);
	EXPECT_EQ(t.restQ30.y, -dsp::kOneQ30);
	EXPECT_EQ(t.oneEuro.minCutoffHzQ16, d.oneEuro.minCutoffHzQ16);
	EXPECT_EQ(t.oneEuro.betaQ16, d.oneEuro.betaQ16);
	EXPECT_EQ(t.oneEuro.dCutoffHzQ16, d.oneEuro.dCutoffHzQ16);
	EXPECT_EQ(t.boneTolRatioQ16, d.boneTolRatioQ16);
	EXPECT_EQ(t.boneLearnFrames, d.boneLearnFrames);
	for (int i = 0; i < 3; ++i)
		EXPECT_EQ(t.markerRadiusMmQ16[i], d.markerRadiusMmQ16[i]);
}

// take/README.md's tables, written out as explicit keys, give the configuration a file
// without them gets: the documented defaults are the code's (which are dsp's own).
TEST(TakeConfig, DocumentedDefaultsAreTheCodes)
{
	std::ifstream in(MOCAPI_SOURCE_DIR "/firmware/src/take/README.md");
	ASSERT_TRUE(in) << "take/README.md not found";
	std::map<std::string, std::string> sections;  // name -> "key = default" lines
	std::vector<std::string> current;
	const std::regex heading(R"(^#+ (.*))"), name(R"(`\[([a-z.]+)\]`)");
	const std::regex row(R"(^\| `([a-z_]+)` \| (?:(?:yes|no) \| )?([^|]*?) ?\|)");
	int keys = 0;
	for (std::string line; std::getline(in, line);) {
		std::smatch m;
		if (std::regex_search(line, m, heading)) {
			current.clear();
			const std::string h = m[1];
			for (std::sregex_iterator i(h.begin(), h.end(), name), e; i != e; ++i)
				if ((*i)[1] != "body")  // required keys only, no defaults column
					current.push_back((*i)[1]);
			continue;
		}
		if (current.empty() || !std::regex_search(line, m, row) || m[2].str().empty())
			continue;
		// One default for all the heading's sections, or one each ("20 / 20 / 35").
		std::vector<std::string> values;
		std::stringstream parts(m[2].str());
		for (std::string v; std::getline(parts, v, '/');)
			values.push_back(v);
		for (size_t k = 0; k < current.size(); ++k)
			sections[current[k]] += m[1].str() + " = " + values[values.size() == 1 ? 0 : k] + "\n";
		++keys;
	}
	EXPECT_GE(keys, 26) << "take/README.md's key tables were not found";

	// The minimal file with every documented default inserted into (or added as) its section.
	std::string text = kMinimal;
	for (const auto &[sec, lines] : sections) {
		const std::string header = "[" + sec + "]\n";
		const size_t at = text.find(header);
		if (at == std::string::npos)
			text += header + lines;
		else
			text.insert(at + header.size(), lines);
	}
	fw::TakeConfig doc, code;
	std::string err;
	ASSERT_TRUE(fw::parseTakeConfig(text, "documented.conf", &doc, &err)) << err << "\n" << text;
	ASSERT_TRUE(fw::parseTakeConfig(kMinimal, "minimal.conf", &code, &err)) << err;
	for (int m = 0; m < 3; ++m)
		EXPECT_EQ(doc.marker[m].radiusMm, code.marker[m].radiusMm) << m;
	EXPECT_EQ(doc.bgThreshold, code.bgThreshold);
	EXPECT_EQ(doc.bgLumaWeight, code.bgLumaWeight);
	EXPECT_EQ(doc.bgNoiseGain, code.bgNoiseGain);
	EXPECT_EQ(doc.bgTrackGain, code.bgTrackGain);
	EXPECT_EQ(doc.bgMarkerThreshold, code.bgMarkerThreshold);
	EXPECT_EQ(doc.bgFrames, code.bgFrames);
	EXPECT_EQ(doc.fullRange, code.fullRange);
	EXPECT_EQ(doc.openIterations, code.openIterations);
	EXPECT_EQ(doc.closeIterations, code.closeIterations);
	EXPECT_EQ(doc.minAreaPx, code.minAreaPx);
	EXPECT_EQ(doc.oneEuro, code.oneEuro);
	// Real-valued keys: the same fixed-point configuration (the documented 0.15 and the
	// code's 9830 / 2^16 are one q16 value).
	const dsp::TrackerConfig a = fw::makeTrackerConfig(doc), b = fw::makeTrackerConfig(code);
	EXPECT_EQ(a.maxRayGapMmQ16, b.maxRayGapMmQ16);
	EXPECT_EQ(a.maxReprojPxQ16, b.maxReprojPxQ16);
	EXPECT_EQ(a.predictUs, b.predictUs);
	EXPECT_EQ(a.dampUs, b.dampUs);
	EXPECT_EQ(a.predGateMmQ16, b.predGateMmQ16);
	EXPECT_EQ(a.boneLearnFrames, b.boneLearnFrames);
	EXPECT_EQ(a.boneTolRatioQ16, b.boneTolRatioQ16);
	EXPECT_EQ(a.boneTolMinMmQ16, b.boneTolMinMmQ16);
	EXPECT_EQ(a.midlineXMmQ16, b.midlineXMmQ16);
	EXPECT_EQ(a.volumeMinMmQ16.x, b.volumeMinMmQ16.x);
	EXPECT_EQ(a.volumeMinMmQ16.y, b.volumeMinMmQ16.y);
	EXPECT_EQ(a.volumeMinMmQ16.z, b.volumeMinMmQ16.z);
	EXPECT_EQ(a.volumeMaxMmQ16.x, b.volumeMaxMmQ16.x);
	EXPECT_EQ(a.volumeMaxMmQ16.y, b.volumeMaxMmQ16.y);
	EXPECT_EQ(a.volumeMaxMmQ16.z, b.volumeMaxMmQ16.z);
	EXPECT_EQ(a.oneEuro.minCutoffHzQ16, b.oneEuro.minCutoffHzQ16);
	EXPECT_EQ(a.oneEuro.betaQ16, b.oneEuro.betaQ16);
	EXPECT_EQ(a.oneEuro.dCutoffHzQ16, b.oneEuro.dCutoffHzQ16);
	dsp::ClassTableQ ta, tb;
	dsp::DetectConfig da, db;
	ASSERT_TRUE(fw::makeDetectConfig(doc, 64, 48, dsp::PixelFormat::kI422, &ta, &da, &err)) << err;
	ASSERT_TRUE(fw::makeDetectConfig(code, 64, 48, dsp::PixelFormat::kI422, &tb, &db, &err)) << err;
	EXPECT_EQ(da.background.threshold, db.background.threshold);
	EXPECT_EQ(da.background.lumaWeightQ8, db.background.lumaWeightQ8);
	EXPECT_EQ(da.background.noiseGainQ4, db.background.noiseGainQ4);
	// And the code's are the dsp configurations' own.
	const dsp::DetectConfig dspDefault;
	EXPECT_EQ(db.background.noiseGainQ4, dspDefault.background.noiseGainQ4);
	EXPECT_EQ(db.background.threshold, dspDefault.background.threshold);
	EXPECT_EQ(db.background.lumaWeightQ8, dspDefault.background.lumaWeightQ8);
	EXPECT_EQ(db.background.markerThreshold, dspDefault.background.markerThreshold);
	EXPECT_EQ(db.openIterations, dspDefault.openIterations);
	EXPECT_EQ(db.closeIterations, dspDefault.closeIterations);
	EXPECT_EQ(db.minBlobArea, dspDefault.minBlobArea);
}

TEST(TakeConfig, EveryKeyIsApplied)
{
	const std::string text =
	    kMinimal +
	    "[background]\nthreshold = 31 ; comment\nluma_weight = 0.5\nnoise_gain = 3\nframes = "
	    "4\n"
	    "[detect]\nyuv_range = full\nopen_iterations = 2\nclose_iterations = 0\nmin_area = 40\n"
	    "[tracker]\nmax_ray_gap_mm = 9.5\nmax_reproj_px = 2\npredict_ms = 80\ndamp_ms = 50\n"
	    "pred_gate_mm = 120\nbone_learn_frames = 10\nbone_tolerance = 0.1\n"
	    "bone_tolerance_min_mm = 15\nmidline_x_mm = -12.5\nvolume_min = -900,-800,-700\n"
	    "volume_max = 900, 1800 ,700\n"
	    "[filter]\none_euro = off\nmin_cutoff_hz = 2\nbeta = 0.01\nd_cutoff_hz = 1.5\n";
	fw::TakeConfig c;
	std::string err;
	ASSERT_TRUE(fw::parseTakeConfig(text, "mocapi.conf", &c, &err)) << err;
	EXPECT_EQ(c.bgThreshold, 31);
	EXPECT_EQ(c.bgFrames, 4);
	EXPECT_TRUE(c.fullRange);
	EXPECT_EQ(c.closeIterations, 0);
	EXPECT_EQ(c.minAreaPx, 40);
	EXPECT_EQ(c.boneLearnFrames, 10);
	EXPECT_EQ(c.volumeMax[1], 1800);
	EXPECT_FALSE(c.oneEuro);
	const dsp::TrackerConfig t = fw::makeTrackerConfig(c);
	EXPECT_EQ(t.maxRayGapMmQ16, 622592); // 9.5 * 2^16
	EXPECT_EQ(t.midlineXMmQ16, -819200); // -12.5 * 2^16
	EXPECT_EQ(t.predictUs, 80000u);
	EXPECT_EQ(t.volumeMinMmQ16.z, -700 * 65536);
	EXPECT_FALSE(t.oneEuro.enabled);
	EXPECT_EQ(t.oneEuro.betaQ16, 655); // round(0.01 * 2^16)
	dsp::ClassTableQ table;
	dsp::DetectConfig d;
	ASSERT_TRUE(fw::makeDetectConfig(c, 64, 48, dsp::PixelFormat::kYuyv, &table, &d, &err))
	    << err;
	EXPECT_EQ(d.table, &table);
	EXPECT_EQ(table.count, 3);
	EXPECT_EQ(table.range, dsp::YuvRange::kFull);
	EXPECT_EQ(d.background.threshold, 31);
	EXPECT_EQ(d.background.lumaWeightQ8, 128);
	EXPECT_EQ(d.background.noiseGainQ4, 48);
	EXPECT_EQ(d.openIterations, 2);
	EXPECT_EQ(d.minBlobArea, 40u);
	EXPECT_TRUE(d.useBackground);
}

TEST(TakeConfig, HueRangesMayWrapThroughRed)
{
	std::string text = kMinimal;
	text.replace(text.find("hue = 310..345"), 14, "hue = 350..10");
	fw::TakeConfig c;
	std::string err;
	ASSERT_TRUE(fw::parseTakeConfig(text, "mocapi.conf", &c, &err)) << err;
	EXPECT_EQ(c.marker[1].hsv.hueFrom, 350);
	EXPECT_EQ(c.marker[1].hsv.hueTo, 10);
	dsp::ClassTableQ table;
	dsp::DetectConfig d;
	ASSERT_TRUE(fw::makeDetectConfig(c, 64, 48, dsp::PixelFormat::kI420, &table, &d, &err))
	    << err;
	EXPECT_GT(table.box[1].hueLo, table.box[1].hueHi); // wrapping box
	EXPECT_TRUE(dsp::inBox(table.box[1], dsp::Hsv{0, 200, 200}));
	EXPECT_TRUE(dsp::inBox(table.box[1], dsp::Hsv{1530, 200, 200}));
	EXPECT_FALSE(dsp::inBox(table.box[1], dsp::Hsv{768, 200, 200}));
}

TEST(TakeConfig, ErrorsNameFileLineSectionAndKey)
{
	auto with = [](const std::string &from, const std::string &to) {
		std::string t = kMinimal;
		t.replace(t.find(from), from.size(), to);
		return t;
	};
	const struct {
		std::string text, expect;
	} cases[] = {
	    {kMinimal + "[body2]\n", "take/mocapi.conf:20: unknown section [body2]"},
	    {kMinimal + "[tracker]\nmax_gap = 3\n",
	     "take/mocapi.conf:21: [tracker] max_gap: unknown key"},
	    {with("hue = 40..70", "colour = 40..70"),
	     "take/mocapi.conf:13: [marker.hand] colour: unknown key"},
	    {with("hue = 40..70", "hue = 40..400"),
	     "take/mocapi.conf:13: [marker.hand] hue: range 40..400 outside [0, 360] degrees"},
	    {with("hue = 40..70", "hue = 40"),
	     "take/mocapi.conf:13: [marker.hand] hue: '40' is not a range A..B"},
	    {with("hue = 40..70", "hue = 40..40"), "[marker.hand] hue: empty hue range"},
	    {with("saturation = 40..100", "saturation = 80..20"),
	     "take/mocapi.conf:14: [marker.hand] saturation: empty range 80..20 (A > B)"},
	    {with("saturation = 40..100", "saturation = 0..150"),
	     "[marker.hand] saturation: range 0..150 outside [0, 100] percent"},
	    {with("saturation = 40..100", "saturation = a..b"),
	     "[marker.hand] saturation: 'a..b' is not a range"},
	    {with("value = 30..100\n\n[body]", "value = -5..100\n\n[body]"),
	     "[marker.hand] value: range -5..100 outside"},
	    {with("left = +x", "left = +y"),
	     "take/mocapi.conf:18: [body] left: '+y' must be +x or -x"},
	    {with("rest = 0,-1,0", "rest = 0,0,0"),
	     "take/mocapi.conf:19: [body] rest: zero-length direction"},
	    {with("rest = 0,-1,0", "rest = 0,-1"), "[body] rest: '0,-1' is not a vector x,y,z"},
	    {with("rest = 0,-1,0", "rest = 0,-1,0,1"), "[body] rest: '0,-1,0,1' is not a vector"},
	    {with("[body]\nleft = +x\nrest = 0,-1,0\n", ""),
	     "take/mocapi.conf: missing section [body]"},
	    {with("[marker.elbow]", "[marker.elbo]"),
	     "take/mocapi.conf:7: unknown section [marker.elbo]"},
	    {with("hue = 310..345\n", ""), "take/mocapi.conf:7: [marker.elbow] missing key hue"},
	    {kMinimal + "[detect]\nopen_iterations = 1.5\n",
	     "take/mocapi.conf:21: [detect] open_iterations: '1.5' is not an integer"},
	    {kMinimal + "[detect]\nopen_iterations = 99\n",
	     "[detect] open_iterations: value 99 out of range [0, 8]"},
	    {kMinimal + "[detect]\nyuv_range = wide\n",
	     "[detect] yuv_range: 'wide' must be limited or full"},
	    {kMinimal + "[tracker]\nmax_ray_gap_mm = 3mm\n",
	     "[tracker] max_ray_gap_mm: '3mm' is not a number"},
	    {kMinimal + "[tracker]\nmax_ray_gap_mm = nan\n",
	     "[tracker] max_ray_gap_mm: 'nan' is not a number"},
	    {kMinimal + "[tracker]\nvolume_min = 0,0,0\nvolume_max = 10,0,10\n",
	     "take/mocapi.conf:22: [tracker] volume_max: must exceed volume_min"},
	    {kMinimal + "[filter]\none_euro = maybe\n", "[filter] one_euro: 'maybe' is not on/off"},
	    {kMinimal + "[background]\nthreshold = 1\nthreshold = 2\n",
	     "take/mocapi.conf:22: [background] threshold: duplicate key (first at line 21)"},
	    {kMinimal + "[body]\n",
	     "take/mocapi.conf:20: duplicate section [body] (first at line 17)"},
	    {"hue = 1..2\n" + kMinimal, "take/mocapi.conf:1: key 'hue' outside any section"},
	    {kMinimal + "[detect\n", "take/mocapi.conf:20: malformed section header '[detect'"},
	    {kMinimal + "[detect]\njust words\n",
	     "take/mocapi.conf:21: expected 'key = value', got 'just words'"},
	};
	for (const auto &c : cases) {
		const std::string err = parseErr(c.text);
		EXPECT_NE(err.find(c.expect), std::string::npos)
		    << "expected: " << c.expect << "\n     got: " << err;
	}
}

TEST(TakeConfig, LoadNamesTheFile)
{
	fw::TakeConfig c;
	std::string err;
	EXPECT_FALSE(fw::loadTakeConfig("/nonexistent/mocapi.conf", &c, &err));
	EXPECT_EQ(err, "/nonexistent/mocapi.conf: cannot open: No such file or directory");
}

} // namespace
