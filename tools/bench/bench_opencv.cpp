// mocapi-bench-opencv TAKE: mocapi's per-camera detection against OpenCV doing the same
// steps, side by side in one process, single thread, alternating frame by frame on the
// same in-memory YUYV frames of the take's left camera. Prints the median time of each
// and their ratios, and checks that both find the same blobs. README.md beside this file
// says what each side does and why the two masks can differ at all.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "app/dsp_config.hpp"
#include "app/pipeline.hpp"
#include "dsp/classify.hpp"
#include "dsp/detect.hpp"
#include "take/convert.hpp"

using namespace mocapi;

namespace {

struct CvBox {
	int hLo, hHi, sLo, sHi, vLo, vHi;  // OpenCV 8-bit HSV_FULL scale, inclusive; hLo > hHi wraps
};

// mocapi's box (hue 0..1535, 256 steps per 60 degrees) on OpenCV's HSV_FULL scale (hue
// 0..255, 256 steps per 360 degrees): one OpenCV step is 6 mocapi steps.
CvBox toCv(const dsp::HsvBoxQ &b)
{
	return CvBox{int(std::lround(b.hueLo / 6.0)) & 255, std::min(255, int(std::lround(b.hueHi / 6.0))),
		     b.satLo, b.satHi, b.valLo, b.valHi};
}

struct BlobXY {
	double x = 0, y = 0;
	int area = 0;
};

// OpenCV's side: the paper's steps, each by the OpenCV call made for it.
class CvDetector {
public:
	void init(const dsp::BackgroundModel &bg, const dsp::ClassTableQ &t, const dsp::DetectConfig &dc)
	{
		w_ = bg.width();
		h_ = bg.height();
		bgYuyv_.create(h_, w_, CV_8UC2);
		tol_.create(h_, w_, CV_16U);
		marker_.create(h_, w_, CV_8U);
		hasMarker_ = false;
		for (int r = 0; r < h_; ++r) {
			uint8_t *o = bgYuyv_.ptr<uint8_t>(r);
			uint16_t *tl = tol_.ptr<uint16_t>(r);
			uint8_t *mk = marker_.ptr<uint8_t>(r);
			for (int x = 0; x < w_; ++x) {
				const dsp::BackgroundPixel p = bg.at(x, r);
				o[2 * x] = p.y;
				o[2 * x + 1] = (x & 1) ? p.v : p.u;
				tl[x] = p.tol & dsp::kBackgroundTolMask;
				mk[x] = (p.tol & dsp::kBackgroundMarkerBit) != 0 ? 255 : 0;
				hasMarker_ = hasMarker_ || mk[x] != 0;
			}
		}
		// distance = floor(lw * dY / 256) + dU + dV per pixel of a YUYV pair (dY0 dU dY1 dV):
		// the affine transform rounds, and round(a * dY - 127.5 / 256) = floor(a * dY).
		const float a = float(dc.background.lumaWeightQ8) / 256.0f, b = -127.5f / 256.0f;
		distM_ = (cv::Mat_<float>(2, 5) << a, 1, 0, 1, b, 0, 1, a, 1, b);
		// Where the scene has a marker's colour, luma alone also counts, weighed by
		// markerLumaWeightQ8, unless a pixel 2 px away is darker by more than markerEdgeLuma
		// (background.hpp): floor(am * dY) per pixel, and the minimum luma of the four pixels
		// kMarkerEdgeStep away (erosion; outside the image counts as the maximum).
		const float am = float(dc.background.markerLumaWeightQ8) / 256.0f;
		distMarkerM_ = (cv::Mat_<float>(2, 5) << am, 0, 0, 0, b, 0, 0, am, 0, b);
		const int e = dsp::kMarkerEdgeStep;
		edgeKernel_ = cv::Mat::zeros(2 * e + 1, 2 * e + 1, CV_8U);
		edgeKernel_.at<uint8_t>(0, e) = edgeKernel_.at<uint8_t>(2 * e, e) = 1;
		edgeKernel_.at<uint8_t>(e, 0) = edgeKernel_.at<uint8_t>(e, 2 * e) = 1;
		edgeLuma_ = dc.background.markerEdgeLuma;
		count_ = t.count;
		for (int c = 0; c < count_; ++c)
			box_[c] = toCv(t.box[c]);
		open_ = dc.openIterations;
		close_ = dc.closeIterations;
		minArea_ = int(dc.minBlobArea);
	}

	// One frame: per class the two largest blobs (area >= minArea), largest first.
	// Stage times of the last detect(), ns: colour, background, classes, morphology, labelling.
	static constexpr int kStages = 5;
	int64_t stageNs[kStages] = {};

	void detect(const uint8_t *yuyv, int stride, int ccl, std::vector<BlobXY> out[dsp::kMaxClasses])
	{
		using Clock = std::chrono::steady_clock;
		for (int64_t &t : stageNs)
			t = 0;
		auto t = Clock::now();
		auto lap = [&](int stage) {
			const auto now = Clock::now();
			stageNs[stage] += int64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(now - t).count());
			t = now;
		};
		const cv::Mat frame(h_, w_, CV_8UC2, const_cast<uint8_t *>(yuyv), size_t(stride));
		cv::cvtColor(frame, bgr_, cv::COLOR_YUV2BGR_YUYV);
		cv::cvtColor(bgr_, hsv_, cv::COLOR_BGR2HSV_FULL);
		lap(0);
		cv::absdiff(frame, bgYuyv_, diff_);
		diff_.convertTo(diff16_, CV_16U);
		cv::transform(diff16_.reshape(4, h_), dist_, distM_);
		cv::compare(dist_.reshape(1, h_), tol_, fg_, cv::CMP_GT);
		if (hasMarker_) {
			cv::transform(diff16_.reshape(4, h_), distMarker_, distMarkerM_);
			cv::compare(distMarker_.reshape(1, h_), tol_, lumaFg_, cv::CMP_GT);
			cv::bitwise_and(lumaFg_, marker_, lumaFg_);
			cv::extractChannel(frame, luma_, 0);
			cv::erode(luma_, lumaMin_, edgeKernel_);
			cv::subtract(luma_, lumaMin_, lumaStep_);  // saturates at 0
			cv::compare(lumaStep_, cv::Scalar(edgeLuma_), edge_, cv::CMP_GT);
			cv::bitwise_not(edge_, edge_);
			cv::bitwise_and(lumaFg_, edge_, lumaFg_);
			cv::bitwise_or(fg_, lumaFg_, fg_);
		}
		lap(1);
		const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
		for (int c = 0; c < count_; ++c) {
			const CvBox &b = box_[c];
			if (b.hLo <= b.hHi) {
				cv::inRange(hsv_, cv::Scalar(b.hLo, b.sLo, b.vLo), cv::Scalar(b.hHi, b.sHi, b.vHi), mask_);
			} else {
				cv::inRange(hsv_, cv::Scalar(b.hLo, b.sLo, b.vLo), cv::Scalar(255, b.sHi, b.vHi), mask_);
				cv::inRange(hsv_, cv::Scalar(0, b.sLo, b.vLo), cv::Scalar(b.hHi, b.sHi, b.vHi), mask2_);
				cv::bitwise_or(mask_, mask2_, mask_);
			}
			cv::bitwise_and(mask_, fg_, mask_);
			lap(2);
			if (open_ > 0)
				cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, k, cv::Point(-1, -1), open_);
			if (close_ > 0)
				cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, k, cv::Point(-1, -1), close_);
			lap(3);
			const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, cents_, 8, CV_32S, ccl);
			// The two largest (ties: lower top, then lower left), as the mocapi labeller keeps.
			int best[2] = {-1, -1};
			auto before = [&](int i, int j) {
				const int *a = stats_.ptr<int>(i), *bb = stats_.ptr<int>(j);
				if (a[cv::CC_STAT_AREA] != bb[cv::CC_STAT_AREA])
					return a[cv::CC_STAT_AREA] > bb[cv::CC_STAT_AREA];
				if (a[cv::CC_STAT_TOP] != bb[cv::CC_STAT_TOP])
					return a[cv::CC_STAT_TOP] < bb[cv::CC_STAT_TOP];
				return a[cv::CC_STAT_LEFT] < bb[cv::CC_STAT_LEFT];
			};
			for (int i = 1; i < n; ++i) {
				if (stats_.at<int>(i, cv::CC_STAT_AREA) < minArea_)
					continue;
				if (best[0] < 0 || before(i, best[0])) {
					best[1] = best[0];
					best[0] = i;
				} else if (best[1] < 0 || before(i, best[1])) {
					best[1] = i;
				}
			}
			out[c].clear();
			for (int i : best)
				if (i >= 0)
					out[c].push_back(BlobXY{cents_.at<double>(i, 0), cents_.at<double>(i, 1),
								stats_.at<int>(i, cv::CC_STAT_AREA)});
			lap(4);
		}
	}

private:
	int w_ = 0, h_ = 0, count_ = 0, open_ = 0, close_ = 0, minArea_ = 0;
	CvBox box_[dsp::kMaxClasses]{};
	cv::Mat bgYuyv_, tol_, distM_, marker_, distMarkerM_, distMarker_, edgeKernel_;
	cv::Mat lumaFg_, luma_, lumaMin_, lumaStep_, edge_;
	bool hasMarker_ = false;  // any pixel of the scene in a marker's colour
	int edgeLuma_ = 0;
	cv::Mat bgr_, hsv_, diff_, diff16_, dist_, fg_, mask_, mask2_, labels_, stats_, cents_;
};

double medianMs(std::vector<int64_t> v)
{
	std::sort(v.begin(), v.end());
	return v.empty() ? 0.0 : double(v[v.size() / 2]) / 1e6;
}

double minMs(const std::vector<int64_t> &v)
{
	return v.empty() ? 0.0 : double(*std::min_element(v.begin(), v.end())) / 1e6;
}

} // namespace

int main(int argc, char **argv)
{
	CLI::App app{"mocapi detection and OpenCV's equivalent, side by side on one take's left-camera frames"};
	std::string dir;
	int maxFrames = 60, passes = 3;
	bool allFg = false;
	app.add_option("take", dir, "take directory (calibrated: mocapi calibrate TAKE)")->required();
	app.add_option("--frames", maxFrames, "frames loaded into memory")->check(CLI::PositiveNumber);
	app.add_option("--passes", passes, "passes over the frames (each frame timed every pass)")
	    ->check(CLI::PositiveNumber);
	app.add_flag("--all-foreground", allFg,
		     "learn a background that differs from every pixel (Y and chroma xor 0x80), so "
		     "no pixel is dropped as background");
	CLI11_PARSE(app, argc, argv);

	cv::setNumThreads(1);
	const dsp::PixelFormat layout = dsp::PixelFormat::kYuyv;
	fw::TakeInputs in;
	in.dir = dir;
	fw::TakeSession s;
	std::string err;
	if (!fw::openTakeSession(in, nullptr, &s, &err, &layout)) {
		std::fprintf(stderr, "mocapi-bench-opencv: %s\n", err.c_str());
		return 1;
	}
	const int w = s.reader.width(), h = s.reader.height();
	if (w % 2 != 0) {
		std::fprintf(stderr, "mocapi-bench-opencv: odd width %d (YUYV pairs)\n", w);
		return 1;
	}
	std::vector<std::vector<uint8_t>> frames;
	while (int(frames.size()) < maxFrames) {
		dsp::ImageView l, r;
		uint64_t tUs = 0;
		const auto res = s.reader.next(&l, &r, &tUs, &err);
		if (res == fw::StereoReader::Result::kError) {
			std::fprintf(stderr, "mocapi-bench-opencv: %s\n", err.c_str());
			return 1;
		}
		if (res == fw::StereoReader::Result::kEnd)
			break;
		frames.emplace_back();
		dsp::ImageView dummy;
		fw::convertFrame(l, layout, &frames.back(), &dummy);
	}
	if (frames.empty()) {
		std::fprintf(stderr, "mocapi-bench-opencv: %s: no frames\n", dir.c_str());
		return 1;
	}

	// mocapi's detector: the pipeline's left one, or (all foreground) a twin whose
	// background is the pipeline's with every Y, U and V code xor 0x80, so the distance to
	// it is at least 128 + 128 > any tolerance.
	dsp::ClassTableQ table;
	dsp::DetectConfig dc;
	if (!fw::makeDetectConfig(s.config, w, h, layout, &table, &dc, &err)) {
		std::fprintf(stderr, "mocapi-bench-opencv: %s\n", err.c_str());
		return 1;
	}
	const dsp::BackgroundModel &learned = s.pipeline->detector(0).background();
	dsp::Detector twin;
	std::vector<uint8_t> twinMem(dsp::detectorBytes(dc));
	if (allFg) {
		if (!twin.init(dc, twinMem.data(), twinMem.size()).ok()) {
			std::fprintf(stderr, "mocapi-bench-opencv: detector init failed\n");
			return 1;
		}
		std::vector<uint8_t> f(size_t(w) * size_t(h) * 2);
		for (int r = 0; r < h; ++r)
			for (int x = 0; x < w; ++x) {
				const dsp::BackgroundPixel p = learned.at(x, r);
				f[(size_t(r) * size_t(w) + size_t(x)) * 2] = uint8_t(p.y ^ 0x80);
				f[(size_t(r) * size_t(w) + size_t(x)) * 2 + 1] = uint8_t(((x & 1) ? p.v : p.u) ^ 0x80);
			}
		if (!twin.background().accumulate(fw::tightView(layout, f.data(), w, h)).ok() ||
		    !twin.background().finish().ok()) {
			std::fprintf(stderr, "mocapi-bench-opencv: background failed\n");
			return 1;
		}
	}
	auto mocapiDetect = [&](const dsp::ImageView &v, dsp::DetectResult *out) {
		if (allFg)
			return twin.detect(v, out);
		const dsp::Status st = s.pipeline->detect(0, v);
		*out = s.pipeline->detection(0);
		return st;
	};
	CvDetector cvd;
	cvd.init(allFg ? twin.background() : learned, table, dc);

	const int algos[3] = {cv::CCL_BBDT, cv::CCL_SPAGHETTI, cv::CCL_DEFAULT};
	const char *algoNames[3] = {"opencv (BBDT labelling)", "opencv (Spaghetti labelling)",
				    "opencv (default labelling)"};
	std::vector<int64_t> tCv[3], tMo, tStage[CvDetector::kStages];
	std::vector<BlobXY> cvBlobs[dsp::kMaxClasses];
	dsp::DetectResult res;
	int agree = 0, compared = 0, blobsSeen = 0;
	double worst = 0;
	using Clock = std::chrono::steady_clock;
	auto ns = [](Clock::time_point a, Clock::time_point b) {
		return int64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count());
	};
	for (int pass = 0; pass < passes; ++pass) {
		for (const auto &f : frames) {
			const dsp::ImageView v = fw::tightView(layout, f.data(), w, h);
			for (int a = 0; a < 3; ++a) {
				const auto t0 = Clock::now();
				cvd.detect(f.data(), 2 * w, algos[a], cvBlobs);
				tCv[a].push_back(ns(t0, Clock::now()));
				if (a == 0)
					for (int st = 0; st < CvDetector::kStages; ++st)
						tStage[st].push_back(cvd.stageNs[st]);
			}
			const auto t0 = Clock::now();
			const dsp::Status st = mocapiDetect(v, &res);
			tMo.push_back(ns(t0, Clock::now()));
			if (!st.ok()) {
				std::fprintf(stderr, "mocapi-bench-opencv: detector rejected the frame\n");
				return 1;
			}
			if (pass != 0)
				continue;
			// Same blobs: per class the same number kept, centroids within 0.5 px.
			for (int c = 0; c < dc.table->count; ++c) {
				++compared;
				const dsp::ClassBlobs &mb = res.cls[c];
				bool ok = int(cvBlobs[c].size()) == mb.count;
				for (int k = 0; ok && k < mb.count; ++k) {
					const double dx = std::fabs(mb.blob[k].cxQ16 / 65536.0 - cvBlobs[c][size_t(k)].x);
					const double dy = std::fabs(mb.blob[k].cyQ16 / 65536.0 - cvBlobs[c][size_t(k)].y);
					worst = std::max(worst, std::max(dx, dy));
					ok = dx <= 0.5 && dy <= 0.5;
				}
				blobsSeen += mb.count;
				agree += ok;
			}
		}
	}
	const double mo = medianMs(tMo);
	double cvMs[3];
	for (int a = 0; a < 3; ++a)
		cvMs[a] = medianMs(tCv[a]);
	const double best = std::min(cvMs[0], cvMs[1]);
	std::printf("take: %s, %dx%d YUYV, %zu frames x %d passes, %s, single thread, alternating per frame\n",
		    dir.c_str(), w, h, frames.size(), passes,
		    allFg ? "all foreground (background differs from every pixel)" : "learned background");
	std::printf("steps: colour -> HSV, background distance > tolerance, %d HSV boxes, open x%d close x%d "
		    "(3x3), 8-connected labelling, two largest per class\n",
		    dc.table->count, dc.openIterations, dc.closeIterations);
	for (int a = 0; a < 3; ++a)
		std::printf("%-30s median %8.3f ms  fastest %8.3f ms\n", algoNames[a], cvMs[a], minMs(tCv[a]));
	std::printf("  BBDT run by stage (medians, ms): colour %.3f, background %.3f, classes %.3f, "
		    "morphology %.3f, labelling %.3f\n",
		    medianMs(tStage[0]), medianMs(tStage[1]), medianMs(tStage[2]), medianMs(tStage[3]),
		    medianMs(tStage[4]));
	const std::string moName = std::string("mocapi detect (") + fw::simdLevelName(dc.simd) + ")";
	std::printf("%-30s median %8.3f ms  fastest %8.3f ms\n", moName.c_str(), mo, minMs(tMo));
	std::printf("blobs: %d of %d class-frames agree (same count kept, centroids within 0.5 px), "
		    "%d mocapi blobs, worst centroid difference %.3f px\n",
		    agree, compared, blobsSeen, worst);
	const double bestMin = std::min(minMs(tCv[0]), minMs(tCv[1]));
	std::printf("ratio of medians: %.1fx OpenCV best (%s), %.1fx OpenCV default; of fastest frames: "
		    "%.1fx best, %.1fx default\n",
		    best / mo, cvMs[0] <= cvMs[1] ? "BBDT" : "Spaghetti", cvMs[2] / mo, bestMin / minMs(tMo),
		    minMs(tCv[2]) / minMs(tMo));
	return 0;
}
