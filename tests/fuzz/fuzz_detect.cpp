// Detector::detect on arbitrary bytes as camera frames. The first bytes choose the frame
// (every layout, 1..48 x 1..40 pixels, odd sizes, padded or bottom-up strides), the class
// table (one of five, below), the morphology, blob and labeller settings, the background
// (none, or learned from one or two frames of the input with fuzzed tolerances) and the
// classification kernel; the rest are the pixels, repeated when short. Small frames keep
// one execution cheap, so a 30 s run explores; the per-pixel code does not depend on the size.
//
// Oracle beyond the sanitizers: every classification kernel must give the same result as
// the portable one (classify.hpp), so each input is detected with the chosen kernel and with
// kPortable, and the blobs must agree.
//
// The class tables and their chroma maps are built once each, on first use (building a map
// is exhaustive over 2^24 colours, about a second under ASan; it does not depend on the
// input): 0 the three classes of the packaged detection.conf, 1 one class holding every colour (every
// pixel set: large components, labeller overflow), 2 eight narrow hue slices, one wrapping
// through red, 3 no class at all, 4 the default classes in full-range YUV.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "app/dsp_config.hpp"
#include "dsp/detect.hpp"
#include "take/config.hpp"

namespace {

using namespace mocapi;

constexpr int kTables = 5;
constexpr size_t kHeader = 10;

struct Table {
	bool tried = false;
	bool ok = false;
	dsp::ClassTableQ table;
	dsp::ChromaClassMap map;
	dsp::DetectConfig base; // settings made from that detection.conf
};

const Table *tableFor(int which)
{
	static Table *tables[kTables] = {};
	if (tables[which] == nullptr)
		tables[which] = new Table; // kept for the process (about 275 KB each)
	Table &t = *tables[which];
	if (t.tried)
		return t.ok ? &t : nullptr;
	t.tried = true;
	// The packaged detection.conf's marker boxes (tools/packaging/detection.conf).
	static const char *kConf = "[marker.shoulder]\nhue = 185..220\nsaturation = 30..80\n"
				   "value = 35..100\nradius_mm = 25\n"
				   "[marker.elbow]\nhue = 305..345\nsaturation = 30..80\n"
				   "value = 35..100\nradius_mm = 25\n"
				   "[marker.hand]\nhue = 40..66\nsaturation = 55..100\n"
				   "value = 35..100\nradius_mm = 45\n"
				   "[body]\nleft = +x\nrest = 0,-1,0\n";
	fw::TakeConfig config;
	std::string err;
	if (!fw::parseTakeConfig(kConf, "detection.conf", &config, &err)) {
		std::fprintf(stderr, "%s\n", err.c_str());
		std::abort();
	}
	if (!fw::makeDetectConfig(config, 16, 16, dsp::PixelFormat::kI420, &t.table, &t.base, &err))
		return nullptr;
	dsp::ColourBoxDeg boxes[dsp::kClassTableCapacity];
	int count = -1;
	dsp::YuvRange range = dsp::YuvRange::kLimited;
	switch (which) {
	case 1:
		count = 1; // the defaults: every hue, saturation and value
		break;
	case 2:
		count = dsp::kClassTableCapacity;
		for (int c = 0; c < count; ++c) {
			boxes[c].hueLoDeg = (c * 45 + 350) % 360;
			boxes[c].hueHiDeg = (c * 45 + 20) % 360;
			boxes[c].satLoPct = 20 + 5 * c;
			boxes[c].valLoPct = 10;
			boxes[c].valHiPct = 95 - 5 * c;
		}
		break;
	case 3:
		count = 0;
		break;
	case 4:
		count = t.table.count;
		range = dsp::YuvRange::kFull;
		for (int c = 0; c < count; ++c) {
			const dsp::HsvBoxQ &q = t.table.box[c];
			boxes[c].hueLoDeg = q.hueLo * 360 / dsp::kHueSteps;
			boxes[c].hueHiDeg = q.hueHi * 360 / dsp::kHueSteps;
			boxes[c].satLoPct = q.satLo * 100 / 255;
			boxes[c].satHiPct = q.satHi * 100 / 255;
			boxes[c].valLoPct = q.valLo * 100 / 255;
			boxes[c].valHiPct = q.valHi * 100 / 255;
		}
		break;
	default:
		break;
	}
	if (count >= 0 &&
	    !dsp::makeClassTable(boxes, count, range, &t.table).ok())
		std::abort(); // the boxes above are valid: a failure is a bug
	t.ok = dsp::buildChromaClassMap(t.table, &t.map).ok();
	return t.ok ? &t : nullptr;
}

// Planes of one frame in a buffer: rows of stride |s| bytes; a negative stride starts at the
// last row (a bottom-up image).
struct Plane {
	size_t offset = 0;
	int32_t rowBytes = 0, rows = 0, stride = 0;
};

struct Layout {
	Plane p[3];
	int n = 0;
	size_t bytes = 0;
};

Layout layoutOf(dsp::PixelFormat f, int32_t w, int32_t h, int32_t pad, bool flip)
{
	Layout l;
	const int32_t cw = (w + 1) / 2, ch = (h + 1) / 2;
	auto add = [&](int32_t rowBytes, int32_t rows) {
		Plane &p = l.p[l.n++];
		p.offset = l.bytes;
		p.rowBytes = rowBytes;
		p.rows = rows;
		p.stride = rowBytes + pad;
		l.bytes += size_t(p.stride) * size_t(rows);
	};
	switch (f) {
	case dsp::PixelFormat::kYuyv:
	case dsp::PixelFormat::kUyvy:
		add(2 * cw * 2, h); // whole 4-byte macropixels: an odd width reads the last one
		break;
	case dsp::PixelFormat::kNv12:
	case dsp::PixelFormat::kNv21:
		add(w, h);
		add(2 * cw, ch);
		break;
	case dsp::PixelFormat::kI420:
		add(w, h);
		add(cw, ch);
		add(cw, ch);
		break;
	case dsp::PixelFormat::kI422:
		add(w, h);
		add(cw, h);
		add(cw, h);
		break;
	}
	if (flip)
		for (int i = 0; i < l.n; ++i)
			l.p[i].stride = -l.p[i].stride;
	return l;
}

dsp::ImageView viewOf(dsp::PixelFormat f, const uint8_t *buf, const Layout &l, int32_t w,
		      int32_t h)
{
	const uint8_t *base[3] = {nullptr, nullptr, nullptr};
	for (int i = 0; i < l.n; ++i) {
		const Plane &p = l.p[i];
		base[i] = buf + p.offset +
			  (p.stride < 0 ? size_t(-p.stride) * size_t(p.rows - 1) : 0);
	}
	dsp::ImageView v;
	v.format = f;
	v.width = w;
	v.height = h;
	v.plane0 = base[0];
	v.stride0 = l.p[0].stride;
	if (l.n > 1) {
		v.plane1 = base[1];
		v.stride1 = l.p[1].stride;
	}
	if (l.n > 2) {
		v.plane2 = base[2];
		v.stride2 = l.p[2].stride;
	}
	return v;
}

// Fills buf with the payload from *pos on, cyclically (zeros when there is none).
void fill(std::vector<uint8_t> *buf, const uint8_t *payload, size_t n, size_t *pos)
{
	for (uint8_t &b : *buf) {
		b = n ? payload[*pos % n] : 0;
		++*pos;
	}
}

bool sameBlobs(const dsp::DetectResult &a, const dsp::DetectResult &b)
{
	if (a.numClasses != b.numClasses || a.status != b.status)
		return false;
	for (int c = 0; c < a.numClasses; ++c) {
		const dsp::ClassBlobs &x = a.cls[c], &y = b.cls[c];
		if (x.count != y.count || x.components != y.components)
			return false;
		for (int i = 0; i < x.count; ++i) {
			const dsp::Blob &p = x.blob[i], &q = y.blob[i];
			if (p.area != q.area || p.cxQ16 != q.cxQ16 || p.cyQ16 != q.cyQ16 || p.x0 != q.x0 || p.y0 != q.y0 || p.x1 != q.x1 ||
			    p.y1 != q.y1)
				return false;
		}
	}
	return true;
}

bool cpuHas(dsp::SimdLevel l)
{
	if (!dsp::simdLevelBuilt(l))
		return false;
#if defined(__x86_64__)
	if (l == dsp::SimdLevel::kAvx2)
		return __builtin_cpu_supports("avx2");
	if (l == dsp::SimdLevel::kSse41)
		return __builtin_cpu_supports("sse4.1");
	return l == dsp::SimdLevel::kPortable;
#else
	return l == dsp::SimdLevel::kPortable || l == dsp::SimdLevel::kNeon;
#endif
}

struct Run {
	std::vector<uint8_t> mem;
	dsp::Detector det;
};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < kHeader)
		return 0;
	const dsp::PixelFormat fmt = dsp::PixelFormat(data[0] % 6);
	const bool flip = data[0] & 0x80;
	const bool useBg = data[0] & 0x40;
	const int bgFrames = (data[0] & 0x20) ? 2 : 1;
	const Table *t = tableFor((data[1] & 15) % kTables);
	if (t == nullptr)
		std::abort(); // building the tables cannot fail
	static const dsp::SimdLevel kLevels[] = {dsp::SimdLevel::kPortable, dsp::SimdLevel::kSse41,
						 dsp::SimdLevel::kAvx2, dsp::SimdLevel::kNeon};
	dsp::SimdLevel simd = kLevels[(data[1] >> 4) & 3];
	if (!cpuHas(simd))
		simd = dsp::SimdLevel::kPortable;
	const int32_t w = 1 + data[2] % 48, h = 1 + data[3] % 40;
	const int32_t pad = data[4] & 15;

	dsp::DetectConfig dc = t->base;
	dc.width = w;
	dc.height = h;
	dc.format = fmt;
	dc.table = &t->table;
	dc.chromaMap = &t->map;
	dc.openIterations = data[5] & 3;
	dc.closeIterations = (data[5] >> 2) & 3;
	dc.minBlobArea = (data[5] >> 4) & 15;
	// Small capacities make the labeller's overflow paths reachable on small frames.
	dc.maxLabels = (data[6] & 0x80) ? dc.maxLabels : 1 + (data[6] & 63);
	dc.maxRuns = (data[7] & 0x80) ? dc.maxRuns : 1 + (data[7] & 127) * 4;
	dc.useBackground = useBg;
	dc.background.threshold = data[8];
	dc.background.noiseGainQ4 = data[9];
	dc.background.trackGain = data[6] & 0x40;
	dc.background.markerThreshold = data[8] >> 2;

	const Layout lay = layoutOf(fmt, w, h, pad, flip);
	const uint8_t *payload = data + kHeader;
	const size_t n = size - kHeader;
	size_t pos = 0;
	std::vector<uint8_t> frame(lay.bytes);

	Run runs[2];
	const dsp::SimdLevel levels[2] = {simd, dsp::SimdLevel::kPortable};
	const int kernels = simd == dsp::SimdLevel::kPortable ? 1 : 2;
	for (int k = 0; k < kernels; ++k) {
		dc.simd = levels[k];
		const size_t need = dsp::detectorBytes(dc);
		if (need == 0)
			std::abort(); // every config made above is valid
		runs[k].mem.assign(need, 0);
		if (!runs[k].det.init(dc, runs[k].mem.data(), need).ok())
			std::abort();
	}
	if (useBg) {
		for (int f = 0; f < bgFrames; ++f) {
			fill(&frame, payload, n, &pos);
			const dsp::ImageView v = viewOf(fmt, frame.data(), lay, w, h);
			for (int k = 0; k < kernels; ++k)
				if (!runs[k].det.background().accumulate(v).ok())
					std::abort(); // same size and layout: must be accepted
		}
		for (int k = 0; k < kernels; ++k)
			if (!runs[k].det.background().finish().ok())
				std::abort();
	}
	fill(&frame, payload, n, &pos);
	const dsp::ImageView v = viewOf(fmt, frame.data(), lay, w, h);
	dsp::DetectResult out[2];
	for (int k = 0; k < kernels; ++k) {
		(void)runs[k].det.detect(v, &out[k]);
		if (out[k].status.errors & dsp::kErrInput)
			std::abort(); // the view matches the config
	}
	if (kernels == 2 && !sameBlobs(out[0], out[1]))
		std::abort(); // the kernels must agree (classify.hpp)
	return 0;
}
