#include "app/setup.hpp"

#include <filesystem>

#include "hal/files.hpp"
#include "hal/v4l2_source.hpp"
#include "io/input_file.hpp"
#include "io/output_guard.hpp"

namespace mocapi::fw {

namespace fs = std::filesystem;

namespace {

constexpr const char *kMarker = "# mocapi cameras: written by `mocapi setup`";
constexpr const char *kNames[2] = {"cam-left", "cam-right"};
constexpr const char *kSides[2] = {"left", "right"};

std::string trim(const std::string &s)
{
	const size_t a = s.find_first_not_of(" \t\r");
	if (a == std::string::npos)
		return "";
	return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string> splitLines(const std::string &text)
{
	std::vector<std::string> lines;
	size_t a = 0;
	while (a < text.size()) {
		size_t b = text.find('\n', a);
		if (b == std::string::npos)
			b = text.size();
		lines.push_back(text.substr(a, b - a));
		a = b + 1;
	}
	return lines;
}

// The section a header line opens ("" when the line is not a header).
std::string sectionOf(const std::string &line)
{
	const std::string t = trim(line);
	if (t.size() < 2 || t[0] != '[')
		return "";
	const size_t e = t.find(']');
	return e == std::string::npos ? "" : trim(t.substr(1, e - 1));
}

bool isComment(const std::string &t) { return !t.empty() && (t[0] == '#' || t[0] == ';'); }

// The key of a `key = value` line ("" for comments, headers and blank lines).
std::string keyOf(const std::string &line)
{
	const std::string t = trim(line);
	const size_t eq = t.find('=');
	if (t.empty() || isComment(t) || t[0] == '[' || eq == std::string::npos)
		return "";
	return trim(t.substr(0, eq));
}

// True for a commented-out `# key = ...` line.
bool isCommentedKey(const std::string &line, const std::string &key)
{
	std::string t = trim(line);
	if (!isComment(t))
		return false;
	t = trim(t.substr(t.find_first_not_of("#;")));
	const size_t eq = t.find('=');
	return eq != std::string::npos && trim(t.substr(0, eq)) == key;
}

// Where the value of a key line ends (before its trailing whitespace and comment).
std::string valueOf(const std::string &line, size_t *valueEnd)
{
	const size_t eq = line.find('=');
	size_t end = line.find_first_of("#;", eq);
	if (end == std::string::npos)
		end = line.size();
	while (end > eq + 1 && (line[end - 1] == ' ' || line[end - 1] == '\t' || line[end - 1] == '\r'))
		--end;
	*valueEnd = end;
	return trim(line.substr(eq + 1, end - eq - 1));
}

// A value udev compares exactly: no quotes, escapes, glob characters or control bytes.
bool udevLiteral(const std::string &v)
{
	if (v.empty())
		return false;
	for (unsigned char c : v)
		if (c < 0x20 || c == 0x7f || c == '"' || c == '\\' || c == '*' || c == '?' ||
		    c == '[' || c == ']' || c == '|')
			return false;
	return true;
}

bool readLine(std::FILE *in, std::string *line)
{
	line->clear();
	int c;
	while ((c = std::fgetc(in)) != EOF && c != '\n')
		*line += char(c);
	*line = trim(*line);
	return c != EOF || !line->empty();
}

struct Camera {
	std::string given; // the path the user named
	hal::DeviceIdentity id;
	std::string card; // from the listing ("" when not listed)
};

void describe(const Camera &c, std::FILE *out)
{
	std::fprintf(out, "       port   %s\n", c.id.idPath.empty() ? "(unknown)" : c.id.idPath.c_str());
	if (c.id.idSerial.empty())
		std::fprintf(out, "       serial (none)\n");
	else
		std::fprintf(out, "       serial %s%s\n", c.id.idSerial.c_str(),
			     c.id.idSerialShort.empty() ? " (no serial number: vendor and model only)" : "");
}

bool pickCameras(const SetupOptions &opt, hal::V4l2Io &io, std::FILE *in, std::FILE *out,
		 Camera cams[2], std::string *err)
{
	if (opt.left.empty() != opt.right.empty()) {
		*err = "setup: give both --left and --right, or neither (to pick from a list)";
		return false;
	}
	if (!opt.left.empty()) {
		for (int v = 0; v < 2; ++v) {
			cams[v].given = v ? opt.right : opt.left;
			if (!hal::identifyDevice(cams[v].given, opt.dirs, &cams[v].id, err)) {
				*err = "setup: " + *err;
				return false;
			}
		}
		return true;
	}
	std::vector<Camera> found;
	for (const hal::CameraInfo &c : hal::listCameras(io, opt.devDir)) {
		hal::DeviceIdentity id;
		std::string why;
		if (c.error.empty() && hal::identifyDevice(c.node, opt.dirs, &id, &why))
			found.push_back(Camera{c.node, std::move(id), c.card});
	}
	if (found.size() < 2) {
		*err = "setup: found " + std::to_string(found.size()) + " usable camera" +
		       (found.size() == 1 ? "" : "s") + " under " + opt.devDir +
		       " (`mocapi cameras` says more); plug in both and run setup again";
		return false;
	}
	std::fprintf(out, "Cameras:\n");
	for (size_t i = 0; i < found.size(); ++i) {
		std::fprintf(out, "  %zu) %s  \"%s\"\n", i + 1, found[i].id.node.c_str(),
			     found[i].card.c_str());
		describe(found[i], out);
	}
	for (int v = 0; v < 2; ++v) {
		for (;;) {
			std::fprintf(out, "%s camera [1-%zu]: ", v ? "Right" : "Left", found.size());
			std::fflush(out);
			std::string line;
			if (!readLine(in, &line)) {
				*err = "setup: stopped at the end of the input; nothing changed";
				return false;
			}
			const size_t n = line.size() < 4 && !line.empty() &&
						 line.find_first_not_of("0123456789") == std::string::npos
					     ? size_t(std::stoul(line))
					     : 0;
			if (n >= 1 && n <= found.size()) {
				cams[v] = found[n - 1];
				break;
			}
			std::fprintf(out, "  a number from 1 to %zu, please\n", found.size());
		}
	}
	return true;
}

bool chooseMatch(const SetupOptions &opt, bool interactive, std::FILE *in, std::FILE *out,
		 CameraMatch *by, std::string *err)
{
	std::string s = opt.by;
	while (s.empty() && interactive) {
		std::fprintf(out, "Name them by USB port or by serial number? [port/serial] (port): ");
		std::fflush(out);
		if (!readLine(in, &s)) {
			*err = "setup: stopped at the end of the input; nothing changed";
			return false;
		}
		if (s.empty())
			s = "path";
		if (s != "port" && s != "path" && s != "serial" && s != "p" && s != "s") {
			std::fprintf(out, "  port or serial, please\n");
			s.clear();
		}
	}
	*by = (s == "serial" || s == "s") ? CameraMatch::kSerial : CameraMatch::kPath;
	return true;
}

bool checkCameras(const Camera cams[2], CameraMatch by, std::string *err)
{
	if (cams[0].id.node == cams[1].id.node) {
		*err = "setup: left and right are the same device " + cams[0].id.node;
		return false;
	}
	for (int v = 0; v < 2; ++v) {
		const Camera &c = cams[v];
		const std::string who = c.given + (c.given == c.id.node ? "" : " (" + c.id.node + ")");
		if (c.id.index != 0) {
			*err = "setup: " + who +
			       (c.id.index < 0 ? " has no readable sysfs index attribute"
					       : " is node index " + std::to_string(c.id.index) +
						     " of its device, not the capture node (index 0)");
			return false;
		}
		const std::string &value = by == CameraMatch::kPath ? c.id.idPath : c.id.idSerial;
		if (value.empty()) {
			*err = "setup: " + who + ": udev knows no " +
			       (by == CameraMatch::kPath ? "ID_PATH (USB port)" : "ID_SERIAL");
			return false;
		}
		if (by == CameraMatch::kSerial && c.id.idSerialShort.empty()) {
			*err = "setup: " + who + " has no serial number (ID_SERIAL " + c.id.idSerial +
			       " names only vendor and model): name the cameras by port (--by path)";
			return false;
		}
		if (!udevLiteral(value)) {
			*err = "setup: " + who + ": '" + value + "' cannot be matched exactly by a udev rule";
			return false;
		}
	}
	const bool path = by == CameraMatch::kPath;
	if ((path ? cams[0].id.idPath == cams[1].id.idPath : cams[0].id.idSerial == cams[1].id.idSerial)) {
		*err = "setup: both cameras have " + std::string(path ? "ID_PATH " : "ID_SERIAL ") +
		       (path ? cams[0].id.idPath : cams[0].id.idSerial) +
		       (path ? "" : ": name them by port (--by path)");
		return false;
	}
	return true;
}

// One file to replace: its new text, whether it differs, the mode to give it.
struct Change {
	std::string path, text;
	bool changed = false;
	fs::perms mode = fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
			 fs::perms::others_read;
};

bool planRules(const SetupOptions &opt, const std::string &text, Change *c, std::string *err)
{
	c->path = opt.rulesPath;
	c->text = text;
	const std::string dir = fs::path(opt.rulesPath).parent_path().string();
	if (!hal::isDirectory(dir.empty() ? "." : dir)) {
		*err = "setup: " + dir + " does not exist (is udev installed?); nothing changed";
		return false;
	}
	const hal::FileInfo fi = hal::fileInfo(opt.rulesPath);
	if (fi.kind == hal::FileKind::kMissing) {
		c->changed = true;
		return true;
	}
	std::string old;
	if (!readTextFile(opt.rulesPath, &old, err))
		return false;
	if (old.compare(0, std::char_traits<char>::length(kMarker), kMarker) != 0) {
		*err = "setup: " + opt.rulesPath +
		       " exists and was not written by mocapi setup; nothing changed (move it away, "
		       "or give --rules FILE)";
		return false;
	}
	c->changed = old != text;
	return true;
}

bool planConfig(const SetupOptions &opt, Change *c, std::vector<std::string> *report,
		std::string *err)
{
	c->path = opt.configPath;
	if (!readTextFile(opt.configPath, &c->text, err)) {
		*err += " (the package installs /etc/mocapi/mocapi.conf; a source tree has "
			"firmware/src/live/run.conf.example)";
		return false;
	}
	std::error_code ec;
	c->mode = fs::status(opt.configPath, ec).permissions() & fs::perms::mask;
	for (int v = 0; v < 2; ++v) {
		const std::string section = std::string("camera.") + kSides[v];
		const std::string device = "/dev/mocapi/" + std::string(kNames[v]);
		for (const auto &[key, value] : {std::pair<const char *, std::string>{"device", device},
						 {"source", "v4l2"}}) {
			std::string old;
			if (setIniValue(&c->text, section, key, value, &old)) {
				c->changed = true;
				report->push_back("[" + section + "] " + key + " = " + value +
						  (old.empty() ? " (was not set)" : " (was " + old + ")"));
			}
		}
	}
	return true;
}

bool confirm(std::FILE *in, std::FILE *out, std::string *err)
{
	for (;;) {
		std::fprintf(out, "Write these? [y/n]: ");
		std::fflush(out);
		std::string a;
		if (!readLine(in, &a)) {
			*err = "setup: stopped at the end of the input; nothing changed";
			return false;
		}
		if (a == "y" || a == "yes")
			return true;
		if (a == "n" || a == "no") {
			*err = "setup: nothing changed";
			return false;
		}
	}
}

bool writeChanges(const std::vector<Change *> &changes, std::string *err)
{
	RunOutputs outs;
	for (Change *c : changes) {
		if (!c->changed)
			continue;
		std::string tmp;
		std::error_code ec;
		if (!outs.add(c->path, &tmp, err) || !writeText(tmp, c->text, err))
			return false;
		fs::permissions(tmp, c->mode, ec);
		if (ec) {
			*err = tmp + ": chmod: " + ec.message();
			return false;
		}
	}
	return outs.commit(err);
}

std::string resolveFrom(const std::string &configPath, const std::string &p)
{
	if (p.empty() || p[0] == '/')
		return p;
	return (fs::path(configPath).parent_path() / p).lexically_normal().string();
}

void printNextSteps(const SetupOptions &opt, const std::string &config, std::FILE *out)
{
	const std::string cfg = opt.configPath;
	std::string w = iniValue(config, "video", "width"), h = iniValue(config, "video", "height");
	const std::string size = w.empty() || h.empty() ? "WIDTHxHEIGHT" : w + "x" + h;
	if (w.empty() || h.empty())
		w = "WIDTH", h = "HEIGHT";
	std::string calib = resolveFrom(cfg, iniValue(config, "run", "calibration"));
	std::string detection = resolveFrom(cfg, iniValue(config, "run", "detection"));
	if (calib.empty())
		calib = "/etc/mocapi/calib.txt";
	if (detection.empty())
		detection = "/etc/mocapi/detection.conf";
	std::fprintf(out,
		     "\nNext steps (calibration: /usr/share/doc/mocapi/calibration.md; colours: "
		     "take-format.md):\n"
		     "  calibrate: measure 6 or more (better 24) points spread through the volume "
		     "the arms move in, and take one frame of each camera (v4l-utils):\n"
		     "    mkdir -p ~/calib\n");
	for (int v = 0; v < 2; ++v)
		std::fprintf(out,
			     "    v4l2-ctl -d /dev/mocapi/%s --set-fmt-video=width=%s,height=%s,"
			     "pixelformat=YUYV --stream-mmap --stream-count=1 --stream-to=$HOME/calib/%s.yuyv\n",
			     kNames[v], w.c_str(), h.c_str(), kSides[v]);
	std::fprintf(out,
		     "    # ~/calib/calib_points.csv: x,y,z,left_u,left_v,right_u,right_v per point "
		     "(world mm, pixels in the two frames)\n"
		     "    mocapi calibrate ~/calib --size %s\n"
		     "    sudo cp ~/calib/calib.txt %s\n"
		     "  colours: record a short take of the actor, look at it, narrow the boxes in %s:\n"
		     "    mocapi record ~/colours --config %s --frames 300\n"
		     "    mocapi replay ~/colours --overlay ~/colours/overlay\n"
		     "  background, with the scene empty:\n"
		     "    sudo mocapi background --config %s\n"
		     "    (or start the service without background files: it learns the scene first, "
		     "the LED blinking slowly)\n",
		     size.c_str(), calib.c_str(), detection.c_str(), cfg.c_str(), cfg.c_str());
}

} // namespace

const char *cameraRulesMarker() { return kMarker; }

std::string cameraRulesText(const std::vector<CameraRule> &rules)
{
	std::string t = std::string(kMarker) +
			" (run it again to change them).\n"
			"# Each camera's capture node (ATTR{index} 0; a UVC camera's second node "
			"carries metadata)\n"
			"# gets a stable name under /dev/mocapi, matched by its USB port (ID_PATH) or "
			"serial (ID_SERIAL).\n";
	for (const CameraRule &r : rules)
		t += std::string("SUBSYSTEM==\"video4linux\", ATTR{index}==\"0\", ENV{") +
		     (r.by == CameraMatch::kPath ? "ID_PATH" : "ID_SERIAL") + "}==\"" + r.value +
		     "\", SYMLINK+=\"mocapi/" + r.name + "\", GROUP=\"video\"\n";
	return t;
}

std::string iniValue(const std::string &text, const std::string &section, const std::string &key)
{
	std::string cur;
	for (const std::string &line : splitLines(text)) {
		if (const std::string s = sectionOf(line); !s.empty())
			cur = s;
		else if (cur == section && keyOf(line) == key) {
			size_t end = 0;
			return valueOf(line, &end);
		}
	}
	return "";
}

bool setIniValue(std::string *text, const std::string &section, const std::string &key,
		 const std::string &value, std::string *old)
{
	std::vector<std::string> lines = splitLines(*text);
	old->clear();
	std::string cur;
	size_t header = std::string::npos, example = std::string::npos, found = std::string::npos;
	for (size_t i = 0; i < lines.size(); ++i) {
		if (const std::string s = sectionOf(lines[i]); !s.empty()) {
			if (header != std::string::npos && cur == section)
				break; // the section ended
			cur = s;
			if (cur == section)
				header = i;
			continue;
		}
		if (cur != section)
			continue;
		if (keyOf(lines[i]) == key) {
			found = i;
			break;
		}
		if (isCommentedKey(lines[i], key))
			example = i;
	}
	const std::string line = key + " = " + value;
	if (found != std::string::npos) {
		size_t end = 0;
		*old = valueOf(lines[found], &end);
		if (*old == value)
			return false;
		const std::string &l = lines[found];
		lines[found] = l.substr(0, l.find_first_not_of(" \t")) + line + l.substr(end);
	} else if (header != std::string::npos) {
		lines.insert(lines.begin() + long(example != std::string::npos ? example : header) + 1, line);
	} else {
		if (!lines.empty() && !trim(lines.back()).empty())
			lines.push_back("");
		lines.push_back("[" + section + "]");
		lines.push_back(line);
	}
	std::string out;
	for (const std::string &l : lines)
		out += l + "\n";
	*text = out;
	return true;
}

int runSetup(const SetupOptions &optIn, hal::V4l2Io &io, std::FILE *in, std::FILE *out,
	     std::string *err)
{
	SetupOptions opt = optIn;
	if (!opt.run)
		opt.run = hal::runProgram;
	if (!opt.have)
		opt.have = hal::programOnPath;
	const bool interactive = opt.left.empty() && opt.right.empty();
	if (!opt.by.empty() && opt.by != "path" && opt.by != "serial") {
		*err = "setup: --by '" + opt.by + "': path or serial";
		return 2;
	}

	std::fprintf(out,
		     "mocapi setup: the cameras' stable names, the configuration, then the steps to "
		     "tracking. Nothing is written before every check has passed%s.\n\n",
		     opt.yes ? "" : " and you confirmed");
	Camera cams[2];
	CameraMatch by = CameraMatch::kPath;
	if (!pickCameras(opt, io, in, out, cams, err) || !chooseMatch(opt, interactive, in, out, &by, err) ||
	    !checkCameras(cams, by, err))
		return 1;
	std::vector<CameraRule> rules;
	for (int v = 0; v < 2; ++v)
		rules.push_back({by, by == CameraMatch::kPath ? cams[v].id.idPath : cams[v].id.idSerial,
				 kNames[v]});
	Change rulesFile, configFile;
	std::vector<std::string> edits;
	if (!planRules(opt, cameraRulesText(rules), &rulesFile, err) ||
	    !planConfig(opt, &configFile, &edits, err))
		return 1;

	std::fprintf(out, "\n1. cameras (named by %s):\n",
		     by == CameraMatch::kPath ? "USB port, ID_PATH" : "serial, ID_SERIAL");
	for (int v = 0; v < 2; ++v)
		std::fprintf(out, "   /dev/mocapi/%s = %s, %s %s%s\n", kNames[v], cams[v].id.node.c_str(),
			     by == CameraMatch::kPath ? "ID_PATH" : "ID_SERIAL", rules[size_t(v)].value.c_str(),
			     by == CameraMatch::kPath && !cams[v].id.fromDatabase
				 ? " (read off its /dev/v4l/by-path link: no udev database entry)"
				 : "");
	std::fprintf(out, "2. udev rule %s: %s\n", opt.rulesPath.c_str(),
		     rulesFile.changed ? "to write" : "already says this");
	std::fprintf(out, "3. configuration %s: %s\n", opt.configPath.c_str(),
		     configFile.changed ? "to edit (every other line kept)" : "already names them");
	for (const std::string &e : edits)
		std::fprintf(out, "   %s\n", e.c_str());
	if ((rulesFile.changed || configFile.changed) && !opt.yes && !confirm(in, out, err))
		return 1;
	if (!writeChanges({&rulesFile, &configFile}, err))
		return 1;
	if (rulesFile.changed)
		std::fprintf(out, "wrote %s\n", opt.rulesPath.c_str());
	if (configFile.changed)
		std::fprintf(out, "wrote %s\n", opt.configPath.c_str());

	int rc = 0;
	if (opt.have("udevadm")) {
		for (const std::vector<std::string> &cmd :
		     {std::vector<std::string>{"udevadm", "control", "--reload-rules"},
		      {"udevadm", "trigger", "--action=change", "--subsystem-match=video4linux"},
		      {"udevadm", "settle", "--timeout=10"}}) {
			std::string why;
			const int r = opt.run(cmd, &why);
			std::fprintf(out, "ran %s %s %s: %s\n", cmd[0].c_str(), cmd[1].c_str(),
				     cmd.size() > 2 ? cmd[2].c_str() : "",
				     r == 0 ? "ok" : ("exit " + std::to_string(r) + " " + why).c_str());
			rc = rc ? rc : r;
		}
		for (int v = 0; v < 2; ++v) {
			const std::string link = opt.devDir + "/mocapi/" + kNames[v];
			std::error_code ec;
			const fs::path to = fs::canonical(link, ec);
			std::fprintf(out, "   %s: %s\n", link.c_str(),
				     ec ? "not there (replug the camera, or reboot)"
					: ("-> " + to.string() + (to.string() == cams[v].id.node ? "" : " (not the chosen camera!)")).c_str());
		}
	} else {
		std::fprintf(out, "udevadm not found: the names appear when udev next runs (a reboot)\n");
	}

	printNextSteps(opt, configFile.text, out);
	const std::string calib = resolveFrom(opt.configPath, iniValue(configFile.text, "run", "calibration"));
	const bool haveCalib = !calib.empty() && hal::fileInfo(calib).kind == hal::FileKind::kRegular;
	if (!opt.enable) {
		std::fprintf(out,
			     "  service: sudo systemctl enable --now mocapi   (or mocapi setup --enable)\n"
			     "    journalctl -u mocapi -f   shows its status line every few seconds\n");
	} else if (!opt.have("systemctl")) {
		std::fprintf(out, "  service: systemctl not found: start `mocapi run --config %s` yourself\n",
			     opt.configPath.c_str());
	} else {
		std::vector<std::string> cmd{"systemctl", "enable"};
		if (haveCalib)
			cmd.push_back("--now");
		cmd.push_back("mocapi.service");
		std::string why;
		const int r = opt.run(cmd, &why);
		std::fprintf(out, "  service: ran systemctl enable%s mocapi.service: %s\n",
			     haveCalib ? " --now" : "",
			     r == 0 ? "ok" : ("exit " + std::to_string(r) + " " + why).c_str());
		if (r == 0 && !haveCalib)
			std::fprintf(out, "    not started: %s is missing; `sudo systemctl start mocapi` "
					  "once it is there\n",
				     calib.c_str());
		rc = rc ? rc : r;
	}
	if (rc)
		*err = "setup: a helper program failed (above); the files are written";
	return rc ? 1 : 0;
}

} // namespace mocapi::fw
