#include "app/dsp_config.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace mocapi::fw {

int32_t toQ16(double x)
{
	const double v = std::round(x * 65536.0);
	if (v >= 2147483647.0)
		return INT32_MAX;
	if (v <= -2147483648.0)
		return INT32_MIN;
	return int32_t(v);
}

namespace {

bool cpuHas(dsp::SimdLevel level)
{
	if (!dsp::simdLevelBuilt(level))
		return false;
	switch (level) {
	case dsp::SimdLevel::kPortable:
		return true;
#if defined(__x86_64__)
	case dsp::SimdLevel::kSse41:
		return __builtin_cpu_supports("sse4.1");
	case dsp::SimdLevel::kAvx2:
		return __builtin_cpu_supports("avx2");
#endif
	case dsp::SimdLevel::kNeon:
		return true;  // built only for boards whose CPUs have NEON
	default:
		return false;
	}
}

} // namespace

dsp::SimdLevel simdLevelForThisCpu()
{
	static const dsp::SimdLevel level = [] {
		if (const char *env = std::getenv("MOCAPI_SIMD")) {
			const struct {
				const char *name;
				dsp::SimdLevel level;
			} names[] = {{"portable", dsp::SimdLevel::kPortable},
				     {"sse41", dsp::SimdLevel::kSse41},
				     {"avx2", dsp::SimdLevel::kAvx2},
				     {"neon", dsp::SimdLevel::kNeon}};
			for (const auto &n : names)
				if (std::strcmp(env, n.name) == 0 && cpuHas(n.level))
					return n.level;
		}
		for (dsp::SimdLevel l : {dsp::SimdLevel::kAvx2, dsp::SimdLevel::kSse41, dsp::SimdLevel::kNeon})
			if (cpuHas(l))
				return l;
		return dsp::SimdLevel::kPortable;
	}();
	return level;
}

const char *simdLevelName(dsp::SimdLevel level)
{
	switch (level) {
	case dsp::SimdLevel::kSse41:
		return "sse41";
	case dsp::SimdLevel::kAvx2:
		return "avx2";
	case dsp::SimdLevel::kNeon:
		return "neon";
	default:
		return "portable";
	}
}

bool makeDetectConfig(const TakeConfig &c, int width, int height, dsp::PixelFormat format,
		      dsp::ClassTableQ *table, dsp::DetectConfig *out, std::string *err)
{
	dsp::DetectConfig d;
	d.width = width;
	d.height = height;
	d.format = format;
	dsp::ColourBoxDeg boxes[dsp::kNumColours];
	for (int i = 0; i < dsp::kNumColours; ++i) {
		const HsvRange &h = c.marker[i].hsv;
		boxes[i].hueLoDeg = int(std::lround(h.hueFrom));
		boxes[i].hueHiDeg = int(std::lround(h.hueTo));
		boxes[i].satLoPct = int(std::lround(h.satFrom));
		boxes[i].satHiPct = int(std::lround(h.satTo));
		boxes[i].valLoPct = int(std::lround(h.valFrom));
		boxes[i].valHiPct = int(std::lround(h.valTo));
	}
	const dsp::YuvRange range = c.fullRange ? dsp::YuvRange::kFull : dsp::YuvRange::kLimited;
	if (!dsp::makeClassTable(boxes, dsp::kNumColours, range, table).ok()) {
		*err = "mocapi.conf: colour classes rejected by the class table (check "
		       "hue/saturation/value)";
		return false;
	}
	d.table = table;
	d.useBackground = true;
	d.background.threshold = c.bgThreshold;
	d.background.lumaWeightQ8 = int32_t(std::lround(c.bgLumaWeight * 256));
	d.background.noiseGainQ4 = int32_t(std::lround(c.bgNoiseGain * 16));
	d.background.trackGain = c.bgTrackGain;
	d.background.markerThreshold = c.bgMarkerThreshold;
	d.background.markerLumaWeightQ8 = int32_t(std::lround(c.bgMarkerLumaWeight * 256));
	d.background.markerNoiseGainQ4 = int32_t(std::lround(c.bgMarkerNoiseGain * 16));
	d.background.markerEdgeLuma = c.bgMarkerEdgeLuma;
	d.openIterations = c.openIterations;
	d.closeIterations = c.closeIterations;
	d.minBlobArea = uint32_t(c.minAreaPx);
	d.simd = simdLevelForThisCpu();
	*out = d;
	return true;
}

dsp::TrackerConfig makeTrackerConfig(const TakeConfig &c)
{
	dsp::TrackerConfig t;
	t.leftSign = int8_t(c.leftSign);
	t.restQ30 = {int32_t(std::lround(c.rest[0] * 1073741824.0)),
		     int32_t(std::lround(c.rest[1] * 1073741824.0)),
		     int32_t(std::lround(c.rest[2] * 1073741824.0))};
	t.midlineXMmQ16 = toQ16(c.midlineXMm);
	for (int i = 0; i < dsp::kNumColours; ++i)
		t.markerRadiusMmQ16[i] = toQ16(c.marker[i].radiusMm);
	t.volumeMinMmQ16 = {toQ16(c.volumeMin[0]), toQ16(c.volumeMin[1]), toQ16(c.volumeMin[2])};
	t.volumeMaxMmQ16 = {toQ16(c.volumeMax[0]), toQ16(c.volumeMax[1]), toQ16(c.volumeMax[2])};
	t.maxRayGapMmQ16 = toQ16(c.maxRayGapMm);
	t.maxReprojPxQ16 = toQ16(c.maxReprojPx);
	t.predictUs = uint32_t(std::lround(c.predictMs * 1000));
	t.dampUs = uint32_t(std::lround(c.dampMs * 1000));
	t.predGateMmQ16 = toQ16(c.predGateMm);
	t.boneLearnFrames = c.boneLearnFrames;
	t.boneTolRatioQ16 = toQ16(c.boneTolerance);
	t.boneTolMinMmQ16 = toQ16(c.boneToleranceMinMm);
	t.oneEuro = {toQ16(c.minCutoffHz), toQ16(c.beta), toQ16(c.dCutoffHz), c.oneEuro};
	return t;
}

} // namespace mocapi::fw
