// The exposure compensation's sample kernels (gain_samples.hpp): every kernel built and
// supported here, and the one each SIMD level dispatches to, adds the same counts to the same
// bins as the portable one, row by row and through BackgroundModel::compensate on padded and
// bottom-up frames.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "dsp/background.hpp"
#include "dsp/gain_samples.hpp"
#include "support/guard_page.hpp"

namespace {

using namespace mocapi::dsp;

struct Kernel {
	const char *name;
	GainRowFn fn;
};

// The kernel compensate() gets for each level this build has and this CPU runs (the
// portable one where a level has no twin), and the AVX2 twin itself where it runs.
std::vector<Kernel> vectorKernels()
{
	std::vector<Kernel> k;
	k.push_back({"portable level", gainSamplesKernel(SimdLevel::kPortable)});
#if defined(__x86_64__)
	if (simdLevelBuilt(SimdLevel::kSse41) && __builtin_cpu_supports("sse4.1"))
		k.push_back({"sse41 level", gainSamplesKernel(SimdLevel::kSse41)});
	if (simdLevelBuilt(SimdLevel::kAvx2) && __builtin_cpu_supports("avx2")) {
		k.push_back({"avx2 level", gainSamplesKernel(SimdLevel::kAvx2)});
		k.push_back({"avx2", gainSamplesPackedAvx2});
	}
#endif
	if (simdLevelBuilt(SimdLevel::kNeon))
		k.push_back({"neon level", gainSamplesKernel(SimdLevel::kNeon)});
	return k;
}

// A model row and a frame row of width w: the frame's R', G', B' near the model's (ratios
// around the gain range and its edges), or anything at all, with dark and saturated codes.
struct Rows {
	std::vector<uint8_t> frame, by, buv; // frame: packed 4:2:2, 4 bytes per pair, exact size
};
Rows makeRows(int32_t w, bool uyvy, std::mt19937 &rng)
{
	const int32_t pairs = (w + 1) / 2;
	Rows r;
	r.frame.resize(size_t(4 * pairs));
	r.by.resize(size_t(w));
	r.buv.resize(size_t(2 * pairs));
	const int mode = int(rng() % 3);
	const auto any = [&] { return uint8_t(rng() % 256); };
	for (int32_t i = 0; i < w; ++i)
		r.by[size_t(i)] = mode == 2 ? uint8_t(rng() % 2 ? 0 : 255) : any();
	for (int32_t i = 0; i < 2 * pairs; ++i)
		r.buv[size_t(i)] = any();
	for (int32_t p = 0; p < pairs; ++p) {
		uint8_t y0 = any(), y1 = any(), u = any(), v = any();
		if (mode == 0) { // near the model: small offsets and scales
			const auto near = [&](int s) {
				const int x = s * int(224 + rng() % 64) / 256 + int(rng() % 9) - 4;
				return uint8_t(x < 0 ? 0 : x > 255 ? 255 : x);
			};
			y0 = near(r.by[size_t(2 * p)]);
			y1 = 2 * p + 1 < w ? near(r.by[size_t(2 * p + 1)]) : y0;
			u = near(r.buv[size_t(2 * p)]);
			v = near(r.buv[size_t(2 * p + 1)]);
		}
		uint8_t *q = r.frame.data() + 4 * p;
		if (uyvy) {
			q[0] = u, q[1] = y0, q[2] = v, q[3] = y1;
		} else {
			q[0] = y0, q[1] = u, q[2] = y1, q[3] = v;
		}
	}
	return r;
}

TEST(GainSamples, KernelsMatchPortableRowByRow)
{
	std::mt19937 rng(31);
	const int32_t widths[] = {1,  4,  5,  7,   12,	13,  60,  63,	64,  65,
				  67, 68, 69, 100, 131, 640, 641, 1279, 1280};
	for (const Kernel &k : vectorKernels())
		for (int32_t w : widths)
			for (int rep = 0; rep < 40; ++rep)
				for (bool uyvy : {false, true}) {
					const Rows r = makeRows(w, uyvy, rng);
					const uint8_t *p = r.frame.data();
					const uint8_t *fy = uyvy ? p + 1 : p,
						      *fu = uyvy ? p : p + 1,
						      *fv = uyvy ? p + 2 : p + 3;
					int32_t want[3 * kGainBinCount] = {},
							 got[3 * kGainBinCount] = {};
					const int32_t nWant = gainSamplesPackedPortable(
					    fy, fu, fv, r.by.data(), r.buv.data(), w, want);
					const int32_t nGot =
					    k.fn(fy, fu, fv, r.by.data(), r.buv.data(), w, got);
					ASSERT_EQ(nGot, nWant) << k.name << " width " << w;
					for (int32_t b = 0; b < 3 * kGainBinCount; ++b)
						ASSERT_EQ(got[b], want[b])
						    << k.name << " width " << w << " bin " << b;
				}
}

// Rows that end at an unreadable page (frame row, model luma row and model chroma row each
// in its own guarded page, last byte just before the guard): every kernel reads only within
// the rows and adds the portable kernel's counts.
TEST(GainSamples, KernelsReadNothingPastTheRow)
{
	const mocapi::test::GuardedPage gf, gy, gc;
	const size_t page = gf.page();
	ASSERT_NE(gf.base(), nullptr);
	ASSERT_NE(gy.base(), nullptr);
	ASSERT_NE(gc.base(), nullptr);
	std::mt19937 rng(17);
	int rows = 0;
	for (const Kernel &k : vectorKernels())
		for (int32_t w = 1; w <= 1280; w += w < 140 ? 1 : 37)
			for (bool uyvy : {false, true}) {
				const Rows r = makeRows(w, uyvy, rng);
				if (r.frame.size() > page)
					continue;
				uint8_t *f = gf.end() - r.frame.size();
				uint8_t *by = gy.end() - r.by.size();
				uint8_t *buv = gc.end() - r.buv.size();
				std::memcpy(f, r.frame.data(), r.frame.size());
				std::memcpy(by, r.by.data(), r.by.size());
				std::memcpy(buv, r.buv.data(), r.buv.size());
				const uint8_t *fy = uyvy ? f + 1 : f, *fu = uyvy ? f : f + 1,
					      *fv = uyvy ? f + 2 : f + 3;
				int32_t want[3 * kGainBinCount] = {}, got[3 * kGainBinCount] = {};
				const int32_t nWant =
				    gainSamplesPackedPortable(fy, fu, fv, by, buv, w, want);
				const int32_t nGot = k.fn(fy, fu, fv, by, buv, w, got);
				ASSERT_EQ(nGot, nWant) << k.name << " width " << w;
				for (int32_t b = 0; b < 3 * kGainBinCount; ++b)
					ASSERT_EQ(got[b], want[b])
					    << k.name << " width " << w << " bin " << b;
				++rows;
			}
	EXPECT_GT(rows, 0);
}

// Every (frame, model) value pair the division sees, through a row whose samples walk them:
// the model's R' from Y alone at U = V = 128 and the frame's likewise, so the quotient of
// every Y pair (hence R', G' and B' over their common range) is checked against the portable one.
TEST(GainSamples, KernelsMatchPortableOnEveryLumaPair)
{
	const int32_t w = 8 * 256 + 4; // one sample per frame Y at a fixed model Y
	for (const Kernel &k : vectorKernels())
		for (int s = 0; s < 256; ++s) {
			std::vector<uint8_t> frame(size_t(2 * w));
			const std::vector<uint8_t> by(size_t(w), static_cast<uint8_t>(s));
			const std::vector<uint8_t> buv(size_t(w), 128);
			for (int32_t c = 0; c < w; ++c) {
				const int32_t j = (c - 4) / 8;
				frame[size_t(2 * c)] = uint8_t(j < 0 ? 0 : j > 255 ? 255 : j);
				frame[size_t(2 * c + 1)] = 128;
			}
			int32_t want[3 * kGainBinCount] = {}, got[3 * kGainBinCount] = {};
			const uint8_t *p = frame.data();
			ASSERT_EQ(k.fn(p, p + 1, p + 3, by.data(), buv.data(), w, got),
				  gainSamplesPackedPortable(p, p + 1, p + 3, by.data(), buv.data(),
							    w, want));
			for (int32_t b = 0; b < 3 * kGainBinCount; ++b)
				ASSERT_EQ(got[b], want[b])
				    << k.name << " model Y " << s << " bin " << b;
		}
}

// compensate() with each kernel on YUYV and UYVY frames of an odd width, padded rows and
// bottom-up (negative stride): the same answers and gains frame after frame.
TEST(GainSamples, CompensateSameWithEveryKernel)
{
	const int32_t w = 163, h = 61, pairs = (w + 1) / 2;
	for (const Kernel &k : vectorKernels())
		for (PixelFormat f : {PixelFormat::kYuyv, PixelFormat::kUyvy})
			for (bool flip : {false, true}) {
				std::mt19937 rng(7);
				const int32_t stride = 4 * pairs + 12;
				std::vector<uint8_t> scene(size_t(stride * h));
				for (auto &b : scene)
					b = uint8_t(60 + rng() % 140);
				const auto view = [&](const std::vector<uint8_t> &buf) {
					return flip
						   ? ImageView::packed(
							 f, buf.data() + int64_t{stride} * (h - 1),
							 -stride, w, h)
						   : ImageView::packed(f, buf.data(), stride, w, h);
				};
				BackgroundConfig cfg;
				cfg.width = w;
				cfg.height = h;
				std::vector<uint8_t> memA(backgroundBytes(w, h) + 8),
				    memB(backgroundBytes(w, h) + 8);
				const auto aligned = [](std::vector<uint8_t> &m) {
					return m.data() +
					       ((8 - reinterpret_cast<uintptr_t>(m.data()) % 8) %
						8);
				};
				BackgroundModel a, b;
				ASSERT_TRUE(a.init(cfg, aligned(memA), backgroundBytes(w, h)).ok());
				ASSERT_TRUE(b.init(cfg, aligned(memB), backgroundBytes(w, h)).ok());
				ASSERT_TRUE(a.accumulate(view(scene)).ok());
				ASSERT_TRUE(b.accumulate(view(scene)).ok());
				ASSERT_TRUE(a.finish().ok());
				ASSERT_TRUE(b.finish().ok());
				for (int i = 0; i < 30; ++i) {
					const int scale =
					    200 + int(rng() % 112); // exposure 0.78 .. 1.22
					std::vector<uint8_t> fr(scene);
					for (size_t j = 0; j < fr.size(); ++j) {
						const int x =
						    fr[j] * scale / 256 + int(rng() % 5) - 2;
						fr[j] = uint8_t(x < 0 ? 0 : x > 255 ? 255 : x);
					}
					ASSERT_EQ(b.compensate(view(fr), k.fn),
						  a.compensate(view(fr)))
					    << k.name << " frame " << i;
					for (int c = 0; c < 3; ++c)
						ASSERT_EQ(b.gainQ8(c), a.gainQ8(c))
						    << k.name << " frame " << i;
				}
			}
}

} // namespace
