// Integer YUV -> HSV against a real-number reference, exhaustively over all 2^24
// (Y, U, V) codes for both ranges, plus fixed points and the derivation of the constants.
#include "dsp/hsv.hpp"
#include "support/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mocapi::dsp {
namespace {

// The bounds documented at the top of dsp/include/dsp/hsv.hpp.
constexpr double kMaxErrV = 0.51;
constexpr double kErrSConst = 0.51;
constexpr double kErrSTimesV = 241.0;   // |dS| <= 0.51 + 241 / Vref
constexpr double kErrHTimesD = 85.0;    // |dH| deg <= 85 / Dref, Dref >= 1

struct RefHsv {
	double h, s, v, delta;  // degrees, 0..255, 0..255, max - min (0..255)
};

struct RefMatrix {
	double yOff, cy, cs;
};

RefMatrix refMatrix(YuvRange range) {
	return range == YuvRange::kLimited ? RefMatrix{16.0, 255.0 / 219.0, 255.0 / 224.0}
					   : RefMatrix{0.0, 1.0, 1.0};
}

struct SweepStats {
	double errV = 0, errS = 0, errSTimesV = 0, errHTimesD = 0;
	double errHBand[4] = {};  // Dref >= 128, 64, 32, 8
	double errSBand[4] = {};  // Vref >= 255, 128, 64, 32
	uint64_t hueOutOfRange = 0;
	uint64_t tableMismatch = 0, tableChecked = 0;
};

// HSV of a clamped real-number RGB (the textbook formulas).
RefHsv refHsvFromRgb(double r, double g, double b) {
	const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
	double h = 0.0;
	if (d > 0.0) {
		if (mx == r)
			h = 60.0 * (g - b) / d;
		else if (mx == g)
			h = 120.0 + 60.0 * (b - r) / d;
		else
			h = 240.0 + 60.0 * (r - g) / d;
		if (h < 0.0)
			h += 360.0;
	}
	return RefHsv{h, mx > 0.0 ? 255.0 * d / mx : 0.0, mx, d};
}

// Textbook BT.601 YUV -> RGB (real numbers, clamped) -> HSV, written out plainly.
RefHsv refHsv(int y8, int u8, int v8, const RefMatrix &m) {
	constexpr double kr = 0.299, kb = 0.114, kg = 1.0 - kr - kb;
	const double y = m.cy * (y8 - m.yOff), u = m.cs * (u8 - 128), v = m.cs * (v8 - 128);
	const double r = std::clamp(y + 2.0 * (1.0 - kr) * v, 0.0, 255.0);
	const double g = std::clamp(y - 2.0 * (1.0 - kb) * kb / kg * u - 2.0 * (1.0 - kr) * kr / kg * v, 0.0, 255.0);
	const double b = std::clamp(y + 2.0 * (1.0 - kb) * u, 0.0, 255.0);
	return refHsvFromRgb(r, g, b);
}

SweepStats sweep(YuvRange range) {
	// The same real-number matrix as refHsv(), with the per-axis terms tabulated and
	// hoisted out of the inner loop (the sweep also runs under qemu).
	constexpr double kr = 0.299, kb = 0.114, kg = 1.0 - kr - kb;
	const RefMatrix m = refMatrix(range);
	double ly[256], rv[256], gu[256], gv[256], bu[256];
	for (int i = 0; i < 256; ++i) {
		ly[i] = m.cy * (i - m.yOff);
		const double c = m.cs * (i - 128);
		rv[i] = 2.0 * (1.0 - kr) * c;
		gu[i] = 2.0 * (1.0 - kb) * kb / kg * c;
		gv[i] = 2.0 * (1.0 - kr) * kr / kg * c;
		bu[i] = 2.0 * (1.0 - kb) * c;
	}
	auto clamp = [](double x) { return x < 0.0 ? 0.0 : (x > 255.0 ? 255.0 : x); };
	SweepStats st;
	for (int y = 0; y < 256; ++y) {
		for (int u = 0; u < 256; ++u) {
			const double gy = ly[y] - gu[u];
			const double b = clamp(ly[y] + bu[u]);
			for (int v = 0; v < 256; ++v) {
				const Hsv q = hsvFromYuv(uint8_t(y), uint8_t(u), uint8_t(v), range);
				const RefHsv r = refHsvFromRgb(clamp(ly[y] + rv[v]), clamp(gy - gv[v]), b);
				if (((y * 256 + u) * 256 + v) % 997 == 0) {
					// The tabulated terms agree with the plain formula.
					const RefHsv p = refHsv(y, u, v, m);
					const double dh = std::fabs(p.h - r.h);
					st.tableMismatch += std::fabs(p.v - r.v) > 1e-9 || std::fabs(p.s - r.s) > 1e-9 ||
							    std::min(dh, 360.0 - dh) > 1e-9;
					++st.tableChecked;
				}
				st.hueOutOfRange += q.h >= kHueSteps;
				st.errV = std::max(st.errV, std::fabs(q.v - r.v));
				const double es = std::fabs(q.s - r.s);
				st.errS = std::max(st.errS, es);
				if (r.v > 0.0)
					st.errSTimesV = std::max(st.errSTimesV, (es - kErrSConst) * r.v);
				const int sb = r.v >= 255.0 ? 0 : r.v >= 128.0 ? 1 : r.v >= 64.0 ? 2 : r.v >= 32.0 ? 3 : -1;
				if (sb >= 0)
					st.errSBand[sb] = std::max(st.errSBand[sb], es);
				if (r.delta >= 1.0) {
					double eh = std::fabs(q.h * (360.0 / kHueSteps) - r.h);
					eh = std::min(eh, 360.0 - eh);
					st.errHTimesD = std::max(st.errHTimesD, eh * r.delta);
					const int hb = r.delta >= 128.0 ? 0 : r.delta >= 64.0 ? 1 : r.delta >= 32.0 ? 2 : r.delta >= 8.0 ? 3 : -1;
					if (hb >= 0)
						st.errHBand[hb] = std::max(st.errHBand[hb], eh);
				}
			}
		}
	}
	return st;
}

void checkSweep(YuvRange range, const char *name) {
	const SweepStats st = sweep(range);
	mocapi::test::report("[%s] max |dV| %.4f; max |dS| %.3f (Vref=255 %.3f, >=128 %.3f, >=64 %.3f, >=32 %.3f), "
		    "max (|dS|-0.51)*Vref %.2f; max |dH|*Dref %.2f deg (Dref>=128 %.3f, >=64 %.3f, "
		    ">=32 %.3f, >=8 %.3f deg)\n",
		    name, st.errV, st.errS, st.errSBand[0], st.errSBand[1], st.errSBand[2], st.errSBand[3],
		    st.errSTimesV, st.errHTimesD, st.errHBand[0], st.errHBand[1], st.errHBand[2], st.errHBand[3]);
	EXPECT_EQ(st.hueOutOfRange, 0u);
	EXPECT_EQ(st.tableMismatch, 0u);
	EXPECT_GT(st.tableChecked, 16000u);
	EXPECT_LE(st.errV, kMaxErrV);
	EXPECT_LE(st.errSTimesV, kErrSTimesV);
	EXPECT_LE(st.errHTimesD, kErrHTimesD);
	// The bands follow from the bounds; check the headline numbers directly too.
	EXPECT_LE(st.errSBand[0], kErrSConst + kErrSTimesV / 255.0);
	EXPECT_LE(st.errHBand[0], kErrHTimesD / 128.0);
	// Not vacuous: the reference really disagrees a little somewhere.
	EXPECT_GT(st.errV, 0.0);
	EXPECT_GT(st.errHTimesD, 1.0);
}

TEST(Hsv, ExhaustiveLimitedRangeWithinDocumentedBound) { checkSweep(YuvRange::kLimited, "limited"); }

TEST(Hsv, ExhaustiveFullRangeWithinDocumentedBound) { checkSweep(YuvRange::kFull, "full"); }

TEST(Hsv, MatrixConstantsMatchTheirDerivation) {
	constexpr double kr = 0.299, kb = 0.114, kg = 1.0 - kr - kb, one = 65536.0;
	for (YuvRange range : {YuvRange::kLimited, YuvRange::kFull}) {
		const RefMatrix r = refMatrix(range);
		const YuvMatrixQ16 &m = yuvMatrix(range);
		EXPECT_EQ(m.yOffset, int32_t(r.yOff));
		EXPECT_EQ(m.cy, std::lround(r.cy * one));
		EXPECT_EQ(m.crv, std::lround(2.0 * (1.0 - kr) * r.cs * one));
		EXPECT_EQ(m.cgu, std::lround(2.0 * (1.0 - kb) * kb / kg * r.cs * one));
		EXPECT_EQ(m.cgv, std::lround(2.0 * (1.0 - kr) * kr / kg * r.cs * one));
		EXPECT_EQ(m.cbu, std::lround(2.0 * (1.0 - kb) * r.cs * one));
	}
}

TEST(Hsv, ReciprocalTablesAreRoundedQuotients) {
	EXPECT_EQ(kHueRecipQ15.v[0], 0u);
	EXPECT_EQ(kSatRecipQ16.v[0], 0u);
	for (uint32_t d = 1; d < 256; ++d) {
		EXPECT_EQ(kHueRecipQ15.v[d], uint32_t(std::lround(8388608.0 / d))) << d;
		EXPECT_EQ(kSatRecipQ16.v[d], uint32_t(std::lround(255.0 * 65536.0 / d))) << d;
	}
}

// Distance of x from the nearest half-integer (a rounding tie).
double tieDistance(double x) { return std::fabs(x - std::floor(x) - 0.5); }

TEST(Hsv, IntegerDivisionExactOnRgbGrid) {
	// On integer RGB the tables give round(true quotient); only within 0.01 of a
	// rounding tie may they land on the other neighbour (the reciprocal's own error
	// is <= 255 * 0.5 / 2^15 < 0.004 steps).
	int offAwayFromTies = 0, worstNearTies = 0, checked = 0;
	for (int r = 0; r < 256; r += 3)
		for (int g = 0; g < 256; g += 1)
			for (int b = 0; b < 256; b += 5) {
				const Hsv q = hsvFromRgb(r, g, b);
				const int mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
				EXPECT_EQ(q.v, mx);
				const double sref = mx ? 255.0 * d / mx : 0.0;
				const int es = std::abs(q.s - int(std::floor(sref + 0.5)));
				if (d == 0) {
					EXPECT_EQ(q.h, 0);
					EXPECT_EQ(q.s, 0);
					continue;
				}
				double h = mx == r ? 256.0 * (g - b) / d : mx == g ? 512.0 + 256.0 * (b - r) / d
										      : 1024.0 + 256.0 * (r - g) / d;
				if (h < 0.0)
					h += kHueSteps;
				int eh = std::abs(int(q.h) - int(std::floor(h + 0.5)) % kHueSteps);
				eh = std::min(eh, kHueSteps - eh);
				offAwayFromTies += (eh != 0 && tieDistance(h) > 0.01) + (es != 0 && tieDistance(sref) > 0.01);
				worstNearTies = std::max({worstNearTies, eh, es});
				++checked;
			}
	EXPECT_GT(checked, 1000000);
	EXPECT_EQ(offAwayFromTies, 0);
	EXPECT_LE(worstNearTies, 1);
}

TEST(Hsv, EveryRgbGivesInRangeHsvAndExactValue) {
	// Integer-only sweep of all 2^24 RGB triples: h in [0, 1536), V = max exactly,
	// S = 0 exactly for greys, and greys have hue 0.
	uint64_t bad = 0;
	for (int r = 0; r < 256; ++r)
		for (int g = 0; g < 256; ++g)
			for (int b = 0; b < 256; ++b) {
				const Hsv q = hsvFromRgb(r, g, b);
				const int mx = std::max({r, g, b}), mn = std::min({r, g, b});
				bad += q.h >= kHueSteps;
				bad += q.v != mx;
				bad += (mx == mn) && (q.h != 0 || q.s != 0);
				bad += (mx != mn) && q.s == 0 && mx - mn > 0 && 255 * (mx - mn) >= mx;  // S rounds to >= 1
			}
	EXPECT_EQ(bad, 0u);
}

TEST(Hsv, KnownColours) {
	// Limited-range 75 % colour bar red: Y = 16 + 219 * 0.299 * 0.75 = 65.1,
	// Cb = 128 - 224 * 0.5 * 0.299 * 0.75 / 0.886 = 99.6, Cr = 128 + 224 * 0.5 * 0.75 = 212.
	const Hsv red = hsvFromYuv(65, 100, 212);
	EXPECT_TRUE(red.h <= 4 || red.h >= kHueSteps - 4) << red.h;
	EXPECT_GE(red.s, 250);
	EXPECT_NEAR(red.v, 191, 2);  // 75 % of 255
	const Hsv white = hsvFromYuv(235, 128, 128);
	EXPECT_EQ(white.v, 255);
	EXPECT_EQ(white.s, 0);
	EXPECT_EQ(hsvFromYuv(16, 128, 128).v, 0);
	EXPECT_EQ(hsvFromYuv(0, 128, 128, YuvRange::kFull).v, 0);
	EXPECT_EQ(hsvFromYuv(255, 128, 128, YuvRange::kFull).v, 255);
	// Full-range yellow (255, 255, 0): Y = 0.886 * 255 = 225.9, Cb = 128 - 225.9 / 1.772 = 0.5,
	// Cr = 128 + (255 - 225.9) / 1.402 = 148.8.
	const Hsv yellow = hsvFromYuv(226, 1, 149, YuvRange::kFull);
	EXPECT_NEAR(yellow.h, kHuePerSextant, 4);
	EXPECT_GE(yellow.s, 250);
}

} // namespace
} // namespace mocapi::dsp
