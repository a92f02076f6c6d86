#include "support/report.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace mocapi::test {

bool reportWanted()
{
	const char *v = std::getenv("MOCAPI_TEST_REPORT");
	return v && *v && std::strcmp(v, "0") != 0;
}

void report(const char *format, ...)
{
	if (!reportWanted())
		return;
	va_list ap;
	va_start(ap, format);
	std::vprintf(format, ap);
	va_end(ap);
}

} // namespace mocapi::test
