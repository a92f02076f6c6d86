#include "app/colours.hpp"

#include <cmath>
#include <filesystem>
#include <memory>

#include "app/dsp_config.hpp"
#include "colours/conf_edit.hpp"
#include "io/input_file.hpp"
#include "io/output_guard.hpp"
#include "take/config.hpp"
#ifdef MOCAPI_HAVE_PNG
#include "colours/png.hpp"
#endif

namespace mocapi::fw {

namespace {

namespace fs = std::filesystem;

const char *const kMarker[colours::kClasses] = {"shoulder", "elbow", "hand"};
const char *const kView[2] = {"left", "right"};

std::string pct(double share)
{
	char b[32];
	std::snprintf(b, sizeof b, "%.2f %%", share * 100);
	return b;
}

std::string describeCatch(const colours::BackdropCatch &c)
{
	char b[160];
	std::snprintf(b, sizeof b, "%s (%lld px; largest region %lld px around (%d, %d))",
		      pct(c.share).c_str(), static_cast<long long>(c.pixels),
		      static_cast<long long>(c.regionPixels), c.regionX, c.regionY);
	return b;
}

} // namespace

int runColours(const ColoursOptions &opt, std::FILE *out, std::string *err)
{
	const TakeInputs &in = opt.inputs;
	if (opt.frames < 1) {
		*err = "colours: --frames must be at least 1";
		return 2;
	}
	if (!in.dir.empty() && !checkTakeDir(in.dir, err))
		return 1;
	const std::string confPath = in.configPath();
	std::string confText;
	if (!readTextFile(confPath, &confText, err))
		return 1;
	TakeConfig config;
	if (!parseTakeConfig(confText, confPath, &config, err))
		return 1;

	StereoReader reader;
	if (!reader.open(in, err))
		return 1;
	const std::string bgPaths[2] = {in.leftBgPath(), in.rightBgPath()};
	std::unique_ptr<FrameReader> bg[2];
	for (int v = 0; v < 2; ++v) {
		bg[v] = openFrameReader(bgPaths[v], in.rawWidth, in.rawHeight, in.fpsNum, in.fpsDen, err);
		if (!bg[v])
			return 1;
		if (bg[v]->width() != reader.width() || bg[v]->height() != reader.height()) {
			*err = "size mismatch: " + bgPaths[v] + " is " + std::to_string(bg[v]->width()) +
			       "x" + std::to_string(bg[v]->height()) + ", the take's frames are " +
			       std::to_string(reader.width()) + "x" + std::to_string(reader.height());
			return 1;
		}
	}

	// The user's boxes and background settings, converted as detection converts them.
	dsp::ClassTableQ table;
	dsp::DetectConfig dc;
	if (!makeDetectConfig(config, reader.width(), reader.height(), reader.format(), &table, &dc,
			      err)) {
		*err = confPath + ": " + *err;
		return 1;
	}
	dsp::ColourBoxDeg user[colours::kClasses];
	for (int c = 0; c < colours::kClasses; ++c) {
		const HsvRange &h = config.marker[c].hsv;
		user[c] = {int(std::lround(h.hueFrom)), int(std::lround(h.hueTo)),
			   int(std::lround(h.satFrom)), int(std::lround(h.satTo)),
			   int(std::lround(h.valFrom)), int(std::lround(h.valTo))};
	}
	auto finder = std::make_unique<colours::ColourFinder>();
	if (!finder->init(reader.width(), reader.height(), user, table.range, dc.background,
			  opt.params, err))
		return 1;
	const int limit = config.bgFrames > 0 ? config.bgFrames : dsp::kMaxBackgroundFrames;
	for (int v = 0; v < 2; ++v) {
		int n = 0;
		for (; n < limit; ++n) {
			dsp::ImageView view;
			const FrameReader::Result r = bg[v]->next(&view, err);
			if (r == FrameReader::Result::kError)
				return 1;
			if (r == FrameReader::Result::kEnd)
				break;
			if (!finder->addBackground(v, view, err)) {
				*err = bgPaths[v] + ": " + *err;
				return 1;
			}
		}
		if (n == 0) {
			*err = bgPaths[v] + ": no frames of the empty scene";
			return 1;
		}
	}
	if (!finder->finishBackground(err))
		return 1;
	int64_t frames = 0;
	for (; frames < opt.frames; ++frames) {
		dsp::ImageView l, r;
		uint64_t tUs = 0;
		const StereoReader::Result res = reader.next(&l, &r, &tUs, err);
		if (res == StereoReader::Result::kError)
			return 1;
		if (res == StereoReader::Result::kEnd)
			break;
		finder->addFrame(0, l);
		finder->addFrame(1, r);
	}
	if (frames == 0) {
		*err = in.leftPath() + ": no frames of the actor";
		return 1;
	}

	colours::ClassResult res[colours::kClasses];
	finder->solve(res);
	int found = 0;
	std::fprintf(out, "colours: %lld frame pairs sampled, %dx%d\n", static_cast<long long>(frames),
		     reader.width(), reader.height());
	dsp::ColourBoxDeg boxes[colours::kClasses];
	for (int c = 0; c < colours::kClasses; ++c) {
		const colours::ClassResult &r = res[c];
		boxes[c] = r.box;
		const std::string name =
		    std::string(kMarker[c]) + " (" + colours::hueName(r.userBox) + ")";
		if (!r.found) {
			printWarning("colours: " + name + ": too few marker pixels found in the first " +
				     std::to_string(frames) + " frames (" +
				     std::to_string(r.samples[0] + r.samples[1]) +
				     "); its box is left as it was: " + colours::boxText(r.userBox));
			continue;
		}
		++found;
		std::fprintf(out,
			     "%s: %lld + %lld pixels from %lld + %lld blobs (left + right; %lld round "
			     "blobs of another colour dropped), median hue %d deg, saturation %d %%, "
			     "value %d %%\n",
			     name.c_str(), static_cast<long long>(r.samples[0]),
			     static_cast<long long>(r.samples[1]), static_cast<long long>(r.blobs[0]),
			     static_cast<long long>(r.blobs[1]), static_cast<long long>(r.rejectedBlobs),
			     r.medianHueDeg, r.medianSatPct, r.medianValPct);
		std::fprintf(out, "  was   %s  (volume %.0f)\n", colours::boxText(r.userBox).c_str(),
			     colours::boxVolume(r.userBox));
		std::fprintf(out, "  box   %s  (volume %.0f, %.1f %% of its pixels inside)\n",
			     colours::boxText(r.box).c_str(), colours::boxVolume(r.box),
			     r.keptShare * 100);
		for (int v = 0; v < 2; ++v) {
			std::fprintf(out, "  %-5s camera's empty scene caught: was %s, now %s\n", kView[v],
				     pct(r.userCatch[v].share).c_str(), pct(r.after[v].share).c_str());
			if (r.before[v].share < opt.params.warnShare)
				continue;
			const bool tightened = r.after[v].pixels < r.before[v].pixels;
			printWarning("colours: " + name + ": the box catches " +
				     describeCatch(r.before[v]) + " of the " + kView[v] +
				     " camera's empty scene: a backdrop region of the marker's colour" +
				     (tightened ? "; tightened to " + colours::boxText(r.box) +
						      ", which catches " + describeCatch(r.after[v])
						: std::string("; it cannot be cut out without losing the marker")) +
				     (r.after[v].share >= opt.params.warnShare
					  ? ". Markers in front of it rely on the background model: "
					    "cover or move it if you can"
					  : ""));
		}
	}
	if (found == 0) {
		*err = "colours: no marker colours found in the first " + std::to_string(frames) +
		       " frames of " + in.leftPath() + " and " + in.rightPath() +
		       " (is the actor in view, and are the boxes in " + confPath +
		       " near the markers' colours?); nothing written";
		return 1;
	}

	std::string edited;
	if (!colours::setMarkerBoxes(confText, confPath, boxes, &edited, err))
		return 1;

	RunOutputs outputs;
	const bool inPlace = opt.outPath.empty();
	for (const std::string &f : in.files())
		if (!(inPlace && f == confPath))
			outputs.protect(f);
	if (!opt.dryRun) {
		const std::string target = inPlace ? confPath : opt.outPath;
		std::string tmp;
		if (!outputs.add(target, &tmp, err, inPlace ? "" : "-o"))
			return 1;
		if (!writeText(tmp, edited, err))
			return 1;
		// The edited file keeps the original's permissions.
		std::error_code ec;
		const fs::perms p = fs::status(confPath, ec).permissions();
		if (!ec)
			fs::permissions(tmp, p, ec);
	}
	std::string previewDir = opt.previewDir;
	if (previewDir.empty()) {
		previewDir = in.dir.empty() ? "." : in.dir;
		if (!inPlace && !opt.dryRun) {
			const fs::path parent = fs::path(opt.outPath).parent_path();
			previewDir = parent.empty() ? "." : parent.string();
		}
	}
	std::string previews;
	if (opt.preview) {
#ifdef MOCAPI_HAVE_PNG
		for (int v = 0; v < 2; ++v) {
			const std::string path = previewDir + "/colours-" + kView[v] + ".png";
			std::string tmp;
			if (!outputs.add(path, &tmp, err))
				return 1;
			std::vector<uint8_t> rgb;
			int w = 0, h = 0;
			finder->preview(v, boxes, &rgb, &w, &h);
			if (!colours::writeRgbPng(tmp, rgb, w, h, err))
				return 1;
			previews += (previews.empty() ? "" : ", ") + path;
		}
#else
		printWarning("colours: built without libpng: no preview pictures");
#endif
	}
	if (!outputs.commit(err))
		return 1;
	if (opt.dryRun)
		std::fprintf(out, "dry run: %s not changed\n", confPath.c_str());
	else
		std::fprintf(out, "wrote %s\n", (inPlace ? confPath : opt.outPath).c_str());
	if (!previews.empty())
		std::fprintf(out, "previews (left: a sampled frame, right: the empty scene; each box's "
				  "catch tinted): %s\n",
			     previews.c_str());
	return 0;
}

} // namespace mocapi::fw
