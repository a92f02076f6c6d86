// left.ts / right.ts.
#include "fuzz_file.hpp"
#include "take/take.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	std::vector<uint64_t> ts;
	std::string err;
	(void)fw::loadTimestamps(fuzz::writeScratch(data, size, ".ts"), &ts, &err);
	return 0;
}
