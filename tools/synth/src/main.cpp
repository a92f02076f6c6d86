// mocapi-synth: renders a synthetic stereo take with ground truth (see README.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <sstream>

#include "hostile_cli.hpp"
#include "take.hpp"

using namespace mocapi::synth;

namespace {

bool parseTriple(const std::string &s, double out[3])
{
	std::string t = s;
	for (char &c : t)
		if (c == ',')
			c = ' ';
	std::istringstream in(t);
	return static_cast<bool>(in >> out[0] >> out[1] >> out[2]);
}

} // namespace

int main(int argc, char **argv)
{
	SynthOptions o;
	CLI::App app{"mocapi-synth: render a synthetic stereo take (two Y4M streams, background frames, "
		     "calibration points, mocapi.conf and ground truth)"};
	std::string size = "640x480", chroma = "422", wbl = "1.06,1.0,0.93", wbr = "0.95,1.0,1.05";
	std::string target = "0,-40,0";
	app.add_option("-o,--out", o.outDir, "Output take directory (created)")->required();
	app.add_option("--size", size, "Image size WxH")->capture_default_str();
	app.add_option("--frames", o.frames, "Number of frames")->capture_default_str()->check(CLI::PositiveNumber);
	app.add_option("--fps", o.fps, "Frame rate")->capture_default_str()->check(CLI::PositiveNumber);
	app.add_option("--motion", o.motion, "Parametric motion: spread, reach, wave, cross")
		->capture_default_str()->check(CLI::IsMember({"spread", "reach", "wave", "cross"}));
	app.add_option("--bvh", o.bvh, "Drive the arms from a BVH clip (path, or a name in tools/synth/motions/, "
				       "e.g. 005_02); overrides --motion");
	app.add_option("--bvh-start", o.bvhStart, "First clip frame used")->capture_default_str()->check(CLI::NonNegativeNumber);
	app.add_option("--background", o.background,
		       "procedural, or a photo backdrop: coffee, chelsea (tools/synth/backgrounds/) or any PNG path")
		->capture_default_str();
	app.add_option("--focal", o.focal, "Focal length, pixels")->capture_default_str()->check(CLI::PositiveNumber);
	app.add_option("--cam-distance", o.camDistance, "Camera centres' z, mm in front of the actor")->capture_default_str();
	app.add_option("--baseline", o.baseline, "Camera separation along x, mm")->capture_default_str();
	app.add_option("--cam-height", o.camHeight, "Camera centres' y, mm (0 = mid chest)")->capture_default_str();
	app.add_option("--target", target, "Point both cameras look at, x,y,z mm")->capture_default_str();
	app.add_option("--k1", o.k1, "Radial distortion k1 (barrel < 0), scale s = focal")->capture_default_str();
	app.add_option("--k2", o.k2, "Radial distortion k2")->capture_default_str();
	app.add_option("--wb-left", wbl, "Left camera white balance gains r,g,b")->capture_default_str();
	app.add_option("--wb-right", wbr, "Right camera white balance gains r,g,b")->capture_default_str();
	app.add_option("--noise", o.noise, "Sensor noise sigma, 8-bit RGB code values")->capture_default_str()->check(CLI::NonNegativeNumber);
	app.add_option("--exposure-drift", o.exposureDrift, "Relative amplitude of the slow exposure drift (0.1 = +-10 %)")
		->capture_default_str()->check(CLI::Range(0.0, 0.9));
	app.add_option("--exposure-period", o.exposurePeriod, "Seconds per exposure drift cycle")
		->capture_default_str()->check(CLI::PositiveNumber);
	app.add_option("--bg-frames", o.bgFrames, "Frames in *_bg.y4m")->capture_default_str()->check(CLI::PositiveNumber);
	app.add_option("--supersample", o.supersample, "Samples per axis on edge pixels")->capture_default_str()->check(CLI::Range(1, 8));
	app.add_option("--calib-points", o.calibPoints, "Calibration object points (8 = box corners, 24, or N >= 6)")
		->capture_default_str()->check(CLI::Range(6, 10000));
	app.add_option("--calib-noise", o.calibNoise, "Gaussian noise on calibration projections, px")
		->capture_default_str()->check(CLI::NonNegativeNumber);
	app.add_option("--seed", o.seed, "Random seed (noise, calibration noise)")->capture_default_str();
	app.add_option("--chroma", chroma, "Y4M chroma: 422 (I422) or 420jpeg")->capture_default_str()
		->check(CLI::IsMember({"422", "420jpeg"}));
	app.add_flag("-q,--quiet", o.quiet, "No progress output");
	HostileCli hostile;
	addHostileOptions(app, &o, &hostile);
	CLI11_PARSE(app, argc, argv);
	applyHostile(app, &o, hostile);

	if (std::sscanf(size.c_str(), "%dx%d", &o.width, &o.height) != 2) {
		std::fprintf(stderr, "mocapi-synth: bad --size %s (want WxH)\n", size.c_str());
		return 2;
	}
	double t[3];
	if (!parseTriple(wbl, t)) {
		std::fprintf(stderr, "mocapi-synth: bad --wb-left\n");
		return 2;
	}
	o.wb[0] = {t[0], t[1], t[2]};
	if (!parseTriple(wbr, t)) {
		std::fprintf(stderr, "mocapi-synth: bad --wb-right\n");
		return 2;
	}
	o.wb[1] = {t[0], t[1], t[2]};
	if (!parseTriple(target, t)) {
		std::fprintf(stderr, "mocapi-synth: bad --target\n");
		return 2;
	}
	o.target = {t[0], t[1], t[2]};
	o.chroma = chroma == "422" ? mocapi::fw::Y4mChroma::k422 : mocapi::fw::Y4mChroma::k420jpeg;
	std::string err;
	SynthStats st;
	if (!writeTake(o, &err, &st)) {
		std::fprintf(stderr, "mocapi-synth: %s\n", err.c_str());
		return 1;
	}
	if (!o.quiet)
		std::fprintf(stderr, "mocapi-synth: wrote %s (%d frames, %.1f s, %.1f ms/frame pair)\n", o.outDir.c_str(),
			     o.frames, st.seconds, 1000.0 * st.seconds / o.frames);
	return 0;
}
