#include "live/sources.hpp"

#include "hal/libcamera_source.hpp"
#include "hal/v4l2_source.hpp"
#include "live/replay_source.hpp"

namespace mocapi::fw {

namespace {

// V4L2_CID_POWER_LINE_FREQUENCY = V4L2_CID_BASE (0x00980900) + 24; value 0 = disabled.
constexpr uint32_t kV4l2CidPowerLineFrequency = 0x00980900u + 24u;

hal::CameraSettings v4l2Settings(const CameraControls &c)
{
	hal::CameraSettings s;
	// The driver's unit is 100 us; rounded, at least 1.
	if (c.exposureUs > 0)
		s.exposure = (c.exposureUs + 50) / 100 > 0 ? (c.exposureUs + 50) / 100 : 1;
	s.gain = c.gain;
	s.whiteBalanceK = c.whiteBalanceK;
	switch (c.powerLine) {
	case CameraControls::PowerLine::kAsIs:
		break;
	case CameraControls::PowerLine::k50Hz:
		s.powerLineHz = 50;
		break;
	case CameraControls::PowerLine::k60Hz:
		s.powerLineHz = 60;
		break;
	case CameraControls::PowerLine::kOff:
		s.extra[size_t(s.extraCount++)] = {kV4l2CidPowerLineFrequency, 0};
		break;
	}
	for (int i = 0; i < c.extraCount && s.extraCount < hal::CameraSettings::kMaxExtra; ++i)
		s.extra[size_t(s.extraCount++)] = {c.extra[i].id, c.extra[i].value};
	return s;
}

} // namespace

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
	case SourceKind::kV4l2: {
		hal::V4l2Options o;
		o.path = c.device;
		o.input = c.input;
		o.settings = v4l2Settings(cfg.controls);
		return std::make_unique<hal::V4l2Source>(o);
	}
	case SourceKind::kLibcamera:
		return hal::makeLibcameraSource(c.device, err);
	}
	*err = std::string(view ? "right" : "left") + " camera: unknown source type";
	return nullptr;
}

} // namespace mocapi::fw
