// The first pass of classifyRowsFast: every vector twin (SSE4.1, AVX2 on x86-64; NEON on
// ARM) writes exactly the portable kernel's candidate list, for every chroma layout,
// odd counts, unaligned starts, random, mostly grey and near-marker chroma, rows that end
// at an unreadable page; the list itself is the brute-force one.
#include "dsp/candidates.hpp"
#include "support/guard_page.hpp"
#include "support/report.hpp"

#include <gtest/gtest.h>


#include <cstdio>
#include <memory>
#include <random>
#include <vector>

namespace mocapi::dsp {
namespace {

using Kernel = int32_t (*)(const uint8_t *, const uint8_t *, int32_t, int32_t, const ChromaClassMap &,
			   uint16_t *);

struct Named {
	const char *name;
	Kernel fn;
};

// The twins this build has and this CPU runs.
std::vector<Named> twins() {
	std::vector<Named> t;
#if defined(__x86_64__)
	if (simdLevelBuilt(SimdLevel::kSse41) && __builtin_cpu_supports("sse4.1"))
		t.push_back({"sse41", candidatePairsSse41});
	if (simdLevelBuilt(SimdLevel::kAvx2) && __builtin_cpu_supports("avx2"))
		t.push_back({"avx2", candidatePairsAvx2});
#endif
#if defined(__ARM_NEON)
	if (simdLevelBuilt(SimdLevel::kNeon))
		t.push_back({"neon", candidatePairsNeon});
#endif
	return t;
}

const ChromaClassMap &markerMap() {
	static const std::unique_ptr<ChromaClassMap> m = [] {
		const ColourBoxDeg boxes[3] = {{185, 220, 35, 100, 30, 100}, {305, 340, 35, 100, 30, 100},
					       {40, 65, 45, 100, 30, 100}};
		ClassTableQ t;
		EXPECT_TRUE(makeClassTable(boxes, 3, YuvRange::kLimited, &t).ok());
		auto p = std::make_unique<ChromaClassMap>();
		EXPECT_TRUE(buildChromaClassMap(t, p.get()).ok());
		return p;
	}();
	return *m;
}

// The coarse cells (classify.hpp: v >> 4, u >> 4) that hold a candidate: chroma drawn from
// them is near a marker colour, so a prefilter by cell passes it and the exact test decides.
std::vector<int> markedCells(const ChromaClassMap &map) {
	std::vector<int> cells;
	for (int cv = 0; cv < 16; ++cv)
		for (int cu = 0; cu < 16; ++cu)
			if ((map.coarse[cv] >> cu) & 1u)
				cells.push_back(cv * 16 + cu);
	return cells;
}

// Layout names of the tests below: 0 YUYV (u = p + 1, v = p + 3, step 4), 1 UYVY (u = p,
// v = p + 2), 2 NV12 (u = p, v = p + 1), 3 NV21 (v = p, u = p + 1), 4 planar (u, v apart).
int32_t stepOf(int layout) { return layout < 2 ? 4 : layout < 4 ? 2 : 1; }

TEST(Candidates, TwinsMatchPortableOnEveryLayout) {
	const ChromaClassMap &map = markerMap();
	// The marker boxes leave a box around grey free; the grey noise below is mostly inside.
	ASSERT_TRUE(map.hasFreeBox);
	mocapi::test::report("free box u %d..%d v %d..%d\n", map.freeULo, map.freeUHi, map.freeVLo, map.freeVHi);
	ASSERT_LE(map.freeULo, 122);
	ASSERT_GE(map.freeUHi, 134);
	ASSERT_LE(map.freeVLo, 122);
	ASSERT_GE(map.freeVHi, 134);
	const std::vector<Named> ts = twins();
#if defined(__x86_64__) || defined(__ARM_NEON)
	EXPECT_FALSE(ts.empty()) << "no vector twin built or runnable here";
#endif
	const std::vector<int> cells = markedCells(map);
	ASSERT_FALSE(cells.empty());
	std::mt19937 rng(99);
	int64_t found = 0, cases = 0;
	for (int mix = 0; mix < 4; ++mix) {
		for (int32_t n : {0, 1, 2, 7, 8, 9, 15, 16, 17, 31, 32, 33, 47, 48, 49, 63, 64, 65, 100, 255, 256, 320}) {
			for (int layout = 0; layout < 5; ++layout) {
				for (int32_t offset : {0, 1, 3}) {
					// layout: 0 YUYV (u = p + 1, v = p + 3, step 4), 1 UYVY (u = p, v = p + 2),
					// 2 NV12 (u = p, v = p + 1), 3 NV21 (v = p, u = p + 1), 4 planar.
					const int32_t step = stepOf(layout);
					const size_t bytes = size_t(offset) + size_t(step) * size_t(n) + 4;
					std::vector<uint8_t> a(bytes), b(bytes);
					std::uniform_int_distribution<int> grey(-6, 6);  // mostly inside the square, some just outside
					for (size_t i = 0; i < bytes; ++i) {
						// mix 0: random; 1: grey with noise and a few saturated bytes; 2: all grey.
						const bool spike = mix == 1 && rng() % 23 == 0;
						a[i] = mix == 0 || spike ? uint8_t(rng()) : uint8_t(128 + grey(rng));
						b[i] = mix == 0 || spike ? uint8_t(rng()) : uint8_t(128 + grey(rng));
					}
					uint8_t *p = a.data() + offset;
					uint8_t *mu = p, *mv = p;
					switch (layout) {
					case 0: mu = p + 1; mv = p + 3; break;
					case 1: mu = p; mv = p + 2; break;
					case 2: mu = p; mv = p + 1; break;
					case 3: mv = p; mu = p + 1; break;
					default: mu = p; mv = b.data() + offset; break;
					}
					// mix 3: every pair's chroma anywhere in a cell that holds a candidate.
					for (int32_t i = 0; mix == 3 && i < n; ++i) {
						const int cell = cells[rng() % cells.size()];
						mu[i * step] = uint8_t((cell % 16) * 16 + rng() % 16);
						mv[i * step] = uint8_t((cell / 16) * 16 + rng() % 16);
					}
					const uint8_t *u = mu, *v = mv;
					std::vector<uint16_t> want;
					for (int32_t i = 0; i < n; ++i)
						if (isCandidate(map, u[i * step], v[i * step]))
							want.push_back(uint16_t(i));
					std::vector<uint16_t> got(size_t(n) + 1);
					const int32_t k = candidatePairsPortable(u, v, step, n, map, got.data());
					got.resize(size_t(k));
					ASSERT_EQ(got, want) << "portable n " << n << " layout " << layout;
					for (const Named &t : ts) {
						std::vector<uint16_t> g(size_t(n) + 1);
						const int32_t kt = t.fn(u, v, step, n, map, g.data());
						g.resize(size_t(kt));
						ASSERT_EQ(g, want) << t.name << " n " << n << " layout " << layout << " offset "
								   << offset << " mix " << mix;
					}
					found += k;
					++cases;
				}
			}
		}
	}
	EXPECT_GT(found, 1000);
	EXPECT_EQ(cases, 4 * 22 * 5 * 3);
}

// A row whose last chroma byte is the last readable byte before a PROT_NONE page: a twin
// that read past u + step (n - 1) or v + step (n - 1) would fault here.
TEST(Candidates, TwinsReadNothingPastTheRow) {
	const ChromaClassMap &map = markerMap();
	const std::vector<int> cells = markedCells(map);
	// Two guarded regions (the planar layout's u and v planes end at one each).
	const mocapi::test::GuardedPage g0, g1;
	const size_t page = g0.page();
	ASSERT_NE(g0.base(), nullptr);
	ASSERT_NE(g1.base(), nullptr);
	std::mt19937 rng(3);
	for (uint8_t *b : {g0.base(), g1.base()})
		for (size_t i = 0; i < page; ++i)
			b[i] = uint8_t(rng());
	int64_t runs = 0;
	for (int layout = 0; layout < 5; ++layout) {
		const int32_t step = stepOf(layout);
		for (int32_t n = 1; n <= 330; n += n < 40 ? 1 : 29) {
			// The higher chroma byte of the last pair is end - 1.
			uint8_t *u = nullptr, *v = nullptr;
			uint8_t *last = g0.end() - 1 - int64_t{step} * (n - 1);
			switch (layout) {
			case 0: v = last; u = last - 2; break;  // YUYV: v is the higher byte
			case 1: v = last; u = last - 2; break;  // UYVY
			case 2: v = last; u = last - 1; break;  // NV12
			case 3: u = last; v = last - 1; break;  // NV21
			default: u = last; v = g1.end() - n; break;
			}
			for (int32_t i = 0; i < n; ++i) {  // near-marker chroma, so the exact test runs
				const int cell = cells[rng() % cells.size()];
				u[i * step] = uint8_t((cell % 16) * 16 + rng() % 16);
				v[i * step] = uint8_t((cell / 16) * 16 + rng() % 16);
			}
			std::vector<uint16_t> want(size_t(n) + 1), got(size_t(n) + 1);
			want.resize(size_t(candidatePairsPortable(u, v, step, n, map, want.data())));
			for (const Named &t : twins()) {
				got.assign(size_t(n) + 1, 0);
				got.resize(size_t(t.fn(u, v, step, n, map, got.data())));
				ASSERT_EQ(got, want) << t.name << " n " << n << " layout " << layout;
				++runs;
			}
		}
	}
	mocapi::test::report("%lld guarded runs\n", static_cast<long long>(runs));
}

TEST(Candidates, NoGreySquareFallsBackToPortable) {
	// A class of greys puts (128, 128) among the candidates: no free box, and every twin
	// still returns the portable list.
	const ColourBoxDeg greys[1] = {{0, 360, 0, 10, 20, 100}};
	ClassTableQ t;
	ASSERT_TRUE(makeClassTable(greys, 1, YuvRange::kLimited, &t).ok());
	auto map = std::make_unique<ChromaClassMap>();
	ASSERT_TRUE(buildChromaClassMap(t, map.get()).ok());
	EXPECT_FALSE(map->hasFreeBox);
	std::vector<uint8_t> row(4 * 70 + 4);
	std::mt19937 rng(5);
	for (auto &x : row)
		x = uint8_t(124 + rng() % 9);
	std::vector<uint16_t> want(71), got(71);
	const int32_t k = candidatePairsPortable(row.data() + 1, row.data() + 3, 4, 70, *map, want.data());
	EXPECT_GT(k, 0);
	want.resize(size_t(k));
	for (const Named &tw : twins()) {
		got.assign(71, 0);
		const int32_t kt = tw.fn(row.data() + 1, row.data() + 3, 4, 70, *map, got.data());
		got.resize(size_t(kt));
		EXPECT_EQ(got, want) << tw.name;
	}
}

} // namespace
} // namespace mocapi::dsp
