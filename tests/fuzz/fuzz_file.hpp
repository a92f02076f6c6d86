#pragma once
// The readers that take a path get the fuzzer's bytes through one scratch file.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace mocapi::fuzz {

// One scratch file per process (and suffix) in TMPDIR (else /tmp), removed when the process
// exits.
struct ScratchFile {
	std::string path;
	~ScratchFile() { std::remove(path.c_str()); }
};

inline const std::string &scratchPath(const char *suffix)
{
	const char *dir = std::getenv("TMPDIR");
	static const ScratchFile f{std::string(dir && *dir ? dir : "/tmp") + "/mocapi_fuzz_" +
				   std::to_string(::getpid()) + suffix};
	return f.path;
}

inline const std::string &writeScratch(const uint8_t *data, size_t size, const char *suffix = "")
{
	const std::string &p = scratchPath(suffix);
	std::FILE *f = std::fopen(p.c_str(), "wb");
	if (f) {
		if (size)
			std::fwrite(data, 1, size, f);
		std::fclose(f);
	}
	return p;
}

} // namespace mocapi::fuzz
