#pragma once
// `mocapi replay --trace FILE`: a line-oriented text log of what the pipeline saw and decided
// per frame, for tuning colours and debugging the tracker on a recording. Not a contract;
// the format may change. Per frame:
//   frame N t_us T
//    view V colour C: blob B cx cy area bbox x0,y0-x1,y1 bits 0xBB ratio R
//        rim cx cy r rms E in K/N oct 0xOO                                (one per blob)
//    pair C i j VERDICT gap G                                              (one per pairing)
//    marker M STATUS x y z blobs L R [partial]
#include <cstdio>
#include <memory>
#include <string>

#include "app/pipeline.hpp"

namespace mocapi::fw {

// A callback that appends each frame to `out` (owned by the caller, e.g. RunOutputs).
[[nodiscard]] FrameCallback traceWriter(std::FILE *out);

} // namespace mocapi::fw
