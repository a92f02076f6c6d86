#pragma once
// mocapi.conf: the take's settings, INI style. Every key, its unit, range and default
// is documented in take/README.md; this header is the parsed form in human units.
// Conversion to the dsp configs (class table, DetectConfig, TrackerConfig) happens in
// app/dsp_config.* so this file stays independent of the dsp structs.
#include <string>

namespace mocapi::fw {

struct HsvRange {
	double hueFrom = 0, hueTo = 0;  // degrees [0, 360]; hueFrom > hueTo wraps through 0
	double satFrom = 0, satTo = 0;  // percent [0, 100], from <= to
	double valFrom = 0, valTo = 0;  // percent [0, 100], from <= to
};

struct MarkerConfig {
	HsvRange hsv;
	double radiusMm = 0;  // physical marker radius (sphere approximation)
};

struct TakeConfig {
	// [marker.shoulder], [marker.elbow], [marker.hand]: dsp::MarkerColour order.
	MarkerConfig marker[3];
	// [body]
	int leftSign = +1;                   // left = +x -> +1, -x -> -1
	double rest[3] = {0, -1, 0};         // unit rest direction of every bone
	// [background]
	int bgThreshold = 24;   // 8-bit code values
	int bgFrames = 0;       // 0 = every frame of *_bg.y4m
	// [detect]
	int openIterations = 1;
	int closeIterations = 1;
	int minAreaPx = 12;
	// [tracker]
	double maxRayGapMm = 25;     // stereo pairing gate: closest distance of the two rays
	double maxReprojPx = 4;      // reject a triangulation whose reprojection error exceeds this
	double maxJumpMm = 150;      // identity gate between frames
	double predictMs = 150;      // how long a lost marker is extrapolated
	double boneTolerance = 0.2;  // allowed relative bone-length change (single-view fallback)
	// [filter] One Euro
	bool oneEuro = true;
	double minCutoffHz = 1.0;
	double beta = 0.01;          // Hz per (mm/s)
	double dCutoffHz = 1.0;
};

// Marker defaults before a file is applied (radii per colour: shoulder, elbow, hand).
inline constexpr double kDefaultRadiusMm[3] = {20, 20, 40};

// Parses `text` (the contents of `fileName`, used in messages). False with *err set to
// "FILE:LINE: [section] key: what is wrong" (or "FILE: missing ..." for absent items).
[[nodiscard]] bool parseTakeConfig(const std::string &text, const std::string &fileName, TakeConfig *out,
				   std::string *err);
// Reads and parses a file.
[[nodiscard]] bool loadTakeConfig(const std::string &path, TakeConfig *out, std::string *err);

} // namespace mocapi::fw
