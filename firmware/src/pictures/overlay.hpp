#pragma once
// Overlay pictures for people: both camera images side by side (left | right) as one
// PNG, with the detected blobs (class-coloured boxes, centroid crosses and, white, the rim
// circle fitted to each outline, dsp/rim.hpp) and the
// reprojected 3D markers (circles with labels LS LE LH RS RE RH, coloured by status:
// green measured, yellow single-view, orange predicted).
#include <string>

#include "dsp/detect.hpp"
#include "dsp/image.hpp"
#include "dsp/pose.hpp"

namespace mocapi::fw {

struct OverlayMarker {
	double u = 0, v = 0;  // observed-pixel position of the reprojected marker
	dsp::TrackStatus status = dsp::TrackStatus::kMissing;
};

struct OverlayView {
	dsp::ImageView image;
	const dsp::DetectResult *blobs = nullptr;  // may be null
	OverlayMarker markers[dsp::kNumMarkers];
};

// Writes the PNG (libpng). False with *err set on failure.
[[nodiscard]] bool writeOverlayPng(const std::string &path, const OverlayView &left,
				   const OverlayView &right, std::string *err);

// One pixel of any ImageView layout as 8-bit RGB (BT.601 limited range).
void viewPixelRgb(const dsp::ImageView &v, int x, int y, unsigned char rgb[3]);

} // namespace mocapi::fw
