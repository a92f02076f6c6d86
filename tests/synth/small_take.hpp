#pragma once
// The synthesizer tests' quick take: 320x240 at 275 px (the field of view of 640x480 at
// 550 px), a few frames, nothing printed.
#include <string>

#include "take.hpp"

namespace mocapi::test {

inline synth::SynthOptions smallTake(const std::string &dir, int frames = 8, int bgFrames = 3)
{
	synth::SynthOptions o;
	o.outDir = dir;
	o.width = 320;
	o.height = 240;
	o.focal = 275;
	o.frames = frames;
	o.bgFrames = bgFrames;
	o.quiet = true;
	return o;
}

} // namespace mocapi::test
