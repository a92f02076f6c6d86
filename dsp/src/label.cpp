// Run-based 8-connected union-find labelling; see label.hpp for the algorithm,
// capacities and memory formula.
//
// Scaling and overflow: see label.hpp (area in uint32, moments in uint64,
// centroid via 64-bit rounding division).
#include "dsp/label.hpp"

#include <bit>

#include "dsp/fixed.hpp"

namespace mocapi::dsp {

namespace {

constexpr uint32_t kNoLabel = 0xFFFFFFFFu;
constexpr int32_t kMaxSide = 32767;  // bounding boxes are int16

// Ball-like area (label.hpp): min(area, kDiscQ7 * t^2 / 2^7) with t = area / long bbox
// side, the component's mean thickness across its length. A disc of diameter D has
// t = pi D / 4 and area pi D^2 / 4 = (4 / pi) t^2, so the bound 2 * 4 / pi (twice that: a
// ball half hidden behind a limb keeps its whole area) never cuts a disc; a stroke of width
// w keeps about 2.5 w^2 whatever its length.
// Scaling and overflow: tQ8 = (area << 8) / side <= side << 8 < 2^23 (area <= side^2),
// tQ8^2 * 326 < 2^55; area < 2^30.
constexpr int64_t kDiscQ7 = 326;  // round(2 * 4 / pi * 2^7)
uint32_t ballArea(const LabelStats &s)
{
	const int64_t w = int64_t{s.x1} - s.x0 + 1, h = int64_t{s.y1} - s.y0 + 1;
	const int64_t side = w > h ? w : h;
	const int64_t tQ8 = (int64_t{s.area} << 8) / side;
	const int64_t cap = (tQ8 * tQ8 * kDiscQ7) >> (16 + 7);
	return cap < s.area ? static_cast<uint32_t>(cap) : s.area;
}

// (a) ranks before (b): larger ball-like area, then larger area, then lower y0, then
// lower x0, then raster order of the first pixel (the root label is the first-created one).
bool ranksBefore(const LabelStats &a, uint32_t la, const LabelStats &b, uint32_t lb)
{
	const uint32_t ka = ballArea(a), kb = ballArea(b);
	if (ka != kb)
		return ka > kb;
	if (a.area != b.area)
		return a.area > b.area;
	if (a.y0 != b.y0)
		return a.y0 < b.y0;
	if (a.x0 != b.x0)
		return a.x0 < b.x0;
	return la < lb;
}

Blob toBlob(const LabelStats &s)
{
	Blob b;
	b.area = s.area;
	// round(sum * 2^16 / area); sum < 2^46 so the shift fits int64.
	b.cxQ16 = static_cast<int32_t>(roundDiv(static_cast<int64_t>(s.sumX << kQ16), s.area));
	b.cyQ16 = static_cast<int32_t>(roundDiv(static_cast<int64_t>(s.sumY << kQ16), s.area));
	b.x0 = s.x0;
	b.y0 = s.y0;
	b.x1 = s.x1;
	b.y1 = s.y1;
	return b;
}

} // namespace

Status Labeller::init(const LabelConfig &config, uint8_t *mem, size_t bytes)
{
	ready_ = false;
	if (config.width <= 0 || config.height <= 0 || config.width > kMaxSide ||
	    config.height > kMaxSide || config.maxLabels < 1 || config.maxRuns < 1)
		return Status::error(kErrConfig);
	if (mem == nullptr || bytes < labellerBytes(config))
		return Status::error(kErrMemory);
	config_ = config;
	// Align to 8 for the 64-bit moments; the formula reserves 8 bytes of slack.
	uintptr_t p = reinterpret_cast<uintptr_t>(mem);
	p = (p + 7u) & ~uintptr_t{7};
	stats_ = reinterpret_cast<LabelStats *>(p);
	p += sizeof(LabelStats) * size_t(config.maxLabels);
	parent_ = reinterpret_cast<uint32_t *>(p);
	p += sizeof(uint32_t) * size_t(config.maxLabels);
	const size_t runsPerRow = size_t((config.width + 1) / 2);
	runsA_ = reinterpret_cast<Run *>(p);
	runsB_ = runsA_ + runsPerRow;
	static_assert(sizeof(LabelStats) == 32 && sizeof(Run) == 12, "labellerBytes formula");
	ready_ = true;
	return kStatusOk;
}

uint32_t Labeller::find(uint32_t a)
{
	while (parent_[a] != a) {
		parent_[a] = parent_[parent_[a]];  // path halving
		a = parent_[a];
	}
	return a;
}

void Labeller::unite(uint32_t a, uint32_t b)
{
	a = find(a);
	b = find(b);
	if (a == b)
		return;
	// The smaller label is the root: keeps parent[i] <= i for the final pass.
	if (a < b)
		parent_[b] = a;
	else
		parent_[a] = b;
}

Status Labeller::label(const BitPlane &plane, ClassBlobs *out)
{
	*out = ClassBlobs{};
	numLabels_ = 0;
	if (!ready_ || plane.width != config_.width || plane.height != config_.height)
		return Status::error(kErrInput);

	Status status;
	const int32_t w = plane.width;
	const int32_t nWords = wordsPerRow(w);
	const uint32_t maxLabels = uint32_t(config_.maxLabels);
	uint32_t numLabels = 0;
	int64_t runsLeft = config_.maxRuns;

	Run *prev = runsA_;
	Run *cur = runsB_;
	int32_t nPrev = 0;

	for (int32_t y = 0; y < plane.height; y++) {
		const uint64_t *row = plane.row(y);
		int32_t nCur = 0;
		int32_t p = 0;  // first previous-row run that can still touch

		// Handles one finished run [x0, x1] of row y.
		auto emit = [&](int32_t x0, int32_t x1) {
			Run &r = cur[nCur++];
			r.x0 = x0;
			r.x1 = x1;
			r.label = kNoLabel;
			// Previous runs ending left of x0 - 1 can touch no later run either.
			while (p < nPrev && prev[p].x1 < x0 - 1)
				p++;
			for (int32_t q = p; q < nPrev && prev[q].x0 <= x1 + 1; q++) {
				if (prev[q].label == kNoLabel)
					continue;
				if (r.label == kNoLabel)
					r.label = prev[q].label;
				else
					unite(r.label, prev[q].label);
			}
			if (r.label == kNoLabel) {
				if (numLabels == maxLabels) {
					status.warnings |= kWarnLabelOverflow;
					return;  // dropped: counted nowhere
				}
				r.label = numLabels++;
				parent_[r.label] = r.label;
				LabelStats &s = stats_[r.label];
				s.sumX = 0;
				s.sumY = 0;
				s.area = 0;
				s.x0 = int16_t(x0);
				s.x1 = int16_t(x1);
				s.y0 = int16_t(y);
				s.y1 = int16_t(y);
			}
			// Stats go to the provisional label; roots collect them at the end.
			LabelStats &s = stats_[r.label];
			const uint32_t len = uint32_t(x1 - x0 + 1);
			s.area += len;
			// x0 + ... + x1 = len * (x0 + x1) / 2, exact (the product is even).
			s.sumX += uint64_t(len) * uint64_t(x0 + x1) / 2;
			s.sumY += uint64_t(len) * uint64_t(y);
			if (x0 < s.x0)
				s.x0 = int16_t(x0);
			if (x1 > s.x1)
				s.x1 = int16_t(x1);
			s.y1 = int16_t(y);  // rows arrive in order (y0 was set at creation)
		};

		// Run extraction: bit 0 of a word is its leftmost pixel; the bits past the
		// width are zero, so an open run always closes inside the last word unless
		// the width is a multiple of 64.
		bool inRun = false;
		int32_t start = 0;
		for (int32_t i = 0; i < nWords; i++) {
			uint64_t v = row[i];
			const int32_t base = i * 64;
			if (inRun) {
				const uint64_t zeros = ~v;
				if (zeros == 0)
					continue;  // run continues through the whole word
				const int e = std::countr_zero(zeros);
				emit(start, base + e - 1);
				inRun = false;
				v &= ~uint64_t{0} << e;  // e < 64 here
			}
			while (v != 0) {
				const int s = std::countr_zero(v);
				const uint64_t zerosAbove = ~v & (~uint64_t{0} << s);
				if (zerosAbove == 0) {
					start = base + s;
					inRun = true;
					break;
				}
				const int e = std::countr_zero(zerosAbove);
				emit(base + s, base + e - 1);
				v &= ~uint64_t{0} << e;
			}
		}
		if (inRun)
			emit(start, w - 1);

		runsLeft -= nCur;
		if (runsLeft < 0) {
			// Work bound: this row's runs are kept (storage is per row, always
			// sufficient), the rows below are ignored.
			status.warnings |= kWarnRunOverflow;
			break;
		}
		Run *t = prev;
		prev = cur;
		cur = t;
		nPrev = nCur;
	}

	// Fold every label into its root; parent[i] <= i so one forward pass works.
	for (uint32_t i = 0; i < numLabels; i++) {
		const uint32_t r = find(i);
		parent_[i] = r;
		if (r == i)
			continue;
		LabelStats &d = stats_[r];
		const LabelStats &s = stats_[i];
		d.area += s.area;
		d.sumX += s.sumX;
		d.sumY += s.sumY;
		if (s.x0 < d.x0)
			d.x0 = s.x0;
		if (s.x1 > d.x1)
			d.x1 = s.x1;
		if (s.y0 < d.y0)
			d.y0 = s.y0;
		if (s.y1 > d.y1)
			d.y1 = s.y1;
	}

	numLabels_ = numLabels;

	// Keep the two best roots.
	uint32_t best[kBlobsPerClass] = {kNoLabel, kNoLabel};
	for (uint32_t i = 0; i < numLabels; i++) {
		if (parent_[i] != i || stats_[i].area < config_.minArea)
			continue;
		out->components++;
		if (best[0] == kNoLabel || ranksBefore(stats_[i], i, stats_[best[0]], best[0])) {
			best[1] = best[0];
			best[0] = i;
		} else if (best[1] == kNoLabel || ranksBefore(stats_[i], i, stats_[best[1]], best[1])) {
			best[1] = i;
		}
	}
	for (int k = 0; k < kBlobsPerClass; k++) {
		if (best[k] == kNoLabel)
			break;
		out->blob[k] = toBlob(stats_[best[k]]);
		out->count = uint8_t(k + 1);
	}
	return status;
}

bool Labeller::otherBoxOverlaps(const Blob &b) const
{
	for (uint32_t i = 0; i < numLabels_; i++) {
		if (parent_[i] != i)
			continue;
		const LabelStats &s = stats_[i];
		const bool self = s.area == b.area && s.x0 == b.x0 && s.y0 == b.y0 && s.x1 == b.x1 && s.y1 == b.y1;
		if (!self && s.x0 <= b.x1 && b.x0 <= s.x1 && s.y0 <= b.y1 && b.y0 <= s.y1)
			return true;
	}
	return false;
}

} // namespace mocapi::dsp
