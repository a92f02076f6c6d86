#pragma once
// Ray-casting renderer for one camera and the sensor model that turns linear radiance
// into 8-bit YUV planes.
//
// Rendering: the static set is rendered once (2x2 samples per pixel). Per frame, actor
// primitives are culled to 16x16 tiles by their projected (distorted) bounding boxes;
// each pixel of a touched tile casts its centre ray, and pixels whose 8-neighbourhood
// sees different primary hits (edges) are supersampled ss x ss. Every ray goes through
// an observed pixel position d, undistorted with calib_model::undistort.
#include <cstdint>
#include <vector>

#include "camera.hpp"
#include "scene.hpp"
#include "take/y4m_writer.hpp"

namespace mocapi::synth {

class Renderer {
public:
	Renderer(const SynthCamera &cam, const StaticScene &scene, const Light &light, int supersample);

	// Renders radiance (linear RGB, row-major W*H) and the primary hit per pixel centre
	// (index into prims, -1 = static set). prims may be null (empty scene).
	void render(const std::vector<Prim> *prims, std::vector<Rgb> *rad, std::vector<int> *ids);

	[[nodiscard]] const SynthCamera &camera() const { return cam_; }
	[[nodiscard]] int edgePixels() const { return edgePixels_; }

private:
	[[nodiscard]] Rgb shadeHit(const std::vector<Prim> &prims, const Hit &h, V3 d) const;
	// Ray through observed position (u, v) inside the image: the undistorted position is
	// interpolated bilinearly from calib_model::undistort at the surrounding pixel centres
	// (interpolation error < 1e-4 px for the mild distortions used here).
	[[nodiscard]] V3 subRay(double u, double v) const;

	SynthCamera cam_;
	const StaticScene &scene_;
	Light light_;
	int ss_;
	std::vector<V3> centreDir_;
	std::vector<fw::Pixel> undist_;  // undistort() of every pixel centre
	M3 camToWorld_;
	std::vector<Rgb> background_;
	std::vector<std::vector<int>> tiles_;
	int edgePixels_ = 0;
};

// Sensor and ISP: value = gamma(radiance * gain * wb) + N(0, sigma) in 8-bit RGB code
// values, then BT.601 limited-range YUV with rounding; chroma averaged over pixel pairs
// (4:2:2) or 2x2 blocks (4:2:0). Noise comes from a counter-based generator seeded by `seed`.
struct YuvFrame {
	int width = 0, height = 0;
	fw::Y4mChroma chroma = fw::Y4mChroma::k422;
	std::vector<uint8_t> y, u, v;
	[[nodiscard]] int chromaWidth() const { return (width + 1) / 2; }
	[[nodiscard]] int chromaHeight() const { return chroma == fw::Y4mChroma::k422 ? height : (height + 1) / 2; }
};

// Scratch buffers are kept between calls (one thread).
void develop(const std::vector<Rgb> &rad, int width, int height, double gain, Rgb wb, double sigma,
	     uint64_t seed, fw::Y4mChroma chroma, YuvFrame *out);

// Inverse of the BT.601 limited-range conversion (clamped 0..255), then HSV:
// hue degrees [0, 360), saturation and value percent.
void yuvToHsv(int y, int u, int v, double *h, double *s, double *val);
void rgbToHsv(double r, double g, double b, double *h, double *s, double *val);

} // namespace mocapi::synth
