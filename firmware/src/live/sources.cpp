#include "live/sources.hpp"

#include "live/replay_source.hpp"

namespace mocapi::fw {

std::unique_ptr<hal::FrameSource> makeFrameSource(const RunConfig &cfg, int view, Scene scene,
						  const uint64_t *epochNs, std::string *err)
{
	const CameraConfig &c = cfg.camera[view];
	switch (c.kind) {
	case SourceKind::kReplay: {
		ReplaySourceOptions o;
		const bool empty = scene == Scene::kEmpty;
		o.file = empty ? c.empty : c.file;
		o.timestamps = empty ? "" : c.timestamps;
		o.realtime = cfg.realtime;
		o.loop = cfg.loop && !empty;
		o.epochNs = epochNs;
		if (o.file.empty()) {
			*err = std::string(view ? "right" : "left") +
			       " replay camera: no empty-scene file ([camera.*] empty)";
			return nullptr;
		}
		return std::make_unique<ReplayFrameSource>(o);
	}
	case SourceKind::kV4l2:
	case SourceKind::kLibcamera:
		break;
	}
	*err = std::string(view ? "right" : "left") + " camera: this build has no " +
	       sourceKindName(c.kind) + " source";
	return nullptr;
}

} // namespace mocapi::fw
