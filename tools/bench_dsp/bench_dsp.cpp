// Per-stage and whole-call timings of the detection chain on a realistic synthetic
// frame: a textured wall (learned as background), six marker discs (two per class,
// antialiased), sensor noise. One iteration = one camera frame; times are ns per frame
// (all classes: the morphology and labelling rows cover the three class planes).
//
//   mocapi-bench-dsp [--benchmark_filter=...]      (Google Benchmark flags)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "dsp/classify.hpp"
#include "dsp/detect.hpp"

using namespace mocapi::dsp;

namespace {

void yuvOf(double r, double g, double b, double *y, double *u, double *v)
{
	const double ey = (0.299 * r + 0.587 * g + 0.114 * b) / 255.0;
	*y = 16.0 + 219.0 * ey;
	*u = 128.0 + 224.0 * (b / 255.0 - ey) / 1.772;
	*v = 128.0 + 224.0 * (r / 255.0 - ey) / 1.402;
}

uint8_t q8(double x) { return uint8_t(std::lround(std::fmin(255.0, std::fmax(0.0, x)))); }

struct Frame {
	std::vector<uint8_t> y, u, v, packed;
	ImageView view;
};

// I420 or YUYV frame; discs given as (cx, cy, r, class).
Frame makeFrame(int32_t w, int32_t h, PixelFormat fmt, bool markers, uint32_t seed)
{
	struct Disc {
		double cx, cy, r;
		int cls;
	};
	std::vector<Disc> discs;
	if (markers) {
		const double s = w / 640.0;  // scale marker sizes with resolution
		discs = {{0.30 * w, 0.30 * h, 16 * s, 0}, {0.70 * w, 0.32 * h, 15 * s, 0},
			 {0.22 * w, 0.55 * h, 12 * s, 1}, {0.78 * w, 0.56 * h, 11 * s, 1},
			 {0.35 * w, 0.78 * h, 20 * s, 2}, {0.62 * w, 0.80 * h, 19 * s, 2}};
	}
	const double rgb[3][3] = {{90, 190, 255}, {255, 90, 190}, {255, 225, 40}};
	std::mt19937 rng(seed);
	std::normal_distribution<double> noise(0.0, 2.0);
	std::vector<double> Y(size_t(w) * size_t(h)), U(Y.size()), V(Y.size());
	for (int32_t py = 0; py < h; py++)
		for (int32_t px = 0; px < w; px++) {
			double by, bu, bv;
			yuvOf(110.0 + 30.0 * px / w, 115.0 + 20.0 * py / h, 105.0 + 10.0 * ((px / 40 + py / 30) % 2), &by,
			      &bu, &bv);
			for (const Disc &d : discs) {
				const double dist = std::hypot(px - d.cx, py - d.cy);
				const double a = std::fmin(1.0, std::fmax(0.0, d.r + 0.5 - dist));  // 1-px ramp
				if (a <= 0)
					continue;
				double my, mu, mv;
				yuvOf(rgb[d.cls][0], rgb[d.cls][1], rgb[d.cls][2], &my, &mu, &mv);
				by = a * my + (1 - a) * by;
				bu = a * mu + (1 - a) * bu;
				bv = a * mv + (1 - a) * bv;
			}
			const size_t i = size_t(py) * size_t(w) + size_t(px);
			Y[i] = by + noise(rng);
			U[i] = bu + 0.5 * noise(rng);
			V[i] = bv + 0.5 * noise(rng);
		}
	Frame f;
	const int32_t cw = (w + 1) / 2;
	if (fmt == PixelFormat::kYuyv) {
		f.packed.resize(size_t(4 * cw) * size_t(h));
		for (int32_t py = 0; py < h; py++)
			for (int32_t c = 0; c < cw; c++) {
				uint8_t *p = f.packed.data() + size_t(py) * size_t(4 * cw) + 4 * size_t(c);
				const size_t i = size_t(py) * size_t(w) + 2 * size_t(c);
				p[0] = q8(Y[i]);
				p[2] = q8(Y[i + 1]);
				p[1] = q8((U[i] + U[i + 1]) / 2);
				p[3] = q8((V[i] + V[i + 1]) / 2);
			}
		f.view = ImageView::packed(fmt, f.packed.data(), 4 * cw, w, h);
		return f;
	}
	const int32_t ch = (h + 1) / 2;
	f.y.resize(Y.size());
	f.u.resize(size_t(cw) * size_t(ch));
	f.v.resize(f.u.size());
	for (size_t i = 0; i < Y.size(); i++)
		f.y[i] = q8(Y[i]);
	for (int32_t r = 0; r < ch; r++)
		for (int32_t c = 0; c < cw; c++) {
			const size_t i = size_t(2 * r) * size_t(w) + 2 * size_t(c);
			f.u[size_t(r) * size_t(cw) + size_t(c)] = q8((U[i] + U[i + 1] + U[i + size_t(w)] + U[i + size_t(w) + 1]) / 4);
			f.v[size_t(r) * size_t(cw) + size_t(c)] = q8((V[i] + V[i + 1] + V[i + size_t(w)] + V[i + size_t(w) + 1]) / 4);
		}
	f.view = ImageView::planar(fmt, f.y.data(), w, f.u.data(), cw, f.v.data(), cw, w, h);
	return f;
}

// Everything one size needs, built once per benchmark run.
struct Context {
	ClassTableQ table;
	DetectConfig cfg;
	std::vector<uint8_t> mem;
	Detector det;
	Frame frame;
	bool ok = false;

	Context(int32_t w, int32_t h, PixelFormat fmt)
	{
		const ColourBoxDeg boxes[3] = {
			{185, 220, 35, 100, 30, 100},  // light blue
			{305, 340, 35, 100, 30, 100},  // pink
			{40, 65, 45, 100, 30, 100},    // yellow
		};
		if (!makeClassTable(boxes, 3, YuvRange::kLimited, &table).ok())
			return;
		cfg.width = w;
		cfg.height = h;
		cfg.format = fmt;
		cfg.table = &table;
		cfg.useBackground = true;
		cfg.openIterations = 1;
		cfg.closeIterations = 1;
		mem.resize(detectorBytes(cfg));
		if (!det.init(cfg, mem.data(), mem.size()).ok())
			return;
		for (uint32_t k = 0; k < 4; k++) {
			const Frame e = makeFrame(w, h, fmt, false, 100 + k);
			if (!det.background().accumulate(e.view).ok())
				return;
		}
		if (!det.background().finish().ok())
			return;
		frame = makeFrame(w, h, fmt, true, 7);
		DetectResult r;
		ok = det.detect(frame.view, &r).clean() && r.cls[0].count == 2 && r.cls[1].count == 2 &&
		     r.cls[2].count == 2;
	}
};

Context &context(int64_t w, int64_t h, PixelFormat fmt)
{
	static std::unique_ptr<Context> c;
	if (!c || c->cfg.width != w || c->cfg.height != h || c->cfg.format != fmt)
		c = std::make_unique<Context>(int32_t(w), int32_t(h), fmt);
	return *c;
}

PixelFormat fmtOf(int64_t f) { return f == 0 ? PixelFormat::kI420 : PixelFormat::kYuyv; }

void setLabel(benchmark::State &st, const Context &c)
{
	st.SetLabel(std::to_string(c.cfg.width) + "x" + std::to_string(c.cfg.height) +
		    (c.cfg.format == PixelFormat::kI420 ? " I420" : " YUYV") + ", 3 classes, bg on, open 1 close 1");
}

void BM_Classify(benchmark::State &st)
{
	Context &c = context(st.range(0), st.range(1), fmtOf(st.range(2)));
	if (!c.ok) {
		st.SkipWithError("setup failed");
		return;
	}
	for (auto _ : st)
		benchmark::DoNotOptimize(c.det.classifyStage(c.frame.view));
	setLabel(st, c);
}

void BM_Morphology(benchmark::State &st)
{
	Context &c = context(st.range(0), st.range(1), fmtOf(st.range(2)));
	if (!c.ok) {
		st.SkipWithError("setup failed");
		return;
	}
	(void)c.det.classifyStage(c.frame.view);
	// Open-then-close is idempotent, so repeating it on the same planes does the
	// same (data-independent) word operations every iteration.
	for (auto _ : st) {
		for (int32_t k = 0; k < c.det.numClasses(); k++)
			c.det.morphologyStage(k);
		benchmark::ClobberMemory();
	}
	setLabel(st, c);
}

void BM_Label(benchmark::State &st)
{
	Context &c = context(st.range(0), st.range(1), fmtOf(st.range(2)));
	if (!c.ok) {
		st.SkipWithError("setup failed");
		return;
	}
	(void)c.det.classifyStage(c.frame.view);
	for (int32_t k = 0; k < c.det.numClasses(); k++)
		c.det.morphologyStage(k);
	ClassBlobs out[kMaxClasses];
	for (auto _ : st) {
		for (int32_t k = 0; k < c.det.numClasses(); k++)
			benchmark::DoNotOptimize(c.det.labelStage(k, &out[k]));
		benchmark::ClobberMemory();
	}
	setLabel(st, c);
}

void BM_Detect(benchmark::State &st)
{
	Context &c = context(st.range(0), st.range(1), fmtOf(st.range(2)));
	if (!c.ok) {
		st.SkipWithError("setup failed");
		return;
	}
	DetectResult r;
	for (auto _ : st) {
		benchmark::DoNotOptimize(c.det.detect(c.frame.view, &r));
		benchmark::ClobberMemory();
	}
	setLabel(st, c);
}

// Args: width, height, format (0 = I420, 1 = YUYV).
#define MOCAPI_SIZES Args({640, 480, 0})->Args({1280, 720, 0})->Args({640, 480, 1})->Unit(benchmark::kNanosecond)
BENCHMARK(BM_Classify)->MOCAPI_SIZES;
BENCHMARK(BM_Morphology)->MOCAPI_SIZES;
BENCHMARK(BM_Label)->MOCAPI_SIZES;
BENCHMARK(BM_Detect)->MOCAPI_SIZES;

} // namespace

BENCHMARK_MAIN();
