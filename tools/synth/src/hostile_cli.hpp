#pragma once
// Command-line options of the hostile synthesizer (mocapi-synth only; CLI11).
#include <CLI/CLI.hpp>

#include "take.hpp"

namespace mocapi::synth {

struct HostileCli {
	bool all = false;
	CLI::Option *opt[14] = {};
};

// Adds --hostile and the individual options, bound to o->hostile.
inline void addHostileOptions(CLI::App &app, SynthOptions *o, HostileCli *cli)
{
	HostileOptions &h = o->hostile;
	int n = 0;
	app.add_flag("--hostile", cli->all,
		     "Turn on every hostile option below (values in tools/synth/README.md); options given "
		     "explicitly keep their value. Also --noise 3 and --exposure-drift 0.2 unless given");
	cli->opt[n++] = app.add_option("--specular", h.specular, "Glossy markers: highlight peak, linear radiance (0 = matte)")
				->capture_default_str()->check(CLI::Range(0.0, 10.0));
	cli->opt[n++] = app.add_option("--shininess", h.shininess, "Highlight exponent (Blinn-Phong)")
				->capture_default_str()->check(CLI::Range(1.0, 10000.0));
	cli->opt[n++] = app.add_flag("--irregular-glove", h.irregularGlove, "Fist-shaped ellipsoid glove with a thumb");
	cli->opt[n++] = app.add_flag("--sleeve-folds", h.sleeveFolds, "Cloth bunched over the balls where the limbs attach");
	cli->opt[n++] = app.add_flag("--backdrop-patches", h.backdropPatches,
				     "Sky blue, pink and cream wall regions behind the markers' paths");
	cli->opt[n++] = app.add_option("--blur", h.blurExposure, "Motion blur: shutter time, seconds (1/60 = 0.0167; 0 = off)")
				->capture_default_str()->check(CLI::Range(0.0, 1.0));
	cli->opt[n++] = app.add_option("--blur-samples", h.blurSamples, "Sub-frame renders over the shutter time (odd)")
				->capture_default_str()->check(CLI::Range(1, 63));
	cli->opt[n++] = app.add_option("--motion-speed", h.motionSpeed, "Play the motion this much faster (fast hands)")
				->capture_default_str()->check(CLI::Range(0.1, 10.0));
	cli->opt[n++] = app.add_option("--jpeg", h.jpegQuality, "MJPEG round trip at this quality (0 = off; webcams 70-85)")
				->capture_default_str()->check(CLI::Range(0, 100));
	cli->opt[n++] = app.add_option("--awb-drift", h.awbDrift, "Auto white balance wander, red/blue gain amplitude")
				->capture_default_str()->check(CLI::Range(0.0, 0.5));
	cli->opt[n++] = app.add_option("--awb-period", h.awbPeriod, "Seconds per white balance cycle")
				->capture_default_str()->check(CLI::PositiveNumber);
	cli->opt[n++] = app.add_flag("--generic-boxes", h.genericBoxes,
				     "mocapi.conf: one generic HSV box per colour name instead of boxes measured from the truth");
	cli->opt[n++] = app.add_option("--marker-mm", h.markerMm, "Shoulder and elbow ball diameter, mm")
				->capture_default_str()->check(CLI::Range(10.0, 200.0));
	cli->opt[n++] = app.add_option("--glove-mm", h.gloveMm, "Glove size across, mm")
				->capture_default_str()->check(CLI::Range(10.0, 300.0));
}

// After parsing: --hostile fills in every hostile option not given explicitly.
inline void applyHostile(const CLI::App &app, SynthOptions *o, const HostileCli &cli)
{
	if (!cli.all)
		return;
	const HostileOptions p = hostilePreset();
	HostileOptions &h = o->hostile;
	const auto unset = [&](int i) { return cli.opt[i]->count() == 0; };
	if (unset(0)) h.specular = p.specular;
	if (unset(1)) h.shininess = p.shininess;
	if (unset(2)) h.irregularGlove = p.irregularGlove;
	if (unset(3)) h.sleeveFolds = p.sleeveFolds;
	if (unset(4)) h.backdropPatches = p.backdropPatches;
	if (unset(5)) h.blurExposure = p.blurExposure;
	if (unset(6)) h.blurSamples = p.blurSamples;
	if (unset(7)) h.motionSpeed = p.motionSpeed;
	if (unset(8)) h.jpegQuality = p.jpegQuality;
	if (unset(9)) h.awbDrift = p.awbDrift;
	if (unset(10)) h.awbPeriod = p.awbPeriod;
	if (unset(11)) h.genericBoxes = p.genericBoxes;
	if (unset(12)) h.markerMm = p.markerMm;
	if (unset(13)) h.gloveMm = p.gloveMm;
	if (app.get_option("--noise")->count() == 0)
		o->noise = kHostileNoise;
	if (app.get_option("--exposure-drift")->count() == 0)
		o->exposureDrift = kHostileExposureDrift;
}

} // namespace mocapi::synth
