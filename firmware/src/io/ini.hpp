#pragma once
// The line reader under every INI-like file mocapi reads (mocapi.conf, run.conf, board.conf):
// it splits the text into lines, drops comments and blank lines, trims blanks and says what
// each remaining line is, with its 1-based number for messages. What a section or key may be
// called, which are known, and what a duplicate is are the caller's: each file words its own
// messages.
#include <string>
#include <string_view>

namespace mocapi::fw {

// s without leading and trailing blanks (' ', '\t', '\r').
[[nodiscard]] std::string trim(std::string_view s);

enum class IniComments {
	kInline,    // '#' or ';' anywhere starts a comment to the end of the line
	kWholeLine, // a line whose first non-blank character is '#' is a comment
};

struct IniLine {
	enum class Kind {
		kSection, // starts with '['
		kEntry,   // holds '=': key = value
		kOther,   // neither (the caller's "expected key = value" error)
	};
	Kind kind = Kind::kOther;
	int number = 0;	  // 1-based line number in the text
	std::string text; // the line, comment removed, trimmed; never empty
	// kSection: closed is true when the line ends with ']' (and is not the lone '['); inner is
	// what stands between the brackets, not trimmed (empty unless closed).
	bool closed = false;
	std::string inner;
	// kEntry: trimmed text before and after the first '='.
	std::string key, value;
};

// Reads text one meaningful line at a time:
//   IniReader r(text, IniComments::kInline);
//   for (IniLine l; r.next(&l);) { ... }
class IniReader {
public:
	IniReader(std::string_view text, IniComments comments) : text_(text), comments_(comments)
	{
	}
	// The next line that is neither blank nor a comment; false at the end of the text.
	[[nodiscard]] bool next(IniLine *out);

private:
	std::string_view text_;
	IniComments comments_;
	size_t pos_ = 0;
	int number_ = 0;
};

} // namespace mocapi::fw
