#pragma once
// Binary morphology on bit planes with a 3x3 square structuring element:
// opening (erode^n then dilate^n) removes specks, closing (dilate^m then
// erode^m) fills pin holes and cracks inside markers.
//
// Border rule: pixels outside the image are ignored. Erosion treats them as
// set and dilation as clear, so a blob touching the image border is neither
// eaten from the border side nor grown past it.
//
// Memory: the caller owns everything. openClose() needs one scratch plane of
// the same width and height as the mask (any strideWords >= wordsPerRow(width)),
// i.e. 8 * strideWords * height bytes. Besides it only 4 KB of stack (one bit per row).
//
// Every output keeps the bit-plane invariant (bits at x >= width are zero),
// and every input must satisfy it.
#include <cstdint>

#include "dsp/bitplane.hpp"

namespace mocapi::dsp {

// dst = src eroded (dilated) by the 3x3 square. src and dst must be distinct
// planes of equal width and height; strides may differ.
// Word-parallel: vertical AND/OR of three rows, then horizontal AND/OR of the
// word with itself shifted one bit either way, carrying bit 63/bit 0 from the
// neighbouring words. 64 pixels per few integer operations; an output row whose
// result must be empty (an empty row under the erosion, only empty rows under the
// dilation) is cleared without the word loop.
void erode3x3(const BitPlane &src, const BitPlane &dst);
void dilate3x3(const BitPlane &src, const BitPlane &dst);

// In place on `mask`: openIterations erosions, as many dilations, then
// closeIterations dilations, as many erosions. Iterations may be 0 (0 and 0
// leaves the mask unchanged). `scratch` is overwritten. The operation count is
// always even, so ping-ponging between mask and scratch ends in mask.
void openClose(const BitPlane &mask, const BitPlane &scratch,
	       int32_t openIterations, int32_t closeIterations);

// Slow obvious per-pixel references with the same border rule; the fast
// paths above must equal them bit for bit.
void erode3x3Reference(const BitPlane &src, const BitPlane &dst);
void dilate3x3Reference(const BitPlane &src, const BitPlane &dst);
void openCloseReference(const BitPlane &mask, const BitPlane &scratch,
			int32_t openIterations, int32_t closeIterations);

} // namespace mocapi::dsp
