#pragma once
// The one place frame sources are made from the configuration: one line per source type.
#include <cstdint>
#include <memory>
#include <string>

#include "hal/frame_source.hpp"
#include "live/run_config.hpp"

namespace mocapi::fw {

// What a camera looks at: the scene, or (replay cameras only: their `empty` file) the empty
// scene while the background is learned. Live cameras see whatever is there.
enum class Scene : uint8_t { kLive, kEmpty };

// epochNs: the shared capture time of frame 0 of replay cameras (so two of them pair), read
// when they start; it must outlive the source.
[[nodiscard]] std::unique_ptr<hal::FrameSource> makeFrameSource(const RunConfig &cfg, int view,
								Scene scene,
								const uint64_t *epochNs,
								std::string *err);

} // namespace mocapi::fw
