#include "colours/conf_edit.hpp"

#include <cmath>

#include "take/config.hpp"

namespace mocapi::fw::colours {

namespace {

const char *const kSections[kClasses] = {"marker.shoulder", "marker.elbow", "marker.hand"};
const char *const kKeys[3] = {"hue", "saturation", "value"};

std::string trim(const std::string &s)
{
	const size_t b = s.find_first_not_of(" \t\r");
	if (b == std::string::npos)
		return {};
	const size_t e = s.find_last_not_of(" \t\r");
	return s.substr(b, e - b + 1);
}

std::string range(int a, int b) { return std::to_string(a) + ".." + std::to_string(b); }

} // namespace

bool setMarkerBoxes(const std::string &text, const std::string &fileName,
		    const dsp::ColourBoxDeg boxes[kClasses], std::string *out, std::string *err)
{
	std::string result;
	result.reserve(text.size() + 64);
	int section = -1;  // index into kSections, -1 elsewhere
	bool done[kClasses][3] = {};
	size_t pos = 0;
	while (pos < text.size()) {
		const size_t nl = text.find('\n', pos);
		const size_t end = nl == std::string::npos ? text.size() : nl;
		const std::string line = text.substr(pos, end - pos);
		const size_t hash = line.find_first_of("#;");
		const std::string code = trim(hash == std::string::npos ? line : line.substr(0, hash));
		std::string edited = line;
		if (!code.empty() && code.front() == '[' && code.back() == ']') {
			const std::string name = trim(code.substr(1, code.size() - 2));
			section = -1;
			for (int c = 0; c < kClasses; ++c)
				if (name == kSections[c])
					section = c;
		} else if (section >= 0) {
			const size_t eq = line.find('=');
			if (eq != std::string::npos && (hash == std::string::npos || eq < hash)) {
				const std::string key = trim(line.substr(0, eq));
				for (int k = 0; k < 3; ++k) {
					if (key != kKeys[k])
						continue;
					const dsp::ColourBoxDeg &b = boxes[section];
					const std::string value = k == 0   ? range(b.hueLoDeg, b.hueHiDeg)
								  : k == 1 ? range(b.satLoPct, b.satHiPct)
									   : range(b.valLoPct, b.valHiPct);
					// The value's own bytes: after '=' and its spaces, up to the
					// comment (or the end), without trailing spaces or '\r'.
					const size_t vEnd0 = hash == std::string::npos ? line.size() : hash;
					size_t vb = line.find_first_not_of(" \t", eq + 1);
					if (vb == std::string::npos || vb > vEnd0)
						vb = vEnd0;
					size_t ve = vEnd0;
					while (ve > vb && (line[ve - 1] == ' ' || line[ve - 1] == '\t' ||
							   line[ve - 1] == '\r'))
						--ve;
					// A value written right after '=' gets a space, as "key = value".
					const std::string lead = vb == eq + 1 ? " " : "";
					edited = line.substr(0, vb) + lead + value + line.substr(ve);
					done[section][k] = true;
				}
			}
		}
		result += edited;
		if (nl != std::string::npos)
			result += '\n';
		pos = end + 1;
	}
	for (int c = 0; c < kClasses; ++c)
		for (int k = 0; k < 3; ++k)
			if (!done[c][k]) {
				*err = fileName + ": [" + kSections[c] + "] has no " + kKeys[k] +
				       " line to replace";
				return false;
			}
	TakeConfig parsed;
	if (!parseTakeConfig(result, fileName, &parsed, err)) {
		*err = "the edited configuration does not parse: " + *err;
		return false;
	}
	for (int c = 0; c < kClasses; ++c) {
		const HsvRange &h = parsed.marker[c].hsv;
		const dsp::ColourBoxDeg &b = boxes[c];
		if (std::lround(h.hueFrom) != b.hueLoDeg || std::lround(h.hueTo) != b.hueHiDeg ||
		    std::lround(h.satFrom) != b.satLoPct || std::lround(h.satTo) != b.satHiPct ||
		    std::lround(h.valFrom) != b.valLoPct || std::lround(h.valTo) != b.valHiPct) {
			*err = fileName + ": [" + kSections[c] +
			       "] the edited file does not give the intended box";
			return false;
		}
	}
	*out = result;
	return true;
}

} // namespace mocapi::fw::colours
