// mocapi.conf, as read from disk (BOM, NUL and size checks) and as parsed.
#include "fuzz_file.hpp"
#include "io/input_file.hpp"
#include "take/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	fw::TakeConfig c;
	std::string err;
	(void)fw::parseTakeConfig(std::string(reinterpret_cast<const char *>(data), size), "fuzz.conf",
				  &c, &err);
	(void)fw::printable(err);
	(void)fw::loadTakeConfig(fuzz::writeScratch(data, size, ".conf"), &c, &err);
	return 0;
}
