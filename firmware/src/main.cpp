// mocapi: the board program. Subcommands:
//   calibrate  fit calib.txt from a take's calibration points (calib/calibrate_cmd)
//   replay     run a recorded take through the pipeline, write poses.csv
//   bench      time detection and the whole per-frame pipeline on a take
//   decode     print the pose packets of a serial line, a UDP port or a capture file
//   run, background, record   the live daemon and its helpers (live/daemon)
//   cameras    list the V4L2 capture devices with their formats, sizes, rates and controls,
//              and the libcamera cameras with their formats and sizes
//   setup      pick the cameras, give them stable names (udev), point the config at them
//   bridge     forward a serial line's or UDP port's packets to web viewers (tools/viewer)
//   colours    the markers' HSV boxes from a take, written into its mocapi.conf (app/colours)
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "app/cameras.hpp"
#include "app/colours.hpp"
#include "app/bridge.hpp"
#include "app/decode.hpp"
#include "app/replay.hpp"
#include "app/setup.hpp"
#include "io/input_file.hpp"
#include "calib/calibrate_cmd.hpp"
#include "live/daemon.hpp"
#include "take/convert.hpp"
#include "take/y4m.hpp"

#ifndef MOCAPI_VERSION
#define MOCAPI_VERSION "unknown"
#endif

namespace {

using namespace mocapi;

// --left/--right/--size/--fps: raw v4l2-ctl YUYV dumps (or other Y4M files) instead of
// the take's left.y4m/right.y4m.
struct InputArgs {
	std::string dir, left, right, leftBg, rightBg, size, fps;
};

void addInputOptions(CLI::App *cmd, InputArgs *a)
{
	cmd->add_option("TAKE", a->dir,
			"take directory (left.y4m, right.y4m, *_bg.y4m, calib.txt, mocapi.conf)")
	    ->required();
	cmd->add_option("--left", a->left,
			"left frames instead of TAKE/left.y4m (Y4M, or raw YUYV with --size)");
	cmd->add_option("--right", a->right, "right frames instead of TAKE/right.y4m");
	cmd->add_option("--left-bg", a->leftBg, "empty-scene frames instead of TAKE/left_bg.y4m");
	cmd->add_option("--right-bg", a->rightBg,
			"empty-scene frames instead of TAKE/right_bg.y4m");
	cmd->add_option("--size", a->size, "WxH of raw YUYV input (v4l2-ctl --stream-to dumps)");
	cmd->add_option("--fps", a->fps,
			"frame rate (30, 30000:1001, 29.97); overrides the Y4M F tag");
}

bool toInputs(const InputArgs &a, fw::TakeInputs *in, std::string *err)
{
	in->dir = a.dir;
	in->left = a.left;
	in->right = a.right;
	in->leftBg = a.leftBg;
	in->rightBg = a.rightBg;
	if (!a.size.empty() && !fw::parseSize(a.size, &in->rawWidth, &in->rawHeight)) {
		*err = "--size: '" + a.size + "' is not WxH";
		return false;
	}
	if (!a.fps.empty() && !fw::parseFps(a.fps, &in->fpsNum, &in->fpsDen)) {
		*err = "--fps: '" + a.fps + "' is not a frame rate";
		return false;
	}
	if (in->rawWidth > 0 && (a.left.empty() || a.right.empty())) {
		*err = "--size is for raw YUYV input: give --left FILE and --right FILE";
		return false;
	}
	return true;
}

int fail(const std::string &err)
{
	std::fprintf(stderr, "mocapi: %s\n", fw::printable(err).c_str());
	return 1;
}

} // namespace

int main(int argc, char **argv)
{
	CLI::App app{"mocapi: optical motion capture with two cameras and colour markers",
		     "mocapi"};
	app.set_version_flag("--version", "mocapi " MOCAPI_VERSION);
	app.require_subcommand(1);
	app.footer("Run 'mocapi COMMAND --help' for a command's options.");

	fw::CalibrateArgs calibrateArgs;
	CLI::App *calibrate = fw::addCalibrateCommand(&app, &calibrateArgs);

	InputArgs replayIn;
	fw::ReplayOptions replay;
	bool noProgress = false;
	CLI::App *rep = app.add_subcommand(
	    "replay", "run a recorded take through the pipeline, write poses CSV");
	addInputOptions(rep, &replayIn);
	rep->add_option("--csv", replay.csvPath, "poses CSV to write (default TAKE/poses.csv)");
	rep->add_option("--overlay", replay.overlayDir, "write one overlay PNG per frame into DIR");
	rep->add_option("--overlay-every", replay.overlayEvery, "overlay only every Nth frame")
	    ->check(CLI::Range(1u, 1000000u));
	rep->add_option("--plot", replay.plotPath, "write the marker trajectories as an SVG");
	rep->add_option("--trace", replay.tracePath,
			"write a per-frame text log of blobs, pairings and marker decisions");
	rep->add_option("--bvh", replay.bvhPath,
			"write the motion as BVH (upper-body skeleton, Y up, metres; Blender, three.js)");
	rep->add_flag("--no-progress", noProgress, "no progress bar even on a terminal");
	rep->add_option("--udp", replay.wire.udp,
			"send one pose packet per frame pair to HOST:PORT ([V6ADDR]:PORT; broadcast "
			"and multicast addresses too)");
	rep->add_option("--udp-bind", replay.wire.udpBind, "source address of the UDP packets");
	rep->add_option("--serial", replay.wire.serial,
			"send COBS-framed pose packets to DEV[@BAUD] (default 921600), e.g. "
			"/dev/serial/by-id/...");
	rep->add_option("--vmc", replay.wire.vmc,
			"send one VMC (OSC) bundle per frame pair to HOST:PORT (VMC receivers listen on "
			"39539), Unity axes; see PROTOCOL.md");
	rep->add_option("--capture", replay.wire.capturePath,
			"save the packets' serial byte stream to FILE");
	std::string rate;
	rep->add_option("--rate", rate,
			"realtime: pace packets by the take's timestamps (default with --udp, "
			"--serial or --vmc); max: as fast as the pipeline runs")
	    ->check(CLI::IsMember({"realtime", "max"}));

	fw::DecodeOptions decode;
	CLI::App *dec = app.add_subcommand(
	    "decode", "print pose packets (serial, UDP or a capture file) as poses CSV + seq,state");
	dec->add_option("--serial", decode.serial, "read DEV[@BAUD] (default 921600)");
	dec->add_option("--udp", decode.udp,
			"listen on PORT, or ADDR:PORT (a local address or a multicast group to join)");
	dec->add_option("FILE", decode.file, "a capture file (replay/decode --capture)");
	dec->add_option("--capture", decode.capturePath, "save the raw byte stream to FILE");
	dec->add_option("--count", decode.count, "stop after N pose packets");
	dec->add_option("--timeout", decode.idleSeconds,
			"stop after SECONDS without a packet (serial, UDP; default: never)")
	    ->check(CLI::NonNegativeNumber);

	fw::BridgeOptions bridge;
	CLI::App *bri = nullptr;
	if (fw::bridgeAvailable()) {
		bri = app.add_subcommand("bridge", "serve the avatar viewer and forward a serial "
						   "line's or UDP port's pose packets to it over WebSocket");
		bri->add_option("--serial", bridge.serial, "read DEV[@BAUD] (default 921600)");
		bri->add_option("--udp", bridge.udp,
				"listen on PORT, or ADDR:PORT (a local address or a multicast group; 0 "
				"picks a free port)");
		bri->add_option("--http", bridge.httpPort, "HTTP and WebSocket port (0 picks a free one)")
		    ->capture_default_str();
		bri->add_option("--bind", bridge.bind,
				"address to serve on (0.0.0.0: every interface; default localhost only)")
		    ->capture_default_str();
		bri->add_option("--www", bridge.www, "serve this built viewer instead of the build's");
		bri->add_option("--seconds", bridge.seconds, "stop after SECONDS (default: at SIGINT/SIGTERM)")
		    ->check(CLI::NonNegativeNumber);
	}

	InputArgs benchIn;
	fw::BenchOptions bench;
	std::string layout = "yuyv";
	double seconds = 1.0;
	CLI::App *ben =
	    app.add_subcommand("bench", "time detection and the per-frame pipeline on a take");
	addInputOptions(ben, &benchIn);
	ben->add_option("--layout", layout,
			"frame layout as the camera delivers it: yuyv, i422, nv12, i420")
	    ->capture_default_str();
	ben->add_option("--frames", bench.maxFrames, "frames to load (0 = all)")
	    ->capture_default_str();
	ben->add_option("--seconds", seconds, "minimum time per measurement")
	    ->capture_default_str();
	ben->add_option("--passes", bench.minPasses,
			"minimum passes over the frames per measurement")
	    ->capture_default_str();
	std::string benchOnly = "all";
	ben->add_option("--only", benchOnly,
			"measure only detection or the single-thread pipeline (instruction counts), or all")
	    ->check(CLI::IsMember({"all", "detect", "pipeline"}))
	    ->capture_default_str();

	InputArgs coloursIn;
	fw::ColoursOptions colours;
	bool noPreview = false;
	CLI::App *col = app.add_subcommand(
	    "colours", "find the markers' HSV boxes from the empty scene and the first frames, "
		       "write them into TAKE/mocapi.conf, save colours-left/right.png previews");
	addInputOptions(col, &coloursIn);
	col->add_option("--frames", colours.frames, "frame pairs of the actor to sample")
	    ->capture_default_str()
	    ->check(CLI::Range(1, 1000000));
	col->add_flag("--dry-run", colours.dryRun,
		      "print the boxes and write the previews; leave mocapi.conf as it is");
	col->add_option("-o,--out", colours.outPath,
			"write the edited configuration to FILE instead of TAKE/mocapi.conf");
	col->add_option("--preview-dir", colours.previewDir,
			"where colours-left.png and colours-right.png go (default: the take, or -o's "
			"folder)");
	col->add_flag("--no-preview", noPreview, "no preview pictures");

	// The live commands (live/README.md).
	fw::LiveOptions live;
	std::string liveConfig = "/etc/mocapi/mocapi.conf";
	CLI::App *run = app.add_subcommand("run", "the daemon: capture both cameras, track, stream poses");
	run->add_option("--config", liveConfig, "run configuration (live/run.conf.example)")
	    ->capture_default_str();
	run->add_option("--frames", live.frames, "stop after N processed frame pairs");
	CLI::App *bg = app.add_subcommand(
	    "background", "learn the empty scene from the cameras, write the background files");
	bg->add_option("--config", liveConfig, "run configuration")->capture_default_str();
	CLI::App *rec = app.add_subcommand(
	    "record", "run and record the tracked frame pairs as a take replay reads");
	rec->add_option("TAKE", live.recordDir, "take directory to write")->required();
	rec->add_option("--config", liveConfig, "run configuration")->capture_default_str();
	rec->add_option("--frames", live.frames, "stop after N recorded frame pairs");

	std::string camerasDev = "/dev";
	bool v4l2Only = false;
	CLI::App *cams = app.add_subcommand(
	    "cameras", "list V4L2 capture devices (formats, sizes, frame rates, controls) and "
		       "libcamera cameras (id, model, formats, sizes)");
	cams->add_option("--dev", camerasDev, "device folder to look in")->capture_default_str();
	cams->add_flag("--v4l2-only", v4l2Only, "list V4L2 devices only (libcamera not asked)");

	fw::SetupOptions setup;
	CLI::App *set = app.add_subcommand(
	    "setup", "first boot: pick the two cameras, give them stable names (a udev rule), name "
		     "them in the config, then the calibration, colour and background steps");
	set->add_option("--left", setup.left, "the left camera's node or link (else: pick from a list)");
	set->add_option("--right", setup.right, "the right camera's node or link");
	set->add_option("--by", setup.by, "match the cameras by USB port or serial number")
	    ->check(CLI::IsMember({"path", "serial"}));
	set->add_flag("--yes", setup.yes, "write without asking");
	set->add_flag("--enable", setup.enable,
		      "run systemctl enable --now mocapi at the end (without --now until the "
		      "calibration file exists)");
	set->add_option("--config", setup.configPath, "run configuration to edit")->capture_default_str();
	set->add_option("--rules", setup.rulesPath, "udev rules file to write")->capture_default_str();
	set->add_option("--dev", setup.devDir, "device folder to list cameras in")->capture_default_str();

	// Name an unknown command (CLI11 would only say that a subcommand is required).
	if (argc >= 2 && argv[1][0] != '-') {
		bool known = false;
		std::string names;
		for (const CLI::App *sub : app.get_subcommands({})) {
			known = known || sub->get_name() == argv[1];
			names += (names.empty() ? "" : ", ") + sub->get_name();
		}
		if (!known)
			return fail(std::string("unknown command '") + argv[1] + "' (commands: " +
				    names + "; try --help)");
	}
	try {
		app.parse(argc, argv);
	} catch (const CLI::ParseError &e) {
		return app.exit(e);
	}

	std::string err;
	if (calibrate->parsed())
		return fw::runCalibrate(calibrateArgs);
	if (rep->parsed()) {
		if (!toInputs(replayIn, &replay.inputs, &err))
			return fail(err);
		replay.progress = !noProgress;
		if (rate == "realtime")
			replay.rate = fw::ReplayOptions::Rate::kRealtime;
		else if (rate == "max")
			replay.rate = fw::ReplayOptions::Rate::kMax;
		const int rc = fw::runReplay(replay, stdout, &err);
		return rc ? fail(err), rc : 0;
	}
	if (ben->parsed()) {
		if (!toInputs(benchIn, &bench.inputs, &err))
			return fail(err);
		if (!fw::parseLayout(layout, &bench.layout))
			return fail("--layout: '" + layout +
				    "' is not one of yuyv, i422, nv12, i420");
		if (!(seconds >= 0 && seconds <= 3600) || bench.minPasses < 1 ||
		    bench.maxFrames < 0)
			return fail("bench: --seconds 0..3600, --passes >= 1, --frames >= 0");
		bench.minTimeNs = uint64_t(seconds * 1e9);
		bench.detect = benchOnly != "pipeline";
		bench.pipeline = benchOnly != "detect";
		bench.twoThreads = benchOnly == "all";
		const int rc = fw::runBench(bench, stdout, &err);
		return rc ? fail(err), rc : 0;
	}
	if (col->parsed()) {
		if (!toInputs(coloursIn, &colours.inputs, &err))
			return fail(err);
		colours.preview = !noPreview;
		const int rc = fw::runColours(colours, stdout, &err);
		return rc ? fail(err), rc : 0;
	}
	if (run->parsed() || bg->parsed() || rec->parsed()) {
		live.configPath = liveConfig;
		const int rc = run->parsed()  ? fw::runLive(live, stderr, &err)
			       : bg->parsed() ? fw::runBackgroundCommand(live, stderr, &err)
					      : fw::runRecord(live, stderr, &err);
		return rc ? fail(err), rc : 0;
	}
	if (dec->parsed()) {
		fw::DecodeStats st;
		const int rc = fw::runDecode(decode, stdout, stderr, &st, &err);
		return rc ? fail(err), rc : 0;
	}
	if (cams->parsed()) {
		const int rc = fw::runCameras(hal::systemV4l2Io(), camerasDev, !v4l2Only, stdout, &err);
		return rc ? fail(err), rc : 0;
	}
	if (set->parsed()) {
		setup.dirs.v4l = setup.devDir + "/v4l";
		const int rc = fw::runSetup(setup, hal::systemV4l2Io(), stdin, stdout, &err);
		return rc ? fail(err), rc : 0;
	}
	if (bri && bri->parsed()) {
		const int rc = fw::runBridge(bridge, stderr, &err);
		return rc ? fail(err), rc : 0;
	}
	return fail("no command (try --help)");
}
