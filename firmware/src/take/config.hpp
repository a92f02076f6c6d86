#pragma once
// mocapi.conf: the take's settings, INI style. Every key, its unit, range and default
// is documented in take/README.md; this header is the parsed form in human units.
// Every default is read from the dsp configs' own (never restated here); conversion to
// them (class table, DetectConfig, TrackerConfig) happens in app/dsp_config.*.
#include <string>

#include "dsp/background.hpp"
#include "dsp/detect.hpp"
#include "dsp/one_euro.hpp"
#include "dsp/tracker.hpp"

namespace mocapi::fw {

struct HsvRange {
	double hueFrom = 0, hueTo = 0; // degrees [0, 360]; hueFrom > hueTo wraps through 0
	double satFrom = 0, satTo = 0; // percent [0, 100], from <= to
	double valFrom = 0, valTo = 0; // percent [0, 100], from <= to
};

struct MarkerConfig {
	HsvRange hsv;
	double radiusMm = 0; // physical marker radius (sphere approximation)
};

struct TakeConfig {
	// The dsp configurations' own defaults, which every default below is read from.
	static constexpr dsp::BackgroundConfig kBg{};
	static constexpr dsp::DetectConfig kDetect{};
	static constexpr dsp::TrackerConfig kTrack{};

	// [marker.shoulder], [marker.elbow], [marker.hand]: dsp::MarkerColour order.
	MarkerConfig marker[3];
	// [body]
	int leftSign = +1;	     // left = +x -> +1, -x -> -1
	double rest[3] = {0, -1, 0}; // unit rest direction of every bone
	// [background] (dsp::BackgroundConfig; defaults are its own)
	int bgThreshold = kBg.threshold;		      // base tolerance, distance units 0..255
	double bgLumaWeight = kBg.lumaWeightQ8 / 256.0;	      // weight of |dY| against |dU| + |dV|
	double bgNoiseGain = kBg.noiseGainQ4 / 16.0;	      // tolerance added per unit of learning spread
	bool bgTrackGain = kBg.trackGain;		      // follow exposure and white balance gains per frame
	int bgMarkerThreshold = kBg.markerThreshold;	      // base tolerance where the empty scene has a marker's colour
	double bgMarkerLumaWeight = kBg.markerLumaWeightQ8 / 256.0; // weight of |dY| alone there
	double bgMarkerNoiseGain = kBg.markerNoiseGainQ4 / 16.0;    // tolerance added per unit of learning spread there
	int bgMarkerEdgeLuma = kBg.markerEdgeLuma; // luma-alone pixels beside a pixel this much darker stay background
	int bgFrames = 0;				      // 0 = every frame of *_bg.y4m (at most 255)
	// [detect] (dsp::DetectConfig; defaults are its own)
	bool fullRange = false; // yuv_range = full | limited
	int openIterations = kDetect.openIterations;
	int closeIterations = kDetect.closeIterations;
	int minAreaPx = int(kDetect.minBlobArea);
	// [tracker] (dsp::TrackerConfig; defaults are its own)
	double maxRayGapMm = kTrack.maxRayGapMmQ16 / 65536.0;
	double maxReprojPx = kTrack.maxReprojPxQ16 / 65536.0;
	double predictMs = kTrack.predictUs / 1000.0;
	double dampMs = kTrack.dampUs / 1000.0;
	double predGateMm = kTrack.predGateMmQ16 / 65536.0;
	int boneLearnFrames = kTrack.boneLearnFrames;
	double boneTolerance = kTrack.boneTolRatioQ16 / 65536.0;
	double boneToleranceMinMm = kTrack.boneTolMinMmQ16 / 65536.0;
	double midlineXMm = kTrack.midlineXMmQ16 / 65536.0;
	double volumeMin[3] = {kTrack.volumeMinMmQ16.x / 65536.0, kTrack.volumeMinMmQ16.y / 65536.0,
			       kTrack.volumeMinMmQ16.z / 65536.0};
	double volumeMax[3] = {kTrack.volumeMaxMmQ16.x / 65536.0, kTrack.volumeMaxMmQ16.y / 65536.0,
			       kTrack.volumeMaxMmQ16.z / 65536.0};
	// [filter] One Euro; defaults are dsp/one_euro.hpp's
	bool oneEuro = true;
	double minCutoffHz = dsp::kOneEuroMinCutoffHzQ16 / 65536.0;
	double beta = dsp::kOneEuroBetaQ16 / 65536.0; // Hz per (mm/s)
	double dCutoffHz = dsp::kOneEuroDCutoffHzQ16 / 65536.0;
};

// Marker defaults before a file is applied (radii per colour: shoulder, elbow, hand), the
// tracker's.
inline constexpr double kDefaultRadiusMm[3] = {TakeConfig::kTrack.markerRadiusMmQ16[0] / 65536.0,
					       TakeConfig::kTrack.markerRadiusMmQ16[1] / 65536.0,
					       TakeConfig::kTrack.markerRadiusMmQ16[2] / 65536.0};

// Parses `text` (the contents of `fileName`, used in messages). False with *err set to
// "FILE:LINE: [section] key: what is wrong" (or "FILE: missing ..." for absent items).
[[nodiscard]] bool parseTakeConfig(const std::string &text, const std::string &fileName,
				   TakeConfig *out, std::string *err);
// Reads and parses a file.
[[nodiscard]] bool loadTakeConfig(const std::string &path, TakeConfig *out, std::string *err);

} // namespace mocapi::fw
