#include "io/ini.hpp"

namespace mocapi::fw {

namespace {

bool blank(char c)
{
	return c == ' ' || c == '\t' || c == '\r';
}

} // namespace

std::string trim(std::string_view s)
{
	size_t a = 0, b = s.size();
	while (a < b && blank(s[a]))
		++a;
	while (b > a && blank(s[b - 1]))
		--b;
	return std::string(s.substr(a, b - a));
}

bool IniReader::next(IniLine *out)
{
	while (pos_ < text_.size()) {
		const size_t end = text_.find('\n', pos_);
		const size_t stop = end == std::string_view::npos ? text_.size() : end;
		std::string_view raw = text_.substr(pos_, stop - pos_);
		pos_ = end == std::string_view::npos ? text_.size() : end + 1;
		++number_;
		if (comments_ == IniComments::kInline) {
			const size_t c = raw.find_first_of("#;");
			if (c != std::string_view::npos)
				raw = raw.substr(0, c);
		}
		std::string line = trim(raw);
		if (line.empty() || (comments_ == IniComments::kWholeLine && line[0] == '#'))
			continue;
		IniLine l;
		l.number = number_;
		if (line[0] == '[') {
			l.kind = IniLine::Kind::kSection;
			l.closed = line.size() >= 2 && line.back() == ']';
			if (l.closed)
				l.inner = line.substr(1, line.size() - 2);
		} else if (const size_t eq = line.find('='); eq != std::string::npos) {
			l.kind = IniLine::Kind::kEntry;
			l.key = trim(std::string_view(line).substr(0, eq));
			l.value = trim(std::string_view(line).substr(eq + 1));
		}
		l.text = std::move(line);
		*out = std::move(l);
		return true;
	}
	return false;
}

} // namespace mocapi::fw
