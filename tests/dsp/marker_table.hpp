#pragma once
// The class table of the detection and allocation tests: hue boxes around the hues of the
// marker colours their synthetic frames draw (test_detect.cpp's kMarker).
#include <gtest/gtest.h>

#include "dsp/classify.hpp"

namespace mocapi::dsp::testframes {

inline ClassTableQ markerTable()
{
	// Hue boxes around the marker hues (real-number HSV of the markers: ~202, ~323,
	// ~53 degrees); saturation floor keeps the grey wall out.
	const ColourBoxDeg boxes[3] = {
	    {185, 220, 35, 100, 30, 100},
	    {305, 340, 35, 100, 30, 100},
	    {40, 65, 45, 100, 30, 100},
	};
	ClassTableQ t;
	EXPECT_TRUE(makeClassTable(boxes, 3, YuvRange::kLimited, &t).ok());
	return t;
}

} // namespace mocapi::dsp::testframes
