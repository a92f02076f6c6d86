#include "live/board.hpp"

#include "io/ini.hpp"
#include "io/input_file.hpp"

namespace mocapi::fw {

namespace {

bool isLowerDigit(char c)
{
	return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
}

// Section names: [a-z0-9][a-z0-9._-]*; keys: [a-z0-9_]+ (boards/README.md).
bool sectionName(const std::string &s)
{
	if (s.empty() || !isLowerDigit(s[0]))
		return false;
	for (char c : s)
		if (!isLowerDigit(c) && c != '.' && c != '_' && c != '-')
			return false;
	return true;
}

bool keyName(const std::string &s)
{
	if (s.empty())
		return false;
	for (char c : s)
		if (!isLowerDigit(c) && c != '_')
			return false;
	return true;
}

} // namespace

const std::string *BoardConf::find(const std::string &key) const
{
	const auto it = values.find(key);
	return it == values.end() ? nullptr : &it->second;
}

bool parseBoardConf(const std::string &text, const std::string &fileName, BoardConf *out,
		    std::string *err)
{
	BoardConf conf;
	conf.path = fileName;
	std::string section;
	IniReader reader(text, IniComments::kWholeLine);
	for (IniLine l; reader.next(&l);) {
		const int n = l.number;
		const std::string &line = l.text;
		const std::string where = fileName + ":" + std::to_string(n) + ": ";
		if (l.kind == IniLine::Kind::kSection) {
			const std::string &name = l.inner;
			if (!sectionName(name)) {
				*err = where + "bad section header '" + line +
				       "' (names: lower case letters, digits, '.', '_', '-')";
				return false;
			}
			section = name;
			continue;
		}
		if (l.kind != IniLine::Kind::kEntry) {
			*err = where + "cannot parse '" + line +
			       "' (expected [section] or key = value)";
			return false;
		}
		const std::string &key = l.key;
		if (!keyName(key)) {
			*err =
			    where + "bad key '" + key + "' (keys: lower case letters, digits, '_')";
			return false;
		}
		if (section.empty()) {
			*err = where + "key '" + key + "' outside of a [section]";
			return false;
		}
		const std::string full = section + "." + key;
		if (conf.values.count(full)) {
			*err = where + "duplicate key '" + key + "' in [" + section +
			       "] (first at line " + std::to_string(conf.lines[full]) + ")";
			return false;
		}
		conf.values[full] = l.value;
		conf.lines[full] = n;
	}
	*out = std::move(conf);
	return true;
}

bool loadBoardConf(const std::string &path, BoardConf *out, std::string *err)
{
	std::string text;
	if (!readTextFile(path, &text, err, size_t(1) << 20))
		return false;
	return parseBoardConf(text, path, out, err);
}

bool boardGpioLine(const BoardConf &conf, const std::string &role, hal::GpioLineSpec *out,
		   std::string *err)
{
	const std::string sec = "gpio." + role;
	auto bad = [&](const std::string &key, const std::string &what) {
		const auto it = conf.lines.find(sec + "." + key);
		*err = conf.path +
		       (it == conf.lines.end() ? "" : ":" + std::to_string(it->second)) + ": [" +
		       sec + "] " + key + ": " + what;
		return false;
	};
	hal::GpioLineSpec spec;
	for (const char *key : {"chip", "line"}) {
		const std::string *v = conf.find(sec + "." + key);
		if (!v) {
			*err = conf.path + ": missing [" + sec + "] " + key;
			return false;
		}
		if (v->empty())
			return bad(key, "empty");
		(std::string(key) == "chip" ? spec.chip : spec.line) = *v;
	}
	if (const std::string *v = conf.find(sec + ".active")) {
		if (*v == "low")
			spec.activeLow = true;
		else if (*v != "high")
			return bad("active", "'" + *v + "' must be high or low");
	}
	if (const std::string *v = conf.find(sec + ".bias")) {
		if (*v == "pull-up")
			spec.bias = hal::GpioLineSpec::Bias::kPullUp;
		else if (*v == "pull-down")
			spec.bias = hal::GpioLineSpec::Bias::kPullDown;
		else if (*v == "disable")
			spec.bias = hal::GpioLineSpec::Bias::kDisabled;
		else
			return bad("bias", "'" + *v + "' must be pull-up, pull-down or disable");
	}
	*out = std::move(spec);
	return true;
}

} // namespace mocapi::fw
