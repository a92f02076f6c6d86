// The first pass of classifyRowsFast: every vector twin (SSE4.1, AVX2 on x86-64; NEON on
// ARM) writes exactly the portable kernel's candidate list, for every chroma layout,
// odd counts, unaligned starts, random and mostly grey chroma; the list itself is the
// brute-force one.
#include "dsp/candidates.hpp"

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

TEST(Candidates, TwinsMatchPortableOnEveryLayout) {
	const ChromaClassMap &map = markerMap();
	// The marker boxes leave a box around grey free; the grey noise below is mostly inside.
	ASSERT_TRUE(map.hasFreeBox);
	std::printf("free box u %d..%d v %d..%d\n", map.freeULo, map.freeUHi, map.freeVLo, map.freeVHi);
	ASSERT_LE(map.freeULo, 122);
	ASSERT_GE(map.freeUHi, 134);
	ASSERT_LE(map.freeVLo, 122);
	ASSERT_GE(map.freeVHi, 134);
	const std::vector<Named> ts = twins();
#if defined(__x86_64__) || defined(__ARM_NEON)
	EXPECT_FALSE(ts.empty()) << "no vector twin built or runnable here";
#endif
	std::mt19937 rng(99);
	int64_t found = 0, cases = 0;
	for (int mix = 0; mix < 3; ++mix) {
		for (int32_t n : {0, 1, 2, 7, 8, 9, 15, 16, 17, 31, 32, 33, 63, 64, 65, 100, 255, 256}) {
			for (int layout = 0; layout < 5; ++layout) {
				for (int32_t offset : {0, 1, 3}) {
					// layout: 0 YUYV (u = p + 1, v = p + 3, step 4), 1 UYVY (u = p, v = p + 2),
					// 2 NV12 (u = p, v = p + 1), 3 NV21 (v = p, u = p + 1), 4 planar.
					const int32_t step = layout < 2 ? 4 : layout < 4 ? 2 : 1;
					const size_t bytes = size_t(offset) + size_t(step) * size_t(n) + 4;
					std::vector<uint8_t> a(bytes), b(bytes);
					std::uniform_int_distribution<int> grey(-6, 6);  // mostly inside the square, some just outside
					for (size_t i = 0; i < bytes; ++i) {
						// mix 0: random; 1: grey with noise and a few saturated bytes; 2: all grey.
						const bool spike = mix == 1 && rng() % 23 == 0;
						a[i] = mix == 0 || spike ? uint8_t(rng()) : uint8_t(128 + grey(rng));
						b[i] = mix == 0 || spike ? uint8_t(rng()) : uint8_t(128 + grey(rng));
					}
					const uint8_t *p = a.data() + offset;
					const uint8_t *u = p, *v = p;
					switch (layout) {
					case 0: u = p + 1; v = p + 3; break;
					case 1: u = p; v = p + 2; break;
					case 2: u = p; v = p + 1; break;
					case 3: v = p; u = p + 1; break;
					default: u = p; v = b.data() + offset; break;
					}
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
	EXPECT_EQ(cases, 3 * 18 * 5 * 3);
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
