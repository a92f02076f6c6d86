#include "take/config.hpp"

#include "io/ini.hpp"
#include "io/input_file.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace mocapi::fw {

namespace {

enum class Kind { kInt, kReal, kBool, kRange, kHue, kVec3, kPoint, kAxis, kYuvRange };

struct KeyDef {
	const char *key;
	Kind kind;
	double min, max;
	bool required;
};

struct SectionDef {
	const char *name;
	std::vector<KeyDef> keys;
	bool required;
};

const std::vector<SectionDef> &schema()
{
	static const std::vector<SectionDef> kSchema = [] {
		const std::vector<KeyDef> marker = {
		    {"hue", Kind::kHue, 0, 360, true},
		    {"saturation", Kind::kRange, 0, 100, true},
		    {"value", Kind::kRange, 0, 100, true},
		    {"radius_mm", Kind::kReal, 1, 500, false},
		};
		return std::vector<SectionDef>{
		    {"marker.shoulder", marker, true},
		    {"marker.elbow", marker, true},
		    {"marker.hand", marker, true},
		    {"body",
		     {{"left", Kind::kAxis, 0, 0, true}, {"rest", Kind::kVec3, -1e6, 1e6, true}},
		     true},
		    {"background",
		     {{"threshold", Kind::kInt, 0, 255, false},
		      {"luma_weight", Kind::kReal, 0, 1, false},
		      {"noise_gain", Kind::kReal, 0, 15, false},
		      {"track_gain", Kind::kInt, 0, 1, false},
		      {"marker_threshold", Kind::kInt, 0, 127, false},
		      {"marker_luma_weight", Kind::kReal, 0, 1, false},
		      {"marker_noise_gain", Kind::kReal, 0, 15, false},
		      {"marker_edge_luma", Kind::kInt, 0, 255, false},
		      {"frames", Kind::kInt, 0, 255, false}},
		     false},
		    {"detect",
		     {{"yuv_range", Kind::kYuvRange, 0, 0, false},
		      {"open_iterations", Kind::kInt, 0, 8, false},
		      {"close_iterations", Kind::kInt, 0, 8, false},
		      {"min_area", Kind::kInt, 0, 1 << 26, false}},
		     false},
		    {"tracker",
		     {{"max_ray_gap_mm", Kind::kReal, 0.1, 1000, false},
		      {"max_reproj_px", Kind::kReal, 0.1, 1000, false},
		      {"predict_ms", Kind::kReal, 0, 10000, false},
		      {"damp_ms", Kind::kReal, 1, 10000, false},
		      {"pred_gate_mm", Kind::kReal, 1, 10000, false},
		      {"bone_learn_frames", Kind::kInt, 1, 64, false},
		      {"bone_tolerance", Kind::kReal, 0, 1, false},
		      {"bone_tolerance_min_mm", Kind::kReal, 0, 1000, false},
		      {"midline_x_mm", Kind::kReal, -10000, 10000, false},
		      {"volume_min", Kind::kPoint, -30000, 30000, false},
		      {"volume_max", Kind::kPoint, -30000, 30000, false}},
		     false},
		    {"filter",
		     {{"one_euro", Kind::kBool, 0, 0, false},
		      {"min_cutoff_hz", Kind::kReal, 0.001, 1000, false},
		      {"beta", Kind::kReal, 0, 1000, false},
		      {"d_cutoff_hz", Kind::kReal, 0.001, 1000, false}},
		     false},
		};
	}();
	return kSchema;
}

bool toReal(const std::string &t, double *out)
{
	const std::string s = trim(t);
	if (s.empty())
		return false;
	const char *b = s.data();
	if (*b == '+')
		++b;
	auto r = std::from_chars(b, s.data() + s.size(), *out);
	return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*out);
}

std::string fmt(double v)
{
	std::ostringstream o;
	o.imbue(std::locale::classic());
	o << v;
	return o.str();
}

struct Value {
	std::string text;
	int line = 0;
};

struct Ctx {
	const std::string &file;
	std::string *err;
	bool fail(int line, const std::string &sec, const std::string &key,
		  const std::string &what) const
	{
		*err = file + ":" + std::to_string(line) + ": [" + sec + "]" +
		       (key.empty() ? "" : " " + key) + ": " + what;
		return false;
	}
};

// Parsed typed value of one key.
struct Typed {
	double a = 0, b = 0, c = 0;
	long long i = 0;
	bool flag = false;
};

bool convert(const Ctx &ctx, const std::string &sec, const KeyDef &k, const Value &v, Typed *t)
{
	const std::string range = "[" + fmt(k.min) + ", " + fmt(k.max) + "]";
	switch (k.kind) {
	case Kind::kInt: {
		const std::string s = trim(v.text);
		auto r = std::from_chars(s.data(), s.data() + s.size(), t->i);
		if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
			return ctx.fail(v.line, sec, k.key, "'" + v.text + "' is not an integer");
		if (double(t->i) < k.min || double(t->i) > k.max)
			return ctx.fail(v.line, sec, k.key,
					"value " + s + " out of range " + range);
		return true;
	}
	case Kind::kReal:
		if (!toReal(v.text, &t->a))
			return ctx.fail(v.line, sec, k.key, "'" + v.text + "' is not a number");
		if (t->a < k.min || t->a > k.max)
			return ctx.fail(v.line, sec, k.key,
					"value " + trim(v.text) + " out of range " + range);
		return true;
	case Kind::kBool: {
		const std::string s = trim(v.text);
		if (s == "on" || s == "true" || s == "yes" || s == "1")
			t->flag = true;
		else if (s == "off" || s == "false" || s == "no" || s == "0")
			t->flag = false;
		else
			return ctx.fail(v.line, sec, k.key, "'" + v.text + "' is not on/off");
		return true;
	}
	case Kind::kRange:
	case Kind::kHue: {
		const size_t dots = v.text.find("..");
		if (dots == std::string::npos || !toReal(v.text.substr(0, dots), &t->a) ||
		    !toReal(v.text.substr(dots + 2), &t->b))
			return ctx.fail(v.line, sec, k.key, "'" + v.text + "' is not a range A..B");
		if (t->a < k.min || t->a > k.max || t->b < k.min || t->b > k.max)
			return ctx.fail(v.line, sec, k.key,
					"range " + trim(v.text) + " outside " + range +
					    (k.kind == Kind::kHue ? " degrees" : " percent"));
		if (k.kind == Kind::kRange && t->a > t->b)
			return ctx.fail(v.line, sec, k.key,
					"empty range " + trim(v.text) + " (A > B)");
		if (k.kind == Kind::kHue && t->a == t->b)
			return ctx.fail(v.line, sec, k.key, "empty hue range " + trim(v.text));
		return true;
	}
	case Kind::kVec3:
	case Kind::kPoint: {
		std::string s = v.text;
		double x[3];
		int n = 0;
		size_t p = 0;
		for (;;) {
			const size_t c = s.find(',', p);
			const std::string part =
			    s.substr(p, c == std::string::npos ? std::string::npos : c - p);
			if (n == 3 || !toReal(part, &x[n]))
				return ctx.fail(v.line, sec, k.key,
						"'" + v.text + "' is not a vector x,y,z");
			++n;
			if (c == std::string::npos)
				break;
			p = c + 1;
		}
		if (n != 3)
			return ctx.fail(v.line, sec, k.key,
					"'" + v.text + "' is not a vector x,y,z");
		if (k.kind == Kind::kPoint) {
			for (double e : x)
				if (e < k.min || e > k.max)
					return ctx.fail(v.line, sec, k.key,
							"component outside " + range + " mm");
			t->a = x[0];
			t->b = x[1];
			t->c = x[2];
			return true;
		}
		const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
		if (!(len > 1e-9))
			return ctx.fail(v.line, sec, k.key, "zero-length direction");
		t->a = x[0] / len;
		t->b = x[1] / len;
		t->c = x[2] / len;
		return true;
	}
	case Kind::kYuvRange: {
		const std::string s = trim(v.text);
		if (s == "full")
			t->flag = true;
		else if (s == "limited")
			t->flag = false;
		else
			return ctx.fail(v.line, sec, k.key,
					"'" + v.text + "' must be limited or full");
		return true;
	}
	case Kind::kAxis: {
		const std::string s = trim(v.text);
		if (s == "+x" || s == "x")
			t->i = 1;
		else if (s == "-x")
			t->i = -1;
		else
			return ctx.fail(v.line, sec, k.key, "'" + v.text + "' must be +x or -x");
		return true;
	}
	}
	return false;
}

void apply(TakeConfig *c, const std::string &sec, const std::string &key, const Typed &t)
{
	for (int m = 0; m < 3; ++m) {
		static const char *kNames[3] = {"marker.shoulder", "marker.elbow", "marker.hand"};
		if (sec != kNames[m])
			continue;
		MarkerConfig &mc = c->marker[m];
		if (key == "hue") {
			mc.hsv.hueFrom = t.a;
			mc.hsv.hueTo = t.b;
		} else if (key == "saturation") {
			mc.hsv.satFrom = t.a;
			mc.hsv.satTo = t.b;
		} else if (key == "value") {
			mc.hsv.valFrom = t.a;
			mc.hsv.valTo = t.b;
		} else if (key == "radius_mm") {
			mc.radiusMm = t.a;
		}
		return;
	}
	const std::string k = sec + "." + key;
	if (k == "body.left")
		c->leftSign = int(t.i);
	else if (k == "body.rest") {
		c->rest[0] = t.a;
		c->rest[1] = t.b;
		c->rest[2] = t.c;
	} else if (k == "background.threshold")
		c->bgThreshold = int(t.i);
	else if (k == "background.luma_weight")
		c->bgLumaWeight = t.a;
	else if (k == "background.noise_gain")
		c->bgNoiseGain = t.a;
	else if (k == "background.track_gain")
		c->bgTrackGain = t.i != 0;
	else if (k == "background.marker_threshold")
		c->bgMarkerThreshold = int(t.i);
	else if (k == "background.marker_luma_weight")
		c->bgMarkerLumaWeight = t.a;
	else if (k == "background.marker_noise_gain")
		c->bgMarkerNoiseGain = t.a;
	else if (k == "background.marker_edge_luma")
		c->bgMarkerEdgeLuma = int(t.i);
	else if (k == "background.frames")
		c->bgFrames = int(t.i);
	else if (k == "detect.yuv_range")
		c->fullRange = t.flag;
	else if (k == "detect.open_iterations")
		c->openIterations = int(t.i);
	else if (k == "detect.close_iterations")
		c->closeIterations = int(t.i);
	else if (k == "detect.min_area")
		c->minAreaPx = int(t.i);
	else if (k == "tracker.max_ray_gap_mm")
		c->maxRayGapMm = t.a;
	else if (k == "tracker.max_reproj_px")
		c->maxReprojPx = t.a;
	else if (k == "tracker.predict_ms")
		c->predictMs = t.a;
	else if (k == "tracker.damp_ms")
		c->dampMs = t.a;
	else if (k == "tracker.pred_gate_mm")
		c->predGateMm = t.a;
	else if (k == "tracker.bone_learn_frames")
		c->boneLearnFrames = int(t.i);
	else if (k == "tracker.bone_tolerance")
		c->boneTolerance = t.a;
	else if (k == "tracker.bone_tolerance_min_mm")
		c->boneToleranceMinMm = t.a;
	else if (k == "tracker.midline_x_mm")
		c->midlineXMm = t.a;
	else if (k == "tracker.volume_min" || k == "tracker.volume_max") {
		double *d = k == "tracker.volume_min" ? c->volumeMin : c->volumeMax;
		d[0] = t.a;
		d[1] = t.b;
		d[2] = t.c;
	} else if (k == "filter.one_euro")
		c->oneEuro = t.flag;
	else if (k == "filter.min_cutoff_hz")
		c->minCutoffHz = t.a;
	else if (k == "filter.beta")
		c->beta = t.a;
	else if (k == "filter.d_cutoff_hz")
		c->dCutoffHz = t.a;
}

} // namespace

bool parseTakeConfig(const std::string &text, const std::string &fileName, TakeConfig *out,
		     std::string *err)
{
	const Ctx ctx{fileName, err};
	TakeConfig c;
	for (int m = 0; m < 3; ++m)
		c.marker[m].radiusMm = kDefaultRadiusMm[m];

	std::map<std::string, std::map<std::string, Value>> values;
	std::map<std::string, int> sectionLine;
	const SectionDef *current = nullptr;
	std::string curName;
	IniReader reader(text, IniComments::kInline);
	for (IniLine l; reader.next(&l);) {
		const int lineNo = l.number;
		const std::string &line = l.text;
		if (l.kind == IniLine::Kind::kSection) {
			if (!l.closed) {
				*err = fileName + ":" + std::to_string(lineNo) +
				       ": malformed section header '" + line + "'";
				return false;
			}
			curName = trim(l.inner);
			current = nullptr;
			for (const SectionDef &s : schema())
				if (curName == s.name)
					current = &s;
			if (!current) {
				*err = fileName + ":" + std::to_string(lineNo) +
				       ": unknown section [" + curName + "]";
				return false;
			}
			if (sectionLine.count(curName)) {
				*err = fileName + ":" + std::to_string(lineNo) +
				       ": duplicate section [" + curName + "] (first at line " +
				       std::to_string(sectionLine[curName]) + ")";
				return false;
			}
			sectionLine[curName] = lineNo;
			values[curName];
			continue;
		}
		if (l.kind != IniLine::Kind::kEntry) {
			*err = fileName + ":" + std::to_string(lineNo) +
			       ": expected 'key = value', got '" + line + "'";
			return false;
		}
		const std::string &key = l.key;
		if (!current) {
			*err = fileName + ":" + std::to_string(lineNo) + ": key '" + key +
			       "' outside any section";
			return false;
		}
		const KeyDef *def = nullptr;
		for (const KeyDef &k : current->keys)
			if (key == k.key)
				def = &k;
		if (!def)
			return ctx.fail(lineNo, curName, key, "unknown key");
		auto &sec = values[curName];
		if (sec.count(key))
			return ctx.fail(lineNo, curName, key,
					"duplicate key (first at line " +
					    std::to_string(sec[key].line) + ")");
		const Value v{l.value, lineNo};
		Typed t;
		if (!convert(ctx, curName, *def, v, &t))
			return false;
		apply(&c, curName, key, t);
		sec[key] = v;
	}
	for (const SectionDef &s : schema()) {
		auto it = values.find(s.name);
		if (it == values.end()) {
			if (s.required) {
				*err = fileName + ": missing section [" + s.name + "]";
				return false;
			}
			continue;
		}
		for (const KeyDef &k : s.keys)
			if (k.required && !it->second.count(k.key)) {
				*err = fileName + ":" + std::to_string(sectionLine[s.name]) +
				       ": [" + s.name + "] missing key " + k.key;
				return false;
			}
	}
	for (int i = 0; i < 3; ++i)
		if (c.volumeMin[i] >= c.volumeMax[i]) {
			const auto &t = values["tracker"];
			const int line = t.count("volume_max")	 ? t.at("volume_max").line
					 : t.count("volume_min") ? t.at("volume_min").line
								 : 0;
			*err = fileName + ":" + std::to_string(line) +
			       ": [tracker] volume_max: must exceed volume_min in every component";
			return false;
		}
	*out = c;
	return true;
}

bool loadTakeConfig(const std::string &path, TakeConfig *out, std::string *err)
{
	std::string text;
	if (!readTextFile(path, &text, err))
		return false;
	return parseTakeConfig(text, path, out, err);
}

} // namespace mocapi::fw
