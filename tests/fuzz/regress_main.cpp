// Regression runner for a fuzz target without libFuzzer: every file under the directories (or
// the files) named on the command line goes once through the target's LLVMFuzzerTestOneInput.
// The inputs are tests/fuzz/inputs/TARGET: small files the reader accepts and every input a
// fuzz run crashed on (tools/fuzz/run.sh copies them there). A crash, a sanitizer report or an
// abort fails the run; so does finding no input at all.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int main(int argc, char **argv)
{
	namespace fs = std::filesystem;
	std::vector<fs::path> files;
	for (int i = 1; i < argc; ++i) {
		std::error_code ec;
		if (fs::is_directory(argv[i], ec)) {
			for (const fs::directory_entry &e : fs::recursive_directory_iterator(argv[i]))
				if (e.is_regular_file())
					files.push_back(e.path());
		} else if (fs::is_regular_file(argv[i], ec)) {
			files.emplace_back(argv[i]);
		} else {
			std::fprintf(stderr, "%s: not a file or directory\n", argv[i]);
			return 1;
		}
	}
	std::sort(files.begin(), files.end());
	if (files.empty()) {
		std::fprintf(stderr, "no inputs\n");
		return 1;
	}
	for (const fs::path &p : files) {
		std::ifstream in(p, std::ios::binary);
		const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
					      std::istreambuf_iterator<char>());
		if (!in.eof() && in.fail()) {
			std::fprintf(stderr, "%s: cannot read\n", p.c_str());
			return 1;
		}
		std::printf("%s (%zu bytes)\n", p.c_str(), bytes.size());
		std::fflush(stdout);
		// A copy in a block of exactly its size, so a read past the end is caught.
		std::vector<uint8_t> data(bytes.begin(), bytes.end());
		(void)LLVMFuzzerTestOneInput(data.empty() ? nullptr : data.data(), data.size());
	}
	std::printf("%zu inputs, no crash\n", files.size());
	return 0;
}
