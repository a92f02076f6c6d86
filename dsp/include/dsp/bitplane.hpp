#pragma once
// Bit-packed binary masks, the currency between colour classification,
// morphology and labelling.
//
// Bit x of row y is bit (x & 63) of word words[y * strideWords + (x >> 6)]
// (bit 0 is the leftmost pixel of the word). Invariant kept by every producer:
// bits at x >= width in the last word of a row are zero.
// Storage: strideWords >= wordsPerRow(width); bytes = 8 * strideWords * height.
#include <cstdint>

namespace mocapi::dsp {

[[nodiscard]] constexpr int32_t wordsPerRow(int32_t width) { return (width + 63) >> 6; }

struct BitPlane {
	uint64_t *words = nullptr;
	int32_t strideWords = 0;
	int32_t width = 0;
	int32_t height = 0;

	[[nodiscard]] uint64_t *row(int32_t y) const { return words + int64_t{y} * strideWords; }
	[[nodiscard]] bool get(int32_t x, int32_t y) const {
		return (row(y)[x >> 6] >> (x & 63)) & 1u;
	}
	void set(int32_t x, int32_t y, bool v) const {
		const uint64_t m = uint64_t{1} << (x & 63);
		if (v)
			row(y)[x >> 6] |= m;
		else
			row(y)[x >> 6] &= ~m;
	}
};

} // namespace mocapi::dsp
