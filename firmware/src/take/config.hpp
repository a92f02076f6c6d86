#pragma once
// mocapi.conf: the take's settings, INI style. Every key, its unit, range and default
// is documented in take/README.md; this header is the parsed form in human units.
// Conversion to the dsp configs (class table, DetectConfig, TrackerConfig) happens in
// app/dsp_config.* so this file stays independent of the dsp structs.
#include <string>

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
	// [marker.shoulder], [marker.elbow], [marker.hand]: dsp::MarkerColour order.
	MarkerConfig marker[3];
	// [body]
	int leftSign = +1;	     // left = +x -> +1, -x -> -1
	double rest[3] = {0, -1, 0}; // unit rest direction of every bone
	// [background] (dsp::BackgroundConfig)
	int bgThreshold = 20;	    // base tolerance, distance units 0..255
	double bgLumaWeight = 0.25; // weight of |dY| against |dU| + |dV|
	double bgNoiseGain = 2.0;   // tolerance added per unit of learning spread
	bool bgTrackGain = true;    // follow exposure and white balance gains per frame (background.hpp)
	int bgMarkerThreshold = 20; // base tolerance where the empty scene has a marker's colour
	double bgMarkerLumaWeight = 1.0; // weight of |dY| alone there
	double bgMarkerNoiseGain = 2.0;  // tolerance added per unit of learning spread there
	int bgMarkerEdgeLuma = 32;       // luma-alone pixels beside a pixel this much darker stay background
	int bgFrames = 0;	    // 0 = every frame of *_bg.y4m (at most 255)
	// [detect]
	bool fullRange = false; // yuv_range = full | limited
	int openIterations = 0;  // opening erases the thin ring a forearm leaves of an elbow ball
	int closeIterations = 1;
	int minAreaPx = 12;
	// [tracker] (dsp::TrackerConfig)
	double maxRayGapMm = 15;
	double maxReprojPx = 3;
	double predictMs = 150;
	double dampMs = 100;
	double predGateMm = 200;
	int boneLearnFrames = dsp::kTrackBoneLearnFrames;
	double boneTolerance = 0.15;
	double boneToleranceMinMm = 25;
	double midlineXMm = 0;
	double volumeMin[3] = {-1500, -1000, -1500};
	double volumeMax[3] = {1500, 2000, 1500};
	// [filter] One Euro; defaults are dsp/one_euro.hpp's (one source of truth)
	bool oneEuro = true;
	double minCutoffHz = dsp::kOneEuroMinCutoffHzQ16 / 65536.0;
	double beta = dsp::kOneEuroBetaQ16 / 65536.0; // Hz per (mm/s)
	double dCutoffHz = dsp::kOneEuroDCutoffHzQ16 / 65536.0;
};

// Marker defaults before a file is applied (radii per colour: shoulder, elbow, hand).
inline constexpr double kDefaultRadiusMm[3] = {20, 20, 35};

// Parses `text` (the contents of `fileName`, used in messages). False with *err set to
// "FILE:LINE: [section] key: what is wrong" (or "FILE: missing ..." for absent items).
[[nodiscard]] bool parseTakeConfig(const std::string &text, const std::string &fileName,
				   TakeConfig *out, std::string *err);
// Reads and parses a file.
[[nodiscard]] bool loadTakeConfig(const std::string &path, TakeConfig *out, std::string *err);

} // namespace mocapi::fw
