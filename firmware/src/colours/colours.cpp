#include "colours/colours.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "dsp/hsv.hpp"
#include "pictures/view_pixel.hpp"

namespace mocapi::fw::colours {

namespace {

constexpr uint32_t pack(dsp::Hsv p) { return uint32_t(p.h) << 16 | uint32_t(p.s) << 8 | p.v; }
constexpr dsp::Hsv unpack(uint32_t x)
{
	return dsp::Hsv{uint16_t(x >> 16), uint8_t(x >> 8), uint8_t(x)};
}

// Hue steps (0..1535) of a degree count, and back.
constexpr int kHalfTurn = dsp::kHueSteps / 2;
int wrapSigned(int d)  // to -768..767
{
	d %= dsp::kHueSteps;
	if (d < -kHalfTurn)
		d += dsp::kHueSteps;
	if (d >= kHalfTurn)
		d -= dsp::kHueSteps;
	return d;
}
int hueWidthDeg(const dsp::ColourBoxDeg &b)
{
	return b.hueLoDeg <= b.hueHiDeg ? b.hueHiDeg - b.hueLoDeg : 360 - b.hueLoDeg + b.hueHiDeg;
}
// The box's hue centre in hue steps.
int hueCentre(const dsp::ColourBoxDeg &b)
{
	const double c = b.hueLoDeg + hueWidthDeg(b) / 2.0;
	return int(std::lround(std::fmod(c, 360.0) * dsp::kHueSteps / 360.0)) % dsp::kHueSteps;
}

dsp::ClassTableQ tableOf(const dsp::ColourBoxDeg *boxes, int count, dsp::YuvRange range)
{
	dsp::ClassTableQ t;
	if (!dsp::makeClassTable(boxes, count, range, &t).ok())
		t.count = 0;
	return t;
}

// The user's box made wider for finding candidates.
dsp::ColourBoxDeg widen(const dsp::ColourBoxDeg &b, int hueDeg, int satFloor, int valFloor)
{
	dsp::ColourBoxDeg w = b;
	if (hueWidthDeg(b) + 2 * hueDeg >= 359) {
		w.hueLoDeg = 0;
		w.hueHiDeg = 360;
	} else {
		w.hueLoDeg = ((b.hueLoDeg - hueDeg) % 360 + 360) % 360;
		w.hueHiDeg = (b.hueHiDeg + hueDeg) % 360;
		if (w.hueHiDeg == 0)
			w.hueHiDeg = 360;
	}
	w.satLoPct = std::min(b.satLoPct, satFloor);
	w.satHiPct = 100;
	w.valLoPct = std::min(b.valLoPct, valFloor);
	w.valHiPct = 100;
	return w;
}

// Weighted percentile of a histogram (p in 0..100): the first bin whose cumulative count
// reaches p % of the total.
int percentile(const std::vector<int64_t> &hist, int64_t total, double p)
{
	const double want = total * p / 100.0;
	int64_t acc = 0;
	for (size_t i = 0; i < hist.size(); ++i) {
		acc += hist[i];
		if (double(acc) >= want && acc > 0)
			return int(i);
	}
	return int(hist.size()) - 1;
}

int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Counts of packed HSV values inside box 0 of a one-box table.
int64_t countIn(const dsp::ClassTableQ &t, const std::vector<uint32_t> &v)
{
	int64_t n = 0;
	for (uint32_t x : v)
		n += dsp::classBits(t, unpack(x)) & 1u;
	return n;
}

} // namespace

bool ColourFinder::init(int width, int height, const dsp::ColourBoxDeg userBoxes[kClasses],
			dsp::YuvRange range, const dsp::BackgroundConfig &bg, const Params &params,
			std::string *err)
{
	width_ = width;
	height_ = height;
	range_ = range;
	params_ = params;
	for (int c = 0; c < kClasses; ++c) {
		user_[c] = userBoxes[c];
		seed_[c] = widen(userBoxes[c], params.seedHueDeg, params.seedSatFloorPct, params.seedValFloorPct);
	}
	if (!dsp::makeClassTable(seed_, kClasses, range, &seedTable_).ok()) {
		*err = "colour boxes rejected by the class table";
		return false;
	}
	const size_t n = size_t(width) * size_t(height);
	for (int v = 0; v < 2; ++v) {
		bgMem_[v].assign(dsp::backgroundBytes(width, height) + 8, 0);
		uint8_t *mem = bgMem_[v].data();
		mem += (8 - reinterpret_cast<uintptr_t>(mem) % 8) % 8;
		dsp::BackgroundConfig sized = bg;
		sized.width = width;
		sized.height = height;
		if (!bg_[v].init(sized, mem, dsp::backgroundBytes(width, height)).ok()) {
			*err = "background model rejected (check [background])";
			return false;
		}
		keptScore_[v] = -1;
		frames_[v] = 0;
	}
	frameHsv_.assign(n, 0);
	frameFg_.assign(n, 0);
	mask_.assign(n, 0);
	label_.assign(n, 0);
	stack_.clear();
	for (auto &b : blobs_)
		b.clear();
	return true;
}

bool ColourFinder::addBackground(int view, const dsp::ImageView &frame, std::string *err)
{
	if (!bg_[view].accumulate(frame).ok()) {
		*err = "background frame " + std::to_string(bg_[view].frames() + 1) +
		       " does not fit (size, layout, or more than " +
		       std::to_string(dsp::kMaxBackgroundFrames) + " frames)";
		return false;
	}
	return true;
}

bool ColourFinder::finishBackground(std::string *err)
{
	const size_t n = size_t(width_) * size_t(height_);
	for (int v = 0; v < 2; ++v) {
		if (!bg_[v].finish().ok()) {
			*err = std::string(v ? "right" : "left") + " background: no frames";
			return false;
		}
		bgHsv_[v].resize(n);
		bgRgb_[v].resize(n * 3);
		const dsp::YuvMatrixQ16 &m = dsp::yuvMatrix(range_);
		for (int y = 0; y < height_; ++y) {
			for (int x = 0; x < width_; ++x) {
				const dsp::BackgroundPixel b = bg_[v].learnedAt(x, y);
				const size_t i = size_t(y) * size_t(width_) + size_t(x);
				bgHsv_[v][i] = pack(dsp::hsvFromYuv(b.y, b.u, b.v, range_));
				const dsp::Rgb8 c = dsp::rgbFromYuv(b.y, b.u, b.v, m);
				bgRgb_[v][i * 3] = c.r;
				bgRgb_[v][i * 3 + 1] = c.g;
				bgRgb_[v][i * 3 + 2] = c.b;
			}
		}
	}
	return true;
}

void ColourFinder::addFrame(int view, const dsp::ImageView &frame)
{
	dsp::BackgroundModel &bg = bg_[view];
	(void)bg.compensate(frame);
	const int32_t lw = bg.config().lumaWeightQ8;
	for (int y = 0; y < height_; ++y) {
		for (int x = 0; x < width_; ++x) {
			const dsp::BackgroundPixel b = bg.at(x, y);
			int Y = 0, U = 128, V = 128;
			viewPixelYuv(frame, x, y, &Y, &U, &V);
			const size_t i = size_t(y) * size_t(width_) + size_t(x);
			const dsp::Hsv p = dsp::hsvFromYuv(uint8_t(Y), uint8_t(U), uint8_t(V), range_);
			frameHsv_[i] = pack(p);
			const int32_t d = dsp::backgroundDistance(b, lw, Y, U, V);
			const int32_t need = std::max<int32_t>(params_.fgMin, params_.fgFactor * (b.tol & dsp::kBackgroundTolMask));
			mask_[i] = d > need ? dsp::classBits(seedTable_, p) : 0;
		}
	}
	frameScore_ = 0;
	for (int c = 0; c < kClasses; ++c)
		sampleClass(view, c, mask_, frameHsv_);
	++frames_[view];
	if (frameScore_ > keptScore_[view]) {
		keptScore_[view] = frameScore_;
		keptHsv_[view] = frameHsv_;
		keptRgb_[view].resize(frameHsv_.size() * 3);
		const dsp::YuvMatrixQ16 &m = dsp::yuvMatrix(range_);
		for (int y = 0; y < height_; ++y)
			for (int x = 0; x < width_; ++x) {
				int Y = 0, U = 128, V = 128;
				viewPixelYuv(frame, x, y, &Y, &U, &V);
				const dsp::Rgb8 c = dsp::rgbFromYuv(Y, U, V, m);
				const size_t i = (size_t(y) * size_t(width_) + size_t(x)) * 3;
				keptRgb_[view][i] = c.r;
				keptRgb_[view][i + 1] = c.g;
				keptRgb_[view][i + 2] = c.b;
			}
	}
}

// The 4-connected components of mask bit `cls`; the round ones become samples.
void ColourFinder::sampleClass(int view, int cls, const std::vector<uint8_t> &mask,
			       const std::vector<uint32_t> &hsv)
{
	const uint8_t bit = uint8_t(1u << cls);
	const int w = width_, h = height_;
	// label_ holds a stamp per visited pixel: (frame, view, class) make it unique, so it
	// never needs clearing within a run of fewer than 2^31 / 6 frames.
	const int32_t stamp = int32_t((frames_[0] + frames_[1]) * kClasses + cls + 1);
	const double maxArea = params_.maxAreaShare * double(w) * double(h);
	const int centre = hueCentre(user_[cls]);
	std::vector<int32_t> pixels;
	for (int y0 = 0; y0 < h; ++y0)
		for (int x0 = 0; x0 < w; ++x0) {
			const size_t s = size_t(y0) * size_t(w) + size_t(x0);
			if (!(mask[s] & bit) || label_[s] == stamp)
				continue;
			pixels.clear();
			stack_.clear();
			stack_.push_back(int32_t(s));
			label_[s] = stamp;
			int bx0 = x0, bx1 = x0, by0 = y0, by1 = y0;
			while (!stack_.empty()) {
				const int32_t i = stack_.back();
				stack_.pop_back();
				pixels.push_back(i);
				const int x = i % w, y = i / w;
				bx0 = std::min(bx0, x);
				bx1 = std::max(bx1, x);
				by0 = std::min(by0, y);
				by1 = std::max(by1, y);
				const int nx[4] = {x - 1, x + 1, x, x};
				const int ny[4] = {y, y, y - 1, y + 1};
				for (int k = 0; k < 4; ++k) {
					if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h)
						continue;
					const int32_t j = ny[k] * w + nx[k];
					if ((mask[size_t(j)] & bit) && label_[size_t(j)] != stamp) {
						label_[size_t(j)] = stamp;
						stack_.push_back(j);
					}
				}
			}
			const int bw = bx1 - bx0 + 1, bh = by1 - by0 + 1;
			const double area = double(pixels.size());
			if (area > maxArea || area < bw * bh * params_.minFill ||
			    std::min(bw, bh) < params_.minAspect * std::max(bw, bh))
				continue;
			Sample smp;
			smp.view = uint8_t(view);
			for (int32_t i : pixels) {
				const int x = i % w, y = i / w;
				if (x == 0 || y == 0 || x == w - 1 || y == h - 1)
					continue;
				if ((mask[size_t(i - 1)] & bit) && (mask[size_t(i + 1)] & bit) &&
				    (mask[size_t(i - w)] & bit) && (mask[size_t(i + w)] & bit))
					smp.hsv.push_back(hsv[size_t(i)]);
			}
			if (int(smp.hsv.size()) < params_.minInterior)
				continue;
			std::vector<int> hu, sa, va;
			for (uint32_t x : smp.hsv) {
				const dsp::Hsv p = unpack(x);
				hu.push_back(wrapSigned(int(p.h) - centre));
				sa.push_back(p.s);
				va.push_back(p.v);
			}
			const size_t mid = hu.size() / 2;
			std::nth_element(hu.begin(), hu.begin() + std::ptrdiff_t(mid), hu.end());
			std::nth_element(sa.begin(), sa.begin() + std::ptrdiff_t(mid), sa.end());
			std::nth_element(va.begin(), va.begin() + std::ptrdiff_t(mid), va.end());
			smp.medianHue = hu[mid];  // relative to the user's box centre
			smp.medianSat = sa[mid];
			smp.medianVal = va[mid];
			frameScore_ += int64_t(smp.hsv.size());
			blobs_[cls].push_back(std::move(smp));
		}
}

BackdropCatch ColourFinder::backdropCatch(int view, const dsp::ColourBoxDeg &box) const
{
	BackdropCatch r;
	const dsp::ClassTableQ t = tableOf(&box, 1, range_);
	const std::vector<uint32_t> &bgv = bgHsv_[view];
	std::vector<uint8_t> in(bgv.size(), 0);
	for (size_t i = 0; i < bgv.size(); ++i)
		if (dsp::classBits(t, unpack(bgv[i])) & 1u) {
			in[i] = 1;
			++r.pixels;
		}
	r.share = bgv.empty() ? 0 : double(r.pixels) / double(bgv.size());
	if (r.pixels == 0)
		return r;
	// Largest 8-connected region (flood fill; 2 marks visited).
	const int w = width_, h = height_;
	std::vector<int32_t> st;
	for (size_t s = 0; s < in.size(); ++s) {
		if (in[s] != 1)
			continue;
		int64_t n = 0, sx = 0, sy = 0;
		st.assign(1, int32_t(s));
		in[s] = 2;
		while (!st.empty()) {
			const int32_t i = st.back();
			st.pop_back();
			const int x = i % w, y = i / w;
			++n;
			sx += x;
			sy += y;
			for (int dy = -1; dy <= 1; ++dy)
				for (int dx = -1; dx <= 1; ++dx) {
					const int xx = x + dx, yy = y + dy;
					if (xx < 0 || yy < 0 || xx >= w || yy >= h)
						continue;
					const size_t j = size_t(yy) * size_t(w) + size_t(xx);
					if (in[j] == 1) {
						in[j] = 2;
						st.push_back(int32_t(j));
					}
				}
		}
		if (n > r.regionPixels) {
			r.regionPixels = n;
			r.regionX = int(sx / n);
			r.regionY = int(sy / n);
		}
	}
	return r;
}

void ColourFinder::solve(ClassResult out[kClasses]) const
{
	for (int c = 0; c < kClasses; ++c) {
		ClassResult &r = out[c];
		r = ClassResult{};
		r.userBox = user_[c];
		r.box = user_[c];
		r.untightened = user_[c];
		for (int v = 0; v < 2; ++v)
			r.userCatch[v] = r.before[v] = r.after[v] = backdropCatch(v, user_[c]);
		const std::vector<Sample> &blobs = blobs_[c];
		if (blobs.empty())
			continue;
		// The class's centre: the pixel-weighted median of the blobs' medians.
		auto weightedMedian = [&](auto get) {
			std::vector<std::pair<int, int64_t>> v;
			int64_t total = 0;
			for (const Sample &s : blobs) {
				v.emplace_back(get(s), int64_t(s.hsv.size()));
				total += int64_t(s.hsv.size());
			}
			std::sort(v.begin(), v.end());
			int64_t acc = 0;
			for (const auto &e : v) {
				acc += e.second;
				if (2 * acc >= total)
					return e.first;
			}
			return v.back().first;
		};
		const int mHue = weightedMedian([](const Sample &s) { return s.medianHue; });
		const int mSat = weightedMedian([](const Sample &s) { return s.medianSat; });
		const int hueTol = params_.clusterHueDeg * dsp::kHueSteps / 360;
		const int satTol = params_.clusterSatPct * 255 / 100;
		const int centre = hueCentre(user_[c]);
		// Pool the accepted blobs: hue relative to centre + mHue, so the class sits in
		// the middle of the histogram whatever its hue.
		const int base = centre + mHue;
		std::vector<int64_t> hHist(size_t(dsp::kHueSteps), 0), sHist(256, 0), vHist(256, 0);
		std::vector<uint32_t> all;
		int64_t total = 0;
		for (const Sample &s : blobs) {
			if (std::abs(s.medianHue - mHue) > hueTol || std::abs(s.medianSat - mSat) > satTol) {
				++r.rejectedBlobs;
				continue;
			}
			r.samples[s.view] += int64_t(s.hsv.size());
			++r.blobs[s.view];
			for (uint32_t x : s.hsv) {
				const dsp::Hsv p = unpack(x);
				const int rel = wrapSigned(int(p.h) - base);
				++hHist[size_t(rel + kHalfTurn)];
				++sHist[p.s];
				++vHist[p.v];
				all.push_back(x);
				++total;
			}
		}
		if (total < params_.minSamples)
			continue;
		r.found = true;
		const int hLo = percentile(hHist, total, params_.lowPct) - kHalfTurn + base;
		const int hHi = percentile(hHist, total, params_.highPct) - kHalfTurn + base;
		const int hMed = percentile(hHist, total, 50) - kHalfTurn + base;
		const int sLo = percentile(sHist, total, params_.lowPct);
		const int sHi = percentile(sHist, total, params_.highPct);
		const int vLo = percentile(vHist, total, params_.lowPct);
		const int vHi = percentile(vHist, total, params_.highPct);
		r.medianHueDeg = ((hMed % dsp::kHueSteps + dsp::kHueSteps) % dsp::kHueSteps) * 360 / dsp::kHueSteps;
		r.medianSatPct = percentile(sHist, total, 50) * 100 / 255;
		r.medianValPct = percentile(vHist, total, 50) * 100 / 255;
		// Percentiles to whole degrees / percent, outwards, then the margins.
		dsp::ColourBoxDeg b;
		int loDeg = floorDiv(hLo * 360, dsp::kHueSteps) - params_.marginHueDeg;
		int hiDeg = -floorDiv(-hHi * 360, dsp::kHueSteps) + params_.marginHueDeg;
		if (hiDeg - loDeg >= 359) {
			b.hueLoDeg = 0;
			b.hueHiDeg = 360;
		} else {
			b.hueLoDeg = (loDeg % 360 + 360) % 360;
			b.hueHiDeg = (hiDeg % 360 + 360) % 360;
			if (b.hueHiDeg == 0)
				b.hueHiDeg = 360;
		}
		b.satLoPct = std::max(0, sLo * 100 / 255 - params_.marginSatPct);
		b.satHiPct = std::min(100, (sHi * 100 + 254) / 255 + params_.marginSatPct);
		b.valLoPct = std::max(0, vLo * 100 / 255 - params_.marginValLoPct);
		b.valHiPct = std::min(100, (vHi * 100 + 254) / 255 + params_.marginValHiPct);
		r.untightened = b;
		for (int v = 0; v < 2; ++v)
			r.before[v] = backdropCatch(v, b);

		// Backdrop cut: move one bound inwards at a time, the move that removes the most
		// empty-scene pixels per sample pixel lost, while the samples lost stay within the
		// budget. Counts come from the in-box marginal histograms in the dsp's units, each
		// candidate box converted by makeClassTable (exact semantics).
		const int64_t budget = int64_t(params_.lossBudget * double(total));
		int64_t lost = 0;
		const double warnPx = params_.warnShare * double(width_) * double(height_);
		for (int step = 0; step < 400; ++step) {
			const dsp::ClassTableQ t = tableOf(&b, 1, range_);
			std::vector<int64_t> bh(size_t(dsp::kHueSteps), 0), bs(256, 0), bv(256, 0);
			std::vector<int64_t> mh(size_t(dsp::kHueSteps), 0), ms(256, 0), mv(256, 0);
			int64_t bgIn = 0;
			for (int v = 0; v < 2; ++v)
				for (uint32_t x : bgHsv_[v]) {
					const dsp::Hsv p = unpack(x);
					if (!(dsp::classBits(t, p) & 1u))
						continue;
					++bh[p.h];
					++bs[p.s];
					++bv[p.v];
					++bgIn;
				}
			if (bgIn == 0)
				break;
			for (uint32_t x : all) {
				const dsp::Hsv p = unpack(x);
				if (!(dsp::classBits(t, p) & 1u))
					continue;
				++mh[p.h];
				++ms[p.s];
				++mv[p.v];
			}
			const dsp::HsvBoxQ q = t.box[0];
			// Removed counts when a bound moves from internal a to internal b (exclusive of b).
			auto rangeSum = [](const std::vector<int64_t> &hist, int from, int to, bool wrap) {
				int64_t s = 0;
				const int n = int(hist.size());
				for (int i = from; i != to; i = wrap ? (i + 1) % n : i + 1)
					s += hist[size_t(i)];
				return s;
			};
			double bestScore = 0;
			int64_t bestBg = 0, bestMk = 0;
			dsp::ColourBoxDeg best = b;
			for (int bound = 0; bound < 6; ++bound)
				for (int k = 1; k <= 20; ++k) {
					dsp::ColourBoxDeg nb = b;
					switch (bound) {
					case 0: nb.hueLoDeg = (b.hueLoDeg + k) % 360; break;
					case 1: nb.hueHiDeg = (b.hueHiDeg - k + 360) % 360; break;
					case 2: nb.satLoPct = b.satLoPct + k; break;
					case 3: nb.satHiPct = b.satHiPct - k; break;
					case 4: nb.valLoPct = b.valLoPct + k; break;
					default: nb.valHiPct = b.valHiPct - k; break;
					}
					if (bound == 1 && nb.hueHiDeg == 0)
						nb.hueHiDeg = 360;
					if (bound <= 1 && hueWidthDeg(nb) >= hueWidthDeg(b))
						break;  // hue would wrap past the other bound
					if (bound <= 1 && hueWidthDeg(nb) < 4)
						break;
					if (nb.satLoPct > nb.satHiPct - 4 || nb.valLoPct > nb.valHiPct - 4)
						break;
					const dsp::ClassTableQ nt = tableOf(&nb, 1, range_);
					if (nt.count != 1)
						break;
					const dsp::HsvBoxQ nq = nt.box[0];
					int64_t rb = 0, rm = 0;
					switch (bound) {
					case 0:
						rb = rangeSum(bh, q.hueLo, nq.hueLo, true);
						rm = rangeSum(mh, q.hueLo, nq.hueLo, true);
						break;
					case 1:
						rb = rangeSum(bh, (nq.hueHi + 1) % dsp::kHueSteps, (q.hueHi + 1) % dsp::kHueSteps, true);
						rm = rangeSum(mh, (nq.hueHi + 1) % dsp::kHueSteps, (q.hueHi + 1) % dsp::kHueSteps, true);
						break;
					case 2:
						rb = rangeSum(bs, q.satLo, nq.satLo, false);
						rm = rangeSum(ms, q.satLo, nq.satLo, false);
						break;
					case 3:
						rb = rangeSum(bs, nq.satHi + 1, q.satHi + 1, false);
						rm = rangeSum(ms, nq.satHi + 1, q.satHi + 1, false);
						break;
					case 4:
						rb = rangeSum(bv, q.valLo, nq.valLo, false);
						rm = rangeSum(mv, q.valLo, nq.valLo, false);
						break;
					default:
						rb = rangeSum(bv, nq.valHi + 1, q.valHi + 1, false);
						rm = rangeSum(mv, nq.valHi + 1, q.valHi + 1, false);
						break;
					}
					if (rb <= 0 || lost + rm > budget)
						continue;
					const double score = double(rb) / double(rm + 1);
					if (score > bestScore || (score == bestScore && rb > bestBg)) {
						bestScore = score;
						bestBg = rb;
						bestMk = rm;
						best = nb;
					}
				}
			// A move must remove at least one backdrop pixel per four sample pixels it
			// loses; once the backdrop catch is below the warning level only moves that
			// lose no sample pixel are taken.
			if (bestBg == 0 || bestScore < (double(bgIn) > warnPx ? 0.25 : double(bestBg)))
				break;
			b = best;
			lost += bestMk;
		}
		r.box = b;
		const dsp::ClassTableQ ft = tableOf(&b, 1, range_);
		r.keptShare = double(countIn(ft, all)) / double(total);
		for (int v = 0; v < 2; ++v)
			r.after[v] = backdropCatch(v, b);
	}
}

void ColourFinder::preview(int view, const dsp::ColourBoxDeg boxes[kClasses],
			   std::vector<uint8_t> *rgb, int *outWidth, int *outHeight) const
{
	constexpr int kGap = 4;
	const int w = width_, h = height_;
	const int cw = 2 * w + kGap;
	*outWidth = cw;
	*outHeight = h;
	rgb->assign(size_t(cw) * size_t(h) * 3, 255);
	const dsp::ClassTableQ t = tableOf(boxes, kClasses, range_);
	static const uint8_t kTint[kClasses][3] = {{0, 170, 255}, {255, 0, 170}, {255, 230, 0}};
	const bool haveFrame = !keptHsv_[view].empty();
	for (int panel = 0; panel < 2; ++panel) {
		const std::vector<uint32_t> &hsv = panel == 0 && haveFrame ? keptHsv_[view] : bgHsv_[view];
		const std::vector<uint8_t> &src = panel == 0 && haveFrame ? keptRgb_[view] : bgRgb_[view];
		const int x0 = panel == 0 ? 0 : w + kGap;
		for (int y = 0; y < h; ++y)
			for (int x = 0; x < w; ++x) {
				const size_t i = size_t(y) * size_t(w) + size_t(x);
				uint8_t *o = &(*rgb)[(size_t(y) * size_t(cw) + size_t(x0 + x)) * 3];
				const uint8_t *s = &src[i * 3];
				const uint8_t bits = dsp::classBits(t, unpack(hsv[i]));
				if (bits) {
					const int c = bits & 1 ? 0 : (bits & 2 ? 1 : 2);
					for (int k = 0; k < 3; ++k)
						o[k] = uint8_t((kTint[c][k] * 3 + s[k]) / 4);
				} else {
					// Everything no box catches: grey and dimmed, so the catches stand out.
					const int l = (s[0] * 77 + s[1] * 150 + s[2] * 29) >> 8;
					const uint8_t g = uint8_t(30 + l * 2 / 5);
					o[0] = o[1] = o[2] = g;
				}
			}
	}
}

std::string boxText(const dsp::ColourBoxDeg &b)
{
	char buf[128];
	std::snprintf(buf, sizeof buf, "hue = %d..%d, saturation = %d..%d, value = %d..%d", b.hueLoDeg,
		      b.hueHiDeg, b.satLoPct, b.satHiPct, b.valLoPct, b.valHiPct);
	return buf;
}

const char *hueName(const dsp::ColourBoxDeg &b)
{
	const double c = std::fmod(b.hueLoDeg + hueWidthDeg(b) / 2.0, 360.0);
	if (hueWidthDeg(b) >= 300)
		return "any hue";
	if (c < 15 || c >= 345)
		return "red";
	if (c < 40)
		return "orange";
	if (c < 75)
		return "yellow";
	if (c < 160)
		return "green";
	if (c < 235)
		return "light blue";
	if (c < 265)
		return "blue";
	if (c < 295)
		return "purple";
	return "pink";
}

double boxVolume(const dsp::ColourBoxDeg &b)
{
	return double(hueWidthDeg(b)) * double(b.satHiPct - b.satLoPct) * double(b.valHiPct - b.valLoPct);
}

} // namespace mocapi::fw::colours
