#include "live/run_config.hpp"

#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "io/ini.hpp"
#include "io/input_file.hpp"
#include "live/board.hpp"
#include "take/y4m.hpp"

namespace mocapi::fw {

const char *sourceKindName(SourceKind k)
{
	switch (k) {
	case SourceKind::kReplay:
		return "replay";
	case SourceKind::kV4l2:
		return "v4l2";
	case SourceKind::kLibcamera:
		return "libcamera";
	}
	return "?";
}

namespace {

namespace fs = std::filesystem;

struct Item {
	std::string section, key, value;
	int line = 0;
};

// INI lines: "[section]", "key = value", comments from '#' or ';' to the end of the line.
// Duplicate sections or keys are errors.
bool splitIni(const std::string &text, const std::string &file, std::vector<Item> *items,
	      std::string *err)
{
	std::string section;
	std::set<std::string> sections, keys;
	IniReader reader(text, IniComments::kInline);
	for (IniLine l; reader.next(&l);) {
		const int n = l.number;
		const std::string &line = l.text;
		const std::string where = file + ":" + std::to_string(n) + ": ";
		if (l.kind == IniLine::Kind::kSection) {
			if (!l.closed || l.inner.empty()) {
				*err = where + "'" + line + "' is not a [section] line";
				return false;
			}
			section = trim(l.inner);
			if (!sections.insert(section).second) {
				*err = where + "[" + section + "]: duplicate section";
				return false;
			}
			continue;
		}
		if (l.kind != IniLine::Kind::kEntry) {
			*err = where + "'" + line + "' is not key = value";
			return false;
		}
		Item it{section, l.key, l.value, n};
		if (section.empty()) {
			*err = where + it.key + ": outside any [section]";
			return false;
		}
		if (it.key.empty()) {
			*err = where + "[" + section + "]: empty key";
			return false;
		}
		if (!keys.insert(section + "\n" + it.key).second) {
			*err = where + "[" + section + "] " + it.key + ": duplicate key";
			return false;
		}
		items->push_back(it);
	}
	return true;
}

std::string resolve(const std::string &base, const std::string &p)
{
	if (p.empty() || p[0] == '/')
		return p;
	const fs::path dir = fs::path(base).parent_path();
	return dir.empty() ? p : (dir / p).string();
}

bool parseInt(const std::string &v, long long lo, long long hi, long long *out)
{
	long long x = 0;
	const char *b = v.data(), *e = v.data() + v.size();
	const auto r = std::from_chars(b, e, x);
	if (r.ec != std::errc() || r.ptr != e || x < lo || x > hi)
		return false;
	*out = x;
	return true;
}

bool parseReal(const std::string &v, double lo, double hi, double *out)
{
	double x = 0;
	const char *b = v.data(), *e = v.data() + v.size();
	const auto r = std::from_chars(b, e, x);
	if (r.ec != std::errc() || r.ptr != e || !std::isfinite(x) || x < lo || x > hi)
		return false;
	*out = x;
	return true;
}

bool parseOnOff(const std::string &v, bool *out)
{
	if (v == "on" || v == "true" || v == "yes" || v == "1") {
		*out = true;
		return true;
	}
	if (v == "off" || v == "false" || v == "no" || v == "0") {
		*out = false;
		return true;
	}
	return false;
}

bool parsePixelFormat(std::string v, hal::PixelFormat *out)
{
	for (char &c : v)
		c = char(std::tolower(static_cast<unsigned char>(c)));
	static const std::map<std::string, hal::PixelFormat> kNames = {
	    {"yuyv", hal::PixelFormat::kYuyv}, {"uyvy", hal::PixelFormat::kUyvy},
	    {"nv12", hal::PixelFormat::kNv12}, {"nv21", hal::PixelFormat::kNv21},
	    {"i420", hal::PixelFormat::kI420}, {"yuv420", hal::PixelFormat::kI420},
	    {"i422", hal::PixelFormat::kI422}, {"mjpeg", hal::PixelFormat::kMjpeg},
	};
	const auto it = kNames.find(v);
	if (it == kNames.end())
		return false;
	*out = it->second;
	return true;
}

// What a board file contributes (boards/README.md, read by live/board.hpp).
struct Board {
	std::string cameraKind[2], cameraValue[2]; // "device" | "libcamera" | "replay"
	std::map<std::string, std::string> video;
	bool haveGpio[2] = {false, false}; // status-led, button
	hal::GpioLineSpec gpio[2];
	std::string serial, udp;
};

bool loadBoard(const std::string &path, Board *b, std::string *err)
{
	BoardConf conf;
	if (!loadBoardConf(path, &conf, err))
		return false;
	const char *cams[2] = {"camera.left", "camera.right"};
	for (int v = 0; v < 2; ++v)
		for (const char *k : {"device", "libcamera", "replay"})
			if (const std::string *x = conf.find(std::string(cams[v]) + "." + k)) {
				b->cameraKind[v] = k;
				b->cameraValue[v] = *x;
			}
	for (const char *k : {"width", "height", "fps", "format"})
		if (const std::string *x = conf.find(std::string("video.") + k))
			b->video[k] = *x;
	// The roles in use; chip "fake" gives in-process lines (hal/gpio.hpp).
	const char *roles[2] = {"status-led", "button"};
	for (int r = 0; r < 2; ++r) {
		if (!conf.find(std::string("gpio.") + roles[r] + ".chip") &&
		    !conf.find(std::string("gpio.") + roles[r] + ".line"))
			continue;
		if (!boardGpioLine(conf, roles[r], &b->gpio[r], err))
			return false;
		b->haveGpio[r] = true;
	}
	const std::string *dev = conf.find("serial.device");
	if (dev && *dev != "fake") {
		b->serial = *dev;
		if (const std::string *baud = conf.find("serial.baud"))
			b->serial += "@" + *baud;
	}
	const std::string *host = conf.find("udp.host"), *port = conf.find("udp.port");
	if (host && port)
		b->udp = *host + ":" + *port;
	return true;
}

const std::map<std::string, std::set<std::string>> &schema()
{
	static const std::map<std::string, std::set<std::string>> kSchema = {
	    {"run",
	     {"board", "calibration", "detection", "background", "start", "background_frames",
	      "status_interval_s"}},
	    {"camera.left", {"source", "device", "input", "file", "timestamps", "empty"}},
	    {"camera.right", {"source", "device", "input", "file", "timestamps", "empty"}},
	    {"replay", {"take", "pace", "loop"}},
	    {"video", {"width", "height", "fps", "format"}},
	    {"controls", {"exposure_us", "gain", "white_balance_k", "power_line", "extra"}},
	    {"pairing", {"max_skew_ms"}},
	    {"output", {"udp", "udp_bind", "serial", "vmc", "bvh", "bvh_frames"}},
	};
	return kSchema;
}

} // namespace

bool parseRunConfig(const std::string &text, const std::string &file, RunConfig *out,
		    std::string *err)
{
	*out = RunConfig{};
	out->path = file;
	std::vector<Item> items;
	if (!splitIni(text, file, &items, err))
		return false;
	std::map<std::string, std::map<std::string, Item>> sec;
	for (const Item &it : items) {
		const std::string where =
		    file + ":" + std::to_string(it.line) + ": [" + it.section + "]";
		const auto s = schema().find(it.section);
		if (s == schema().end()) {
			*err = where + ": unknown section";
			return false;
		}
		if (!s->second.count(it.key)) {
			*err = where + " " + it.key + ": unknown key";
			return false;
		}
		sec[it.section][it.key] = it;
	}
	auto bad = [&](const Item &it, const std::string &what) {
		*err = file + ":" + std::to_string(it.line) + ": [" + it.section + "] " + it.key +
		       ": " + what + " (got '" + it.value + "')";
		return false;
	};
	auto get = [&](const char *s, const char *k) -> const Item * {
		const auto a = sec.find(s);
		if (a == sec.end())
			return nullptr;
		const auto b = a->second.find(k);
		return b == a->second.end() ? nullptr : &b->second;
	};

	// The board file: given, or the one installed next to the program.
	Board board;
	if (const Item *b = get("run", "board")) {
		out->boardPath = resolve(file, b->value);
		if (!fs::is_regular_file(out->boardPath))
			return bad(*b, "no such board file");
		if (!loadBoard(out->boardPath, &board, err))
			return false;
	}

	// [run]
	if (const Item *it = get("run", "calibration"))
		out->calibration = resolve(file, it->value);
	if (const Item *it = get("run", "detection"))
		out->detection = resolve(file, it->value);
	if (const Item *it = get("run", "background"))
		out->backgroundDir = resolve(file, it->value);
	if (const Item *it = get("run", "start")) {
		if (it->value != "tracking" && it->value != "idle")
			return bad(*it, "'tracking' or 'idle'");
		out->startTracking = it->value == "tracking";
	}
	if (const Item *it = get("run", "background_frames")) {
		long long v = 0;
		if (!parseInt(it->value, 1, 255, &v))
			return bad(*it, "frames 1..255");
		out->backgroundFrames = int(v);
	}
	if (const Item *it = get("run", "status_interval_s")) {
		double v = 0;
		if (!parseReal(it->value, 0.1, 3600, &v))
			return bad(*it, "seconds 0.1..3600");
		out->statusIntervalNs = uint64_t(std::llround(v * 1e9));
	}

	// [video]: the board's defaults, then this file's.
	auto videoValue = [&](const char *k, std::string *v, const Item **it) {
		*it = get("video", k);
		if (*it) {
			*v = (*it)->value;
			return true;
		}
		const auto b = board.video.find(k);
		if (b == board.video.end())
			return false;
		*v = b->second;
		return true;
	};
	{
		std::string v;
		const Item *it = nullptr;
		Item boardItem{"video", "", "", 0};
		auto badVideo = [&](const char *k, const std::string &what) {
			if (it)
				return bad(*it, what);
			*err =
			    out->boardPath + ": [video] " + k + ": " + what + " (got '" + v + "')";
			return false;
		};
		long long n = 0;
		if (videoValue("width", &v, &it)) {
			if (!parseInt(v, 1, kMaxFrameDim, &n))
				return badVideo("width", "pixels 1..16384");
			out->video.width = int32_t(n);
		}
		if (videoValue("height", &v, &it)) {
			if (!parseInt(v, 1, kMaxFrameDim, &n))
				return badVideo("height", "pixels 1..16384");
			out->video.height = int32_t(n);
		}
		if (videoValue("fps", &v, &it)) {
			int num = 0, den = 0;
			if (!parseFps(v, &num, &den))
				return badVideo("fps", "a frame rate (30, 30000:1001, 29.97)");
			out->video.fpsNum = num;
			out->video.fpsDen = den;
		}
		if (videoValue("format", &v, &it)) {
			if (!parsePixelFormat(v, &out->video.format))
				return badVideo(
				    "format",
				    "yuyv, uyvy, nv12, nv21, i420 (yuv420), i422 or mjpeg");
			out->video.wire = out->video.format;
			out->formatSet = true;
		}
	}

	// [controls]
	if (const Item *it = get("controls", "exposure_us")) {
		long long v = 0;
		if (!parseInt(it->value, 1, 10'000'000, &v))
			return bad(*it, "microseconds 1..10000000");
		out->controls.exposureUs = int32_t(v);
	}
	if (const Item *it = get("controls", "gain")) {
		long long v = 0;
		if (!parseInt(it->value, 0, 1'000'000, &v))
			return bad(*it, "0..1000000 (driver units)");
		out->controls.gain = int32_t(v);
	}
	if (const Item *it = get("controls", "white_balance_k")) {
		long long v = 0;
		if (!parseInt(it->value, 1000, 20000, &v))
			return bad(*it, "kelvin 1000..20000");
		out->controls.whiteBalanceK = int32_t(v);
	}
	if (const Item *it = get("controls", "power_line")) {
		using P = CameraControls::PowerLine;
		if (it->value == "50")
			out->controls.powerLine = P::k50Hz;
		else if (it->value == "60")
			out->controls.powerLine = P::k60Hz;
		else if (it->value == "off")
			out->controls.powerLine = P::kOff;
		else
			return bad(*it, "50, 60 or off");
	}

	if (const Item *it = get("controls", "extra")) {
		// "ID=VALUE, ID=VALUE": IDs decimal or 0x hexadecimal.
		std::stringstream list(it->value);
		std::string entry;
		while (std::getline(list, entry, ',')) {
			entry = trim(entry);
			const size_t eq = entry.find('=');
			long long id = 0, v = 0;
			const std::string ids =
			    eq == std::string::npos ? "" : trim(entry.substr(0, eq));
			const bool hex =
			    ids.size() > 2 && ids[0] == '0' && (ids[1] == 'x' || ids[1] == 'X');
			const char *b = ids.data() + (hex ? 2 : 0), *e = ids.data() + ids.size();
			const auto r = std::from_chars(b, e, id, hex ? 16 : 10);
			if (eq == std::string::npos || r.ec != std::errc() || r.ptr != e ||
			    id <= 0 || id > 0xFFFFFFFFll ||
			    !parseInt(trim(entry.substr(eq + 1)), INT32_MIN, INT32_MAX, &v))
				return bad(*it, "ID=VALUE, ... (IDs decimal or 0x hexadecimal)");
			if (out->controls.extraCount >= CameraControls::kMaxExtra)
				return bad(*it, "at most " +
						    std::to_string(CameraControls::kMaxExtra) +
						    " controls");
			out->controls.extra[out->controls.extraCount++] = {uint32_t(id),
									   int32_t(v)};
		}
	}

	// [pairing]
	if (const Item *it = get("pairing", "max_skew_ms")) {
		double v = 0;
		if (!parseReal(it->value, 0, 1000, &v))
			return bad(*it, "milliseconds 0..1000");
		out->maxSkewNs = uint64_t(std::llround(v * 1e6));
	}

	// [output]: this file's, else the board's; "off" turns one off.
	out->udp = board.udp;
	out->serial = board.serial;
	if (const Item *it = get("output", "udp"))
		out->udp = it->value == "off" ? "" : it->value;
	if (const Item *it = get("output", "udp_bind"))
		out->udpBind = it->value;
	if (const Item *it = get("output", "serial"))
		out->serial = it->value == "off" ? "" : it->value;
	if (const Item *it = get("output", "vmc"))
		out->vmc = it->value == "off" ? "" : it->value;
	if (const Item *it = get("output", "bvh"))
		out->bvh = it->value == "off" ? "" : resolve(file, it->value);
	if (const Item *it = get("output", "bvh_frames")) {
		long long v = 0;
		if (!parseInt(it->value, 1, 10'000'000, &v))
			return bad(*it, "frames 1..10000000");
		out->bvhFrames = uint32_t(v);
	}

	// [replay]
	std::string take;
	if (const Item *it = get("replay", "take"))
		take = resolve(file, it->value);
	if (const Item *it = get("replay", "pace")) {
		if (it->value != "realtime" && it->value != "max")
			return bad(*it, "'realtime' or 'max'");
		out->realtime = it->value == "realtime";
	}
	if (const Item *it = get("replay", "loop")) {
		if (!parseOnOff(it->value, &out->loop))
			return bad(*it, "on or off");
	}

	// The cameras.
	const char *cams[2] = {"camera.left", "camera.right"};
	const char *streams[2] = {"left", "right"};
	for (int v = 0; v < 2; ++v) {
		CameraConfig &c = out->camera[v];
		const Item *src = get(cams[v], "source");
		std::string kind;
		if (src)
			kind = src->value;
		else if (board.cameraKind[v] == "device")
			kind = "v4l2";
		else if (!board.cameraKind[v].empty())
			kind = board.cameraKind[v];
		else if (!take.empty())
			kind = "replay";
		if (kind == "replay")
			c.kind = SourceKind::kReplay;
		else if (kind == "v4l2")
			c.kind = SourceKind::kV4l2;
		else if (kind == "libcamera")
			c.kind = SourceKind::kLibcamera;
		else if (src)
			return bad(*src, "replay, v4l2 or libcamera");
		else {
			*err = file + ": missing [" + cams[v] +
			       "] source (and the board names no camera)";
			return false;
		}
		const Item *dev = get(cams[v], "device");
		if (c.kind == SourceKind::kReplay) {
			const std::string stream =
			    board.cameraKind[v] == "replay" ? board.cameraValue[v] : streams[v];
			const Item *f = get(cams[v], "file");
			if (f)
				c.file = resolve(file, f->value);
			else if (!take.empty())
				c.file = take + "/" + stream + ".y4m";
			else {
				*err = file + ": missing [" + cams[v] + "] file (or [replay] take)";
				return false;
			}
			if (const Item *t = get(cams[v], "timestamps"))
				c.timestamps = t->value == "none" ? "" : resolve(file, t->value);
			else if (!take.empty() && fs::exists(take + "/" + stream + ".ts"))
				c.timestamps = take + "/" + stream + ".ts";
			if (const Item *e = get(cams[v], "empty"))
				c.empty = resolve(file, e->value);
			else if (!take.empty())
				c.empty = take + "/" + stream + "_bg.y4m";
			if (dev)
				return bad(*dev, "a replay camera has a file, not a device");
			if (const Item *in = get(cams[v], "input"))
				return bad(*in, "a replay camera has a file, not a device");
		} else {
			for (const char *k : {"file", "timestamps", "empty"})
				if (const Item *it = get(cams[v], k))
					return bad(*it,
						   std::string("only a replay camera has a ") + k);
			if (const Item *in = get(cams[v], "input")) {
				long long n = 0;
				if (c.kind != SourceKind::kV4l2 || !parseInt(in->value, 0, 255, &n))
					return bad(*in, "a V4L2 input index 0..255");
				c.input = int32_t(n);
			}
			if (dev)
				c.device = dev->value;
			else if (board.cameraKind[v] ==
				 (c.kind == SourceKind::kV4l2 ? "device" : "libcamera"))
				c.device = board.cameraValue[v];
			else {
				*err = file + ": missing [" + cams[v] +
				       "] device (and the board names none)";
				return false;
			}
		}
	}

	if (out->calibration.empty() && !take.empty())
		out->calibration = take + "/calib.txt";
	if (out->detection.empty() && !take.empty())
		out->detection = take + "/mocapi.conf";
	if (out->calibration.empty()) {
		*err = file + ": missing [run] calibration";
		return false;
	}
	if (out->detection.empty()) {
		*err = file + ": missing [run] detection (a mocapi.conf with the marker colours)";
		return false;
	}
	if (out->backgroundDir.empty()) {
		*err = file +
		       ": missing [run] background (the directory of left_bg.y4m, right_bg.y4m)";
		return false;
	}
	out->haveLed = board.haveGpio[0];
	out->led = board.gpio[0];
	out->haveButton = board.haveGpio[1];
	out->button = board.gpio[1];
	return true;
}

bool loadRunConfig(const std::string &path, RunConfig *out, std::string *err)
{
	std::string text;
	if (!readTextFile(path, &text, err))
		return false;
	return parseRunConfig(text, path, out, err);
}

} // namespace mocapi::fw
