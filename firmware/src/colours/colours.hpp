#pragma once
// Marker colours from a take (`mocapi colours`, colours/README.md): the pixels of the actor
// that differ clearly from the empty scene, grouped into round blobs near each colour the
// user named in mocapi.conf, give each marker class a tight HSV box; the empty scene's own
// pixels inside a box are counted and, where that costs few marker pixels, cut out.
//
// Every HSV value here is the dsp's own integer conversion (dsp/hsv.hpp hsvFromYuv) and
// every box is tested through dsp::makeClassTable, so a box means exactly what it means to
// detection. Host-side (allocates); not on the per-frame path.
#include <cstdint>
#include <string>
#include <vector>

#include "dsp/background.hpp"
#include "dsp/classify.hpp"
#include "dsp/image.hpp"

namespace mocapi::fw::colours {

inline constexpr int kClasses = 3;  // dsp::MarkerColour order: shoulder, elbow, hand

// The tuning of the search; defaults are what colours/README.md describes.
struct Params {
	// A pixel is a marker candidate when its distance to the empty scene exceeds
	// fgFactor * its tolerance and at least fgMin (dsp/background.hpp units): clearly
	// foreground, so a backdrop region of a marker's colour does not enter the samples.
	int fgFactor = 2;
	int fgMin = 40;
	// The candidates: the user's box with the hue widened by seedHueDeg and the saturation
	// and value floors lowered to at most these (a second run, starting from a tight box,
	// samples nearly what the first did); lower floors let the sleeves' noisy greys in.
	int seedHueDeg = 10;
	int seedSatFloorPct = 35;
	int seedValFloorPct = 35;
	// A blob counts as a ball when it has at least minInterior interior pixels (all four
	// neighbours in the blob), fills at least minFill of its bounding box, its sides are
	// within minAspect of each other and it covers at most maxAreaShare of the image.
	int minInterior = 6;
	double minFill = 0.45;
	double minAspect = 0.4;
	double maxAreaShare = 0.02;
	// Blobs whose median hue / saturation differ from their class's by more than these
	// are something else of a similar colour (skin, clothing) and are dropped.
	int clusterHueDeg = 15;
	int clusterSatPct = 20;
	// The box: these percentiles of the class's interior pixels, widened by the margins.
	double lowPct = 0.5, highPct = 99.5;
	int marginHueDeg = 8;
	int marginSatPct = 8;
	int marginValLoPct = 10;
	int marginValHiPct = 8;
	// Fewer sample pixels than this: the class keeps the user's box.
	int minSamples = 200;
	// Backdrop: warn when a box catches at least warnShare of a camera's empty scene; the
	// box is tightened while that costs at most lossBudget of the class's sample pixels.
	double warnShare = 0.001;
	double lossBudget = 0.05;
};

// The empty-scene pixels a box catches in one camera.
struct BackdropCatch {
	double share = 0;       // of the camera's pixels
	int64_t pixels = 0;
	int64_t regionPixels = 0;  // the largest 8-connected region of them
	int regionX = 0, regionY = 0;  // its centre (pixel coordinates)
};

struct ClassResult {
	bool found = false;            // enough samples: box is measured, else the user's
	dsp::ColourBoxDeg userBox{};   // the starting guess from mocapi.conf
	dsp::ColourBoxDeg box{};       // what to write
	dsp::ColourBoxDeg untightened{};  // percentiles + margins, before the backdrop cut
	int64_t samples[2] = {};       // interior pixels per camera
	int64_t blobs[2] = {};         // accepted blobs per camera
	int64_t rejectedBlobs = 0;     // round blobs dropped as another colour
	double keptShare = 1;          // share of the samples inside the final box
	BackdropCatch before[2], after[2];  // the untightened box and the final box
	BackdropCatch userCatch[2];    // the user's box
	int medianHueDeg = 0, medianSatPct = 0, medianValPct = 0;
};

// The search over both cameras (view 0 left, 1 right): their learned empty scenes, the
// sampled marker blobs, and per camera the frame kept for the preview.
class ColourFinder {
public:
	// Sizes everything; boxes are the user's (mocapi.conf), bg the background settings.
	[[nodiscard]] bool init(int width, int height, const dsp::ColourBoxDeg userBoxes[kClasses],
				dsp::YuvRange range, const dsp::BackgroundConfig &bg,
				const Params &params, std::string *err);
	// Empty-scene frames per view, then finishBackground().
	[[nodiscard]] bool addBackground(int view, const dsp::ImageView &frame, std::string *err);
	[[nodiscard]] bool finishBackground(std::string *err);
	// One frame of the actor moving, per view.
	void addFrame(int view, const dsp::ImageView &frame);
	// Computes every class's box from the samples so far.
	void solve(ClassResult out[kClasses]) const;

	// The preview of view v with these boxes: the kept frame (the sampled one with the
	// most marker pixels) and the empty scene side by side, dimmed to grey, each box's
	// catch tinted in its class colour. RGB rows, (2 * width + gap) x height.
	void preview(int view, const dsp::ColourBoxDeg boxes[kClasses], std::vector<uint8_t> *rgb,
		     int *outWidth, int *outHeight) const;

	[[nodiscard]] int64_t framesSampled(int view) const { return frames_[view]; }
	[[nodiscard]] int width() const { return width_; }
	[[nodiscard]] int height() const { return height_; }

private:
	void sampleClass(int view, int cls, const std::vector<uint8_t> &mask,
			 const std::vector<uint32_t> &hsv);
	[[nodiscard]] BackdropCatch backdropCatch(int view, const dsp::ColourBoxDeg &box) const;

	int width_ = 0, height_ = 0;
	dsp::YuvRange range_ = dsp::YuvRange::kLimited;
	Params params_{};
	dsp::ColourBoxDeg user_[kClasses]{};
	dsp::ColourBoxDeg seed_[kClasses]{};
	dsp::ClassTableQ seedTable_{};
	std::vector<uint8_t> bgMem_[2];
	dsp::BackgroundModel bg_[2];
	std::vector<uint32_t> bgHsv_[2];  // learned empty scene, packed h << 16 | s << 8 | v
	int64_t frames_[2] = {};
	// Per class: accepted blobs' interior pixels (packed HSV) and per blob its medians.
	struct Sample {
		std::vector<uint32_t> hsv;
		uint8_t view = 0;
		int medianHue = 0, medianSat = 0, medianVal = 0;  // internal units
	};
	std::vector<Sample> blobs_[kClasses];
	// Preview frame per view: packed HSV and RGB of the frame with the most samples.
	std::vector<uint32_t> keptHsv_[2];
	std::vector<uint8_t> keptRgb_[2];
	std::vector<uint8_t> bgRgb_[2];
	int64_t keptScore_[2] = {-1, -1};
	// Scratch of addFrame.
	std::vector<uint32_t> frameHsv_;
	std::vector<uint8_t> frameFg_;
	std::vector<uint8_t> mask_;
	std::vector<int32_t> label_;
	std::vector<int32_t> stack_;
	int64_t frameScore_ = 0;
};

// A box as mocapi.conf writes it ("hue = A..B" and so on).
[[nodiscard]] std::string boxText(const dsp::ColourBoxDeg &b);
// A colour's everyday name from a box's hue centre ("light blue", "pink", "yellow", ...).
[[nodiscard]] const char *hueName(const dsp::ColourBoxDeg &b);
// Hue width (degrees, wrap-aware) x saturation width x value width, in degree-percent^2:
// how much of the HSV cylinder a box takes.
[[nodiscard]] double boxVolume(const dsp::ColourBoxDeg &b);

} // namespace mocapi::fw::colours
