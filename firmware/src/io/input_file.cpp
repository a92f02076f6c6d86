#include "io/input_file.hpp"

#include "hal/files.hpp"

namespace mocapi::fw {

std::FILE *openInput(const std::string &path, std::string *err)
{
	return hal::openRegularForReading(path, nullptr, err);
}

bool readTextFile(const std::string &path, std::string *text, std::string *err, size_t maxBytes)
{
	hal::FileInfo info;
	std::FILE *f = hal::openRegularForReading(path, &info, err);
	if (!f)
		return false;
	if (info.size > maxBytes) {
		std::fclose(f);
		*err = path + ": " + std::to_string(info.size) + " bytes, more than the " +
		       std::to_string(maxBytes) + " a text input may have";
		return false;
	}
	text->clear();
	text->reserve(size_t(info.size));
	char buf[65536];
	size_t got = 0;
	while ((got = std::fread(buf, 1, sizeof(buf), f)) > 0 && text->size() <= maxBytes)
		text->append(buf, got);
	const bool bad = std::ferror(f) != 0;
	std::fclose(f);
	if (bad) {
		*err = path + ": read error";
		return false;
	}
	if (text->size() > maxBytes) {
		*err = path + ": more than " + std::to_string(maxBytes) +
		       " bytes, more than a text input may have";
		return false;
	}
	if (text->size() >= 3 && (unsigned char)(*text)[0] == 0xEF &&
	    (unsigned char)(*text)[1] == 0xBB && (unsigned char)(*text)[2] == 0xBF) {
		*err = path + ": starts with a UTF-8 byte-order mark (bytes EF BB BF): save it as "
			      "plain text without the mark";
		return false;
	}
	const size_t nul = text->find('\0');
	if (nul != std::string::npos) {
		size_t line = 1, col = 1;
		for (size_t k = 0; k < nul; ++k) {
			if ((*text)[k] == '\n') {
				++line;
				col = 1;
			} else {
				++col;
			}
		}
		*err = path + ":" + std::to_string(line) + ": NUL byte at column " +
		       std::to_string(col) + " (byte " + std::to_string(nul) +
		       "): a binary file, not text";
		return false;
	}
	return true;
}

bool checkTakeDir(const std::string &dir, std::string *err)
{
	const hal::FileInfo i = hal::fileInfo(dir);
	if (i.kind == hal::FileKind::kDirectory)
		return true;
	*err = dir + (i.kind == hal::FileKind::kMissing
			  ? ": cannot open the take directory: " + hal::errorText(i.error)
			  : std::string(": is ") + hal::kindName(i.kind) + ", not a take directory");
	return false;
}

namespace {

// Length of the UTF-8 sequence starting at s[k] (1..4), or 0 when it is not valid UTF-8.
size_t utf8Length(const std::string &s, size_t k)
{
	const unsigned char c = (unsigned char)s[k];
	size_t n = 0;
	if (c >= 0xC2 && c <= 0xDF)
		n = 2;
	else if (c >= 0xE0 && c <= 0xEF)
		n = 3;
	else if (c >= 0xF0 && c <= 0xF4)
		n = 4;
	else
		return 0;
	if (k + n > s.size())
		return 0;
	for (size_t j = 1; j < n; ++j)
		if (((unsigned char)s[k + j] & 0xC0) != 0x80)
			return 0;
	return n;
}

void appendEscaped(std::string *out, const std::string &s, size_t from, size_t to)
{
	static const char *kHex = "0123456789abcdef";
	for (size_t k = from; k < to;) {
		const unsigned char c = (unsigned char)s[k];
		if (c >= 0x20 && c < 0x7f) {
			out->push_back(char(c));
			++k;
			continue;
		}
		if (c >= 0x80) {
			const size_t n = utf8Length(s, k);
			if (n > 0 && k + n <= to) {
				out->append(s, k, n);
				k += n;
				continue;
			}
		}
		if (c == '\t') {
			out->append("\\t");
		} else {
			out->append("\\x");
			out->push_back(kHex[c >> 4]);
			out->push_back(kHex[c & 15]);
		}
		++k;
	}
}

} // namespace

std::string printable(const std::string &message)
{
	std::string out;
	size_t k = 0;
	while (k < message.size() && out.size() < kMaxMessage) {
		const size_t q = message.find('\'', k);
		if (q == std::string::npos) {
			appendEscaped(&out, message, k, message.size());
			break;
		}
		appendEscaped(&out, message, k, q + 1);
		const size_t close = message.find('\'', q + 1);
		const size_t end = close == std::string::npos ? message.size() : close;
		if (end - (q + 1) > kMaxQuoted) {
			// Cut on a character boundary.
			size_t cut = q + 1 + kMaxQuoted;
			while (cut > q + 1 && ((unsigned char)message[cut] & 0xC0) == 0x80)
				--cut;
			appendEscaped(&out, message, q + 1, cut);
			out += "...' (" + std::to_string(end - (q + 1)) + " bytes)";
		} else {
			appendEscaped(&out, message, q + 1, end);
			if (close != std::string::npos)
				out.push_back('\'');
		}
		k = close == std::string::npos ? message.size() : close + 1;
	}
	if (out.size() > kMaxMessage) {
		size_t cut = kMaxMessage;
		while (cut > 0 && ((unsigned char)out[cut] & 0xC0) == 0x80)
			--cut;
		out.resize(cut);
		out += "... (message cut)";
	}
	return out;
}

void printWarning(const std::string &message)
{
	std::fprintf(stderr, "mocapi: warning: %s\n", printable(message).c_str());
}

} // namespace mocapi::fw
