#pragma once
// The hostile synthesizer's options: what real webcams, real markers and real rooms do to
// the picture that the clean default scene does not (tools/synth/README.md, "Hostile
// takes"). Every option is off by default; `--hostile` turns them all on with the values
// of kHostile below.
#include <cstdint>
#include <string>
#include <vector>

#include "camera.hpp"
#include "motion.hpp"
#include "render.hpp"
#include "scene.hpp"

namespace mocapi::synth {

struct HostileOptions {
	double specular = 0;         // peak highlight of the glossy balls, linear radiance (0 = matte)
	double shininess = 40;       // Blinn-Phong exponent of the highlight
	bool irregularGlove = false; // fist-shaped ellipsoid glove with a thumb instead of a ball
	bool sleeveFolds = false;    // cloth bunched over the balls where the limbs attach
	bool backdropPatches = false;// wall regions in sky blue, pink and cream behind the markers' paths
	double blurExposure = 0;     // shutter time, seconds (0 = instantaneous)
	int blurSamples = 7;         // sub-frame renders averaged over the shutter time (odd)
	double motionSpeed = 1;      // motion time runs this much faster than take time
	int jpegQuality = 0;         // MJPEG round trip at this libjpeg quality (0 = off)
	double awbDrift = 0;         // auto white balance wander: red/blue gain amplitude
	double awbPeriod = 7;        // seconds per white balance cycle
	bool genericBoxes = false;   // mocapi.conf gets one generic box per colour name, not the truth's
	double markerMm = 50;        // shoulder and elbow ball diameter
	double gloveMm = 90;         // glove size across (ball diameter; the irregular glove's mean)
};

// The values `--hostile` sets (options given explicitly on the command line win).
inline HostileOptions hostilePreset()
{
	HostileOptions h;
	h.specular = 0.9;
	h.shininess = 40;
	h.irregularGlove = true;
	h.sleeveFolds = true;
	h.backdropPatches = true;
	h.blurExposure = 1.0 / 60;
	h.blurSamples = 7;
	h.motionSpeed = 1.5;
	h.jpegQuality = 75;
	h.awbDrift = 0.05;
	h.genericBoxes = true;
	h.markerMm = 48;
	h.gloveMm = 90;
	return h;
}
// `--hostile` also raises the existing sensor options to these (unless given explicitly).
inline constexpr double kHostileNoise = 3.0;
inline constexpr double kHostileExposureDrift = 0.2;

// An HSV box as mocapi.conf writes it: hue degrees (wraps when h0 > h1), saturation and value percent.
struct HsvBox {
	int h0, h1, s0, s1, v0, v1;
};
// What a user types for "light blue", "pink" and "yellow" after a glance at a colour wheel:
// a 45-55 degree hue band around the name, anything not greyish, anything not dark. The same
// for every take: nothing is measured.
inline constexpr HsvBox kGenericBox[3] = {
	{180, 230, 25, 100, 30, 100},  // light blue (shoulders)
	{300, 350, 25, 100, 30, 100},  // pink (elbows)
	{35, 70, 35, 100, 35, 100},    // yellow (gloves)
};

// White balance gains of camera cam at time t: the fixed gains wb, with red and blue
// wandering in opposite directions (auto white balance hunting) by awbDrift.
[[nodiscard]] Rgb whiteBalance(const HostileOptions &h, Rgb wb, int cam, double t);

// Sky blue, pink and cream patches on the wall plane z = wallZ, one per marker class and
// camera, centred where that camera sees a marker of the class at a few moments of the take
// (so the marker passes in front of a region of nearly its own colour).
[[nodiscard]] std::vector<WallPatch> markerPatches(const SynthCamera cams[2], const Motion &motion,
						   const Actor &actor, double durationSec, double motionSpeed,
						   double wallZ);

// MJPEG round trip of a frame through libturbojpeg (compress at `quality` with the frame's
// own chroma subsampling, accurate DCT, then decompress to planes). Handles are kept.
class JpegRoundTrip {
public:
	JpegRoundTrip() = default;
	~JpegRoundTrip();
	JpegRoundTrip(const JpegRoundTrip &) = delete;
	JpegRoundTrip &operator=(const JpegRoundTrip &) = delete;
	// False (with err) when the codec fails.
	[[nodiscard]] bool run(YuvFrame *f, int quality, std::string *err);
	[[nodiscard]] unsigned long lastSize() const { return lastSize_; }

private:
	void *enc_ = nullptr, *dec_ = nullptr;
	unsigned long lastSize_ = 0;
};

} // namespace mocapi::synth
