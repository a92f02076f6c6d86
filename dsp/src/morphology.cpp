// 3x3 binary erosion and dilation on bit planes, word-parallel, plus the
// per-pixel reference they are tested against.
//
// Scaling and overflow: pure bit logic on uint64_t words; no arithmetic that
// can overflow. Empty rows are tracked for heights up to 32767 (4 KB of row bits on the stack;
// taller planes get the word loop on every row). Indices are int32 with row offsets widened to int64 (BitPlane::row).
#include "dsp/morphology.hpp"

#include <bit>

namespace mocapi::dsp {

namespace {

// Bits at x < width of the last word of a row (all ones when width % 64 == 0).
constexpr uint64_t lastWordMask(int32_t width)
{
	const int32_t rem = width & 63;
	return rem == 0 ? ~uint64_t{0} : (uint64_t{1} << rem) - 1;
}

// Separable 3x3: the square is the vertical 3-line followed by the horizontal
// 3-line, and with outside = identity element (ones for AND, zeros for OR) the
// separable form is exact at the borders too.
template<bool kErode>
void morph3x3(const BitPlane &src, const BitPlane &dst)
{
	const int32_t w = src.width;
	const int32_t h = src.height;
	if (w <= 0 || h <= 0)
		return;
	const int32_t n = wordsPerRow(w);
	const uint64_t last = lastWordMask(w);
	// Identity of the operation: what "outside the image" reads as.
	const uint64_t outside = kErode ? ~uint64_t{0} : 0;

	// One output row by the word loop.
	auto doRow = [&](int32_t y) {
		const uint64_t *up = y > 0 ? src.row(y - 1) : nullptr;
		const uint64_t *mid = src.row(y);
		const uint64_t *down = y + 1 < h ? src.row(y + 1) : nullptr;
		uint64_t *out = dst.row(y);
		// Vertical combine of word i; pad bits of the last word read as outside.
		auto vert = [&](int32_t i) -> uint64_t {
			uint64_t v = mid[i];
			if (kErode) {
				if (up)
					v &= up[i];
				if (down)
					v &= down[i];
				if (i == n - 1)
					v |= ~last;
			} else {
				if (up)
					v |= up[i];
				if (down)
					v |= down[i];
			}
			return v;
		};

		uint64_t prev = outside;
		uint64_t cur = vert(0);
		for (int32_t i = 0; i < n; i++) {
			const uint64_t next = i + 1 < n ? vert(i + 1) : outside;
			// Bit x of `left` holds pixel x - 1, bit x of `right` holds pixel x + 1.
			const uint64_t left = (cur << 1) | (prev >> 63);
			const uint64_t right = (cur >> 1) | (next << 63);
			uint64_t r = kErode ? (cur & left & right) : (cur | left | right);
			if (i == n - 1)
				r &= last;
			out[i] = r;
			prev = cur;
			cur = next;
		}
	};

	constexpr int32_t kMaxTracked = 32767;
	if (h > kMaxTracked) {
		for (int32_t y = 0; y < h; y++)
			doRow(y);
		return;
	}
	// Rows with no set pixel, found once (bit y of rowSet: row y of src has a set pixel): an
	// output row whose erosion reads an empty row, or whose dilation reads only empty rows,
	// is all zero (marker masks are mostly empty rows). The output is cleared first (one run
	// of words where its rows are contiguous), and only the rows that can have a set pixel
	// get the word loop: erosion the rows set with both neighbours set (outside the image
	// reads as set), dilation the rows next to or on a set row, three shifts and masks per
	// 64 rows of rowSet.
	const int32_t setWords = (h + 63) / 64;
	uint64_t rowSet[(kMaxTracked + 63) / 64];
	for (int32_t j = 0; j < setWords; j++)
		rowSet[j] = 0;
	for (int32_t y = 0; y < h; y++) {
		const uint64_t *row = src.row(y);
		uint64_t any = 0;
		int32_t i = 0;
		for (; i + 4 <= n; i += 4)
			any |= row[i] | row[i + 1] | row[i + 2] | row[i + 3];
		for (; i < n; i++)
			any |= row[i];
		rowSet[y >> 6] |= any != 0 ? uint64_t{1} << (y & 63) : 0;
	}
	const bool contiguous = dst.strideWords == n;
	for (int32_t y = 0; y < h; y = contiguous ? h : y + 1) {
		uint64_t *out = dst.row(y);
		const int64_t words = contiguous ? int64_t{h} * n : n;
		for (int64_t i = 0; i < words; i++)
			out[i] = 0;
	}
	const uint64_t lastRows = lastWordMask(h);  // rows of the last rowSet word inside the image
	for (int32_t j = 0; j < setWords; j++) {
		const uint64_t inside = j + 1 < setWords ? ~uint64_t{0} : lastRows;
		// Rows past the image read as outside.
		const uint64_t s = rowSet[j] | (outside & ~inside);
		const uint64_t before = j > 0 ? rowSet[j - 1] : outside;
		const uint64_t after = j + 1 < setWords ? rowSet[j + 1] : outside;  // bit 0 is a row inside
		const uint64_t above = (s << 1) | (before >> 63);  // bit y: row y - 1
		const uint64_t below = (s >> 1) | (after << 63);   // bit y: row y + 1
		uint64_t rows = (kErode ? (s & above & below) : (s | above | below)) & inside;
		while (rows != 0) {
			doRow(j * 64 + std::countr_zero(rows));
			rows &= rows - 1;
		}
	}
}

template<bool kErode>
void morph3x3Reference(const BitPlane &src, const BitPlane &dst)
{
	for (int32_t y = 0; y < src.height; y++) {
		for (int32_t x = 0; x < src.width; x++) {
			bool acc = kErode;
			for (int32_t dy = -1; dy <= 1; dy++) {
				for (int32_t dx = -1; dx <= 1; dx++) {
					const int32_t xx = x + dx;
					const int32_t yy = y + dy;
					if (xx < 0 || yy < 0 || xx >= src.width || yy >= src.height)
						continue;  // outside: identity, ignored
					if (kErode)
						acc = acc && src.get(xx, yy);
					else
						acc = acc || src.get(xx, yy);
				}
			}
			dst.set(x, y, acc);
		}
		// Keep the invariant even if dst held garbage past the width.
		const int32_t n = wordsPerRow(src.width);
		if (n > 0)
			dst.row(y)[n - 1] &= lastWordMask(src.width);
	}
}

template<typename Erode, typename Dilate>
void openCloseWith(const BitPlane &mask, const BitPlane &scratch, int32_t openIterations,
		   int32_t closeIterations, Erode erode, Dilate dilate)
{
	// Ping-pong a -> b; 2 * (open + close) steps is even, so the data ends in `mask`.
	const BitPlane *a = &mask;
	const BitPlane *b = &scratch;
	auto step = [&](auto op) {
		op(*a, *b);
		const BitPlane *t = a;
		a = b;
		b = t;
	};
	for (int32_t i = 0; i < openIterations; i++)
		step(erode);
	for (int32_t i = 0; i < openIterations; i++)
		step(dilate);
	for (int32_t i = 0; i < closeIterations; i++)
		step(dilate);
	for (int32_t i = 0; i < closeIterations; i++)
		step(erode);
}

} // namespace

void erode3x3(const BitPlane &src, const BitPlane &dst) { morph3x3<true>(src, dst); }
void dilate3x3(const BitPlane &src, const BitPlane &dst) { morph3x3<false>(src, dst); }
void erode3x3Reference(const BitPlane &src, const BitPlane &dst) { morph3x3Reference<true>(src, dst); }
void dilate3x3Reference(const BitPlane &src, const BitPlane &dst) { morph3x3Reference<false>(src, dst); }

void openClose(const BitPlane &mask, const BitPlane &scratch, int32_t openIterations,
	       int32_t closeIterations)
{
	openCloseWith(mask, scratch, openIterations, closeIterations, erode3x3, dilate3x3);
}

void openCloseReference(const BitPlane &mask, const BitPlane &scratch, int32_t openIterations,
			int32_t closeIterations)
{
	openCloseWith(mask, scratch, openIterations, closeIterations, erode3x3Reference,
		      dilate3x3Reference);
}

} // namespace mocapi::dsp
