// Y4M: the header parser and the streaming reader over arbitrary bytes.
#include "fuzz_file.hpp"
#include "take/y4m.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	using namespace mocapi;
	std::string err;
	const std::string line(reinterpret_cast<const char *>(data), size);
	fw::Y4mHeader h;
	(void)fw::parseY4mHeader(line.substr(0, line.find('\n')), &h, &err);
	fw::Y4mReader r;
	if (r.open(fuzz::writeScratch(data, size, ".y4m"), &err)) {
		dsp::ImageView v;
		for (int k = 0; k < 64 && r.next(&v, &err) == fw::FrameReader::Result::kFrame; ++k) {
		}
	}
	return 0;
}
