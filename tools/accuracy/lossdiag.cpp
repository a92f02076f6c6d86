// mocapi-lossdiag: where the visible markers of a synthesized take are lost.
//
//   mocapi-lossdiag [--list] TAKE...
//
// Replays each take exactly as `mocapi replay` does (its calib.txt and mocapi.conf) and, for
// every marker-frame that is visible (>= 40 px in both views, score.hpp) but not reported
// ok = 1, names the first stage of the pipeline where it is lost, looking at the true
// marker through the renderer's cameras (truth_calib.txt):
//   box       in one view, fewer than a fifth of the marker's visible pixels are inside its
//             colour class box at all (highlights, white balance, a box that misses)
//   dropped   the box holds them, but after the background test and morphology fewer than a
//             fifth are left in the class plane (the ball passes for the scene behind it)
//   speck     what is left forms no component of labelling's minimum area
//   unkept    it is a component, but not one of the two blobs the labeller keeps
//   shape / gap / reproj / volume   both views' blobs are kept; their pairing is rejected
//             by that verdict (tracker_stereo.cpp)
//   merr      paired (verdict ok or partial) and measured from those blobs, but M_err > 40 mm
//   assign    paired, but the marker was given other blobs, a single view or no measurement
// and, over all takes, each stage's share split by the blobs' condition in the worse view:
// part of the ball (under 60 % of its visible pixels in the class plane: a crescent), the
// ball merged with more (its component at least 1.5 x its pixels in the disc), or whole.
// A component counts as the marker's when it holds the most class-plane pixels inside the
// true disc (radius from the true cameras); a kept blob is that component when its box and
// area are the same. --list prints one line per lost marker-frame, and one per marker-frame
// reported ok = 1 more than 50 mm off (GROSS). The last line is what the paper's plain method
// finds on the same class planes: the centroids of each view's two largest components,
// triangulated with the true cameras, within 10 and 20 mm of the truth.
// Host-side diagnostic (double precision); not a contract, the output may change.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/pipeline.hpp"
#include "app/replay.hpp"
#include "camera.hpp"
#include "dsp/background.hpp"
#include "dsp/classify.hpp"
#include "dsp/hsv.hpp"
#include "dsp/pose.hpp"
#include "score/score.hpp"
#include "take/config.hpp"

namespace {

using namespace mocapi;

enum Stage {
	kBox,
	kDropped,
	kSpeck,
	kUnkept,
	kShape,
	kGap,
	kReproj,
	kVolume,
	kMerr,
	kAssign,
	kStages
};
const char *const kStageName[kStages] = {"box", "dropped", "speck",  "unkept", "shape",
					 "gap", "reproj",  "volume", "merr",   "assign"};

struct ViewLook {
	int px = 0;		    // truth: visible pixels
	int inBox = 0;		    // pixels of the true disc inside the class box
	int mask = 0;		    // pixels of the true disc set in the class plane
	int comp = 0;		    // area of the component holding most of them (0: none)
	int kept = -1;		    // the kept blob that is that component, or -1
	Stage lost = kStages;	    // the first stage lost in this view, kStages: kept
	double u = 0, v = 0, r = 0; // the true ball's centre and radius in the image, px
	int bx0 = 0, by0 = 0, bx1 = -1, by1 = -1; // the component's box
};

struct Counts {
	long visible = 0, reported = 0;
	long stage[kStages] = {};
	long perColour[dsp::kNumColours][kStages] = {};
	long visColour[dsp::kNumColours] = {}, repColour[dsp::kNumColours] = {};
	double maskShareSum[kStages] = {}; // the losing view's mask / visible pixels
	long cond[kStages][3] = {};	   // by the blobs' condition (kCondName)
	long plainFound = 0,
	     plainFoundLost = 0; // the plain method within 20 mm: of all, of the lost
	long plainFound10 = 0, plainFoundLost10 = 0; // within 10 mm
};

// What the class plane makes of the ball, in the worse view: part of it (a crescent, under 60 %
// of its visible pixels), the ball merged with more (the component 1.5 x the disc's share or
// more), or whole.
const char *const kCondName[3] = {"whole", "part", "merged"};
int condition(const ViewLook &L)
{
	if (10 * L.mask < 6 * L.px)
		return 1;
	if (2 * L.comp > 3 * L.mask)
		return 2;
	return 0;
}

struct Component {
	int area = 0, x0 = 0, y0 = 0, x1 = 0, y1 = 0;
	double sumX = 0, sumY = 0;
};

// The 8-connected component of `plane` holding (x, y), labelled `id` in `label` (w x h, 0 where
// not yet labelled): its area, box and sums. Flood fill with an explicit stack (diagnostic,
// host).
Component fillComponent(const dsp::BitPlane &plane, int x, int y, int id, std::vector<int> &label,
			std::vector<std::pair<int, int>> &stack)
{
	const int w = plane.width, h = plane.height;
	Component c{0, x, y, x, y};
	label[size_t(y) * size_t(w) + size_t(x)] = id;
	stack.assign(1, {x, y});
	while (!stack.empty()) {
		const auto [px, py] = stack.back();
		stack.pop_back();
		++c.area;
		c.sumX += px;
		c.sumY += py;
		c.x0 = std::min(c.x0, px);
		c.x1 = std::max(c.x1, px);
		c.y0 = std::min(c.y0, py);
		c.y1 = std::max(c.y1, py);
		for (int dy = -1; dy <= 1; ++dy)
			for (int dx = -1; dx <= 1; ++dx) {
				const int nx = px + dx, ny = py + dy;
				if (nx < 0 || ny < 0 || nx >= w || ny >= h || !plane.get(nx, ny))
					continue;
				int &l = label[size_t(ny) * size_t(w) + size_t(nx)];
				if (l == 0) {
					l = id;
					stack.push_back({nx, ny});
				}
			}
	}
	return c;
}

// The two largest components of the whole plane (area, box, sums), the paper's plain rule,
// for the plain-method line.
void twoLargest(const dsp::BitPlane &plane, Component out[2])
{
	out[0] = out[1] = Component{};
	const int w = plane.width, h = plane.height;
	std::vector<int> label(size_t(w) * size_t(h), 0);
	std::vector<std::pair<int, int>> stack;
	for (int y = 0; y < h; ++y)
		for (int x = 0; x < w; ++x) {
			if (label[size_t(y) * size_t(w) + size_t(x)] != 0 || !plane.get(x, y))
				continue;
			const Component c = fillComponent(plane, x, y, 1, label, stack);
			if (c.area > out[0].area) {
				out[1] = out[0];
				out[0] = c;
			} else if (c.area > out[1].area) {
				out[1] = c;
			}
		}
}

// The component of `plane` holding the most set pixels of the disc (centre cu, cv, radius r).
Component largestInDisc(const dsp::BitPlane &plane, double cu, double cv, double r)
{
	const int w = plane.width, h = plane.height;
	std::vector<int> label(size_t(w) * size_t(h), 0); // component id + 1, 0 where not filled
	std::vector<Component> comps;
	std::vector<int> hits;
	int best = -1;
	const int x0 = std::max(0, int(std::floor(cu - r))),
		  x1 = std::min(w - 1, int(std::ceil(cu + r)));
	const int y0 = std::max(0, int(std::floor(cv - r))),
		  y1 = std::min(h - 1, int(std::ceil(cv + r)));
	std::vector<std::pair<int, int>> stack;
	for (int y = y0; y <= y1; ++y) {
		for (int x = x0; x <= x1; ++x) {
			if ((x - cu) * (x - cu) + (y - cv) * (y - cv) > r * r || !plane.get(x, y))
				continue;
			if (label[size_t(y) * size_t(w) + size_t(x)] == 0) {
				comps.push_back(fillComponent(plane, x, y, int(comps.size()) + 1,
							      label, stack));
				hits.push_back(0);
			}
			const int id = label[size_t(y) * size_t(w) + size_t(x)];
			if (++hits[size_t(id - 1)] > (best < 0 ? 0 : hits[size_t(best)]))
				best = id - 1;
		}
	}
	return best < 0 ? Component{} : comps[size_t(best)];
}

// Apparent radius (px) of a ball of radius R at X: its centre projected, and a point R off it
// across the line of sight.
bool projectBall(const fw::CalibCamera &cam, const double X[3], double R, double *u, double *v,
		 double *r)
{
	fw::Pixel p, q;
	double C[3];
	if (!fw::project(cam, X, &p) || !fw::cameraCentre(cam, C))
		return false;
	const double d[3] = {X[0] - C[0], X[1] - C[1], X[2] - C[2]};
	// Across the line of sight: d x (0, 1, 0), normalised.
	double e[3] = {-d[2], 0, d[0]};
	const double n = std::sqrt(e[0] * e[0] + e[2] * e[2]);
	if (n <= 0)
		return false;
	const double Y[3] = {X[0] + R * e[0] / n, X[1], X[2] + R * e[2] / n};
	if (!fw::project(cam, Y, &q))
		return false;
	*u = p.u;
	*v = p.v;
	*r = std::hypot(q.u - p.u, q.v - p.v);
	return true;
}

bool diagnose(const std::string &dir, bool list, Counts *out, std::string *err)
{
	fw::CsvTable truth;
	if (!truth.load(dir + "/truth.csv", err))
		return false;
	fw::Calibration tcal;
	if (!synth::readTruthCalib(dir + "/truth_calib.txt", &tcal, err))
		return false;
	fw::TakeConfig conf;
	if (!fw::loadTakeConfig(dir + "/mocapi.conf", &conf, err))
		return false;
	int col[dsp::kNumMarkers][5];
	for (int m = 0; m < dsp::kNumMarkers; ++m) {
		const std::string n = dsp::kMarkerNames[m];
		const char *suffix[5] = {"_x", "_y", "_z", "_lpx", "_rpx"};
		for (int k = 0; k < 5; ++k)
			if ((col[m][k] = truth.column(n + suffix[k])) < 0) {
				*err = dir + "/truth.csv: no column " + n + suffix[k];
				return false;
			}
	}
	Counts &cnt = *out;
	fw::ReplayOptions opt;
	opt.inputs.dir = dir;
	opt.csvPath = dir + "/lossdiag-poses.csv";
	opt.progress = false;
	opt.callbacks.push_back([&](const fw::FrameContext &ctx, std::string *) {
		const size_t f = ctx.index;
		if (f >= truth.rows())
			return true;
		const dsp::TrackerDebug &dbg = ctx.pipeline->tracker().debug();
		Component top[2][dsp::kNumColours][2];
		bool haveTop[2][dsp::kNumColours] = {};
		for (int m = 0; m < dsp::kNumMarkers; ++m) {
			const int c = dsp::colourOf(m);
			ViewLook look[2];
			look[0].px = int(truth.at(f, col[m][3]));
			look[1].px = int(truth.at(f, col[m][4]));
			if (look[0].px < 40 || look[1].px < 40)
				continue;
			++cnt.visible;
			++cnt.visColour[c];
			const dsp::MarkerEstimate &me = ctx.pose->markers[m];
			const double X[3] = {truth.at(f, col[m][0]), truth.at(f, col[m][1]),
					     truth.at(f, col[m][2])};
			for (int v = 0; v < 2; ++v) {
				ViewLook &L = look[v];
				double u = 0, w = 0, r = 0;
				if (!projectBall(tcal.cam[v], X, conf.marker[c].radiusMm, &u, &w,
						 &r)) {
					L.lost = kBox;
					continue;
				}
				L.u = u;
				L.v = w;
				L.r = r;
				const dsp::Detector &det = ctx.pipeline->detector(v);
				const dsp::ClassTableQ &table = *det.config().table;
				const dsp::BitPlane &plane = det.plane(c);
				const dsp::ImageView &img = ctx.view[v];
				for (int y = std::max(0, int(w - r));
				     y <= std::min(img.height - 1, int(w + r) + 1); ++y)
					for (int x = std::max(0, int(u - r));
					     x <= std::min(img.width - 1, int(u + r) + 1); ++x) {
						if ((x - u) * (x - u) + (y - w) * (y - w) > r * r)
							continue;
						const dsp::Yuv8 p = dsp::sampleYuv(img, x, y);
						if ((dsp::classBits(table,
								    dsp::hsvFromYuv(p.y, p.u, p.v,
										    table.range)) >>
						     c) &
						    1)
							++L.inBox;
						if (plane.get(x, y))
							++L.mask;
					}
				if (5 * L.inBox < L.px) {
					L.lost = kBox;
					continue;
				}
				if (5 * L.mask < L.px) {
					L.lost = kDropped;
					continue;
				}
				const Component comp = largestInDisc(plane, u, w, r);
				L.comp = comp.area;
				L.bx0 = comp.x0;
				L.by0 = comp.y0;
				L.bx1 = comp.x1;
				L.by1 = comp.y1;
				if (comp.area < int(det.config().minBlobArea)) {
					L.lost = kSpeck;
					continue;
				}
				const dsp::ClassBlobs &cb = ctx.detect[v]->cls[c];
				for (int b = 0; b < cb.count; ++b) {
					const dsp::Blob &bl = cb.blob[b];
					if (int(bl.area) == comp.area && bl.x0 == comp.x0 &&
					    bl.y0 == comp.y0 && bl.x1 == comp.x1 &&
					    bl.y1 == comp.y1)
						L.kept = b;
				}
				if (L.kept < 0)
					L.lost = kUnkept;
			}
			// The plain method on the same planes: the centroids of the two largest
			// components per view, triangulated (true cameras), within 20 mm.
			Component pc[2];
			bool plain = true;
			for (int v = 0; v < 2 && plain; ++v) {
				const ViewLook &L = look[v];
				plain = L.comp > 0;
				if (!plain)
					break;
				if (!haveTop[v][c]) {
					twoLargest(ctx.pipeline->detector(v).plane(c), top[v][c]);
					haveTop[v][c] = true;
				}
				plain = false;
				for (const Component &t : top[v][c])
					if (t.area == L.comp && t.x0 == L.bx0 && t.y0 == L.by0 &&
					    t.x1 == L.bx1 && t.y1 == L.by1) {
						pc[v] = t;
						plain = true;
					}
			}
			double P[3];
			if (plain &&
			    fw::triangulate(
				tcal, fw::Pixel{pc[0].sumX / pc[0].area, pc[0].sumY / pc[0].area},
				fw::Pixel{pc[1].sumX / pc[1].area, pc[1].sumY / pc[1].area}, P) &&
			    std::hypot(P[0] - X[0], P[1] - X[1], P[2] - X[2]) <= 20) {
				++cnt.plainFound;
				cnt.plainFoundLost += !dsp::seenThisFrame(me);
				if (std::hypot(P[0] - X[0], P[1] - X[1], P[2] - X[2]) <= 10) {
					++cnt.plainFound10;
					cnt.plainFoundLost10 += !dsp::seenThisFrame(me);
				}
			}
			if (dsp::seenThisFrame(me)) {
				++cnt.reported;
				++cnt.repColour[c];
				const double e = std::hypot(me.posMmQ16.x / 65536.0 - X[0],
							    me.posMmQ16.y / 65536.0 - X[1],
							    me.posMmQ16.z / 65536.0 - X[2]);
				if (list && e > 50)
					std::printf("%s f %zu %s GROSS err %.1f mm M_err %.1f "
						    "status %d%s blobs %d %d\n",
						    dir.c_str(), f, dsp::kMarkerNames[m], e,
						    me.errMmQ16 / 65536.0, int(me.status),
						    dbg.partial[m] ? " partial" : "",
						    dbg.blob[0][m], dbg.blob[1][m]);
				continue;
			}
			Stage s = kStages;
			int lv = -1;
			for (int v = 0; v < 2; ++v)
				if (look[v].lost < s) {
					s = look[v].lost;
					lv = v;
				}
			if (s == kStages) {
				switch (dbg.pair[c][look[0].kept][look[1].kept]) {
				case dsp::PairVerdict::kBlobShape:
					s = kShape;
					break;
				case dsp::PairVerdict::kGap:
					s = kGap;
					break;
				case dsp::PairVerdict::kReproj:
					s = kReproj;
					break;
				case dsp::PairVerdict::kVolume:
				case dsp::PairVerdict::kNoPoint:
				case dsp::PairVerdict::kAbsent:
					s = kVolume;
					break;
				case dsp::PairVerdict::kOk:
				case dsp::PairVerdict::kPartial:
					s = me.status == dsp::TrackStatus::kMeasured &&
						    dbg.blob[0][m] == look[0].kept &&
						    dbg.blob[1][m] == look[1].kept
						? kMerr
						: kAssign;
					break;
				}
				// Both kept: the view with the smaller share of the ball in its
				// plane.
				lv = look[0].mask * look[1].px <= look[1].mask * look[0].px ? 0 : 1;
			}
			++cnt.stage[s];
			const int c0 = condition(look[0]), c1 = condition(look[1]);
			++cnt.cond[s][c0 == 1 || c1 == 1 ? 1 : (c0 == 2 || c1 == 2 ? 2 : 0)];
			++cnt.perColour[c][s];
			cnt.maskShareSum[s] += double(look[lv].mask) / look[lv].px;
			if (list) {
				std::printf(
				    "%s f %zu %s %s %s", dir.c_str(), f, dsp::kMarkerNames[m],
				    kStageName[s],
				    kCondName[c0 == 1 || c1 == 1 ? 1
								 : (c0 == 2 || c1 == 2 ? 2 : 0)]);
				for (int v = 0; v < 2; ++v) {
					const ViewLook &L = look[v];
					std::printf(" | %c true %.1f %.1f r %.1f px %d box %d mask "
						    "%d comp %d",
						    v ? 'R' : 'L', L.u, L.v, L.r, L.px, L.inBox,
						    L.mask, L.comp);
					if (L.kept >= 0) {
						const dsp::Blob &bl =
						    ctx.detect[v]->cls[c].blob[L.kept];
						std::printf(
						    " blob %d c %.1f %.1f bits 0x%02x rim %.1f "
						    "%.1f r %.1f in %u/%u oct %d",
						    L.kept, bl.cxQ16 / 65536.0, bl.cyQ16 / 65536.0,
						    unsigned(dbg.blobBits[v][c][L.kept]),
						    bl.rim.cxQ16 / 65536.0, bl.rim.cyQ16 / 65536.0,
						    bl.rim.rQ16 / 65536.0, unsigned(bl.rim.inliers),
						    unsigned(bl.rim.points),
						    dsp::rimOctantCount(bl.rim.octants));
					}
				}
				std::printf(" | status %d err %.1f blobs %d %d\n", int(me.status),
					    me.errMmQ16 / 65536.0, dbg.blob[0][m], dbg.blob[1][m]);
			}
		}
		return true;
	});
	std::FILE *devnull = std::fopen("/dev/null", "w");
	const int rc = fw::runReplay(opt, devnull, err);
	if (devnull)
		std::fclose(devnull);
	std::remove(opt.csvPath.c_str());
	return rc == 0;
}

void printRow(const std::string &name, long visible, long reported, const long *stage)
{
	const long lost = visible - reported;
	std::printf("%-14s %6ld %5.1f %6ld", name.c_str(), visible,
		    visible ? 100.0 * reported / visible : 0.0, lost);
	for (int s = 0; s < kStages; ++s)
		std::printf(" %6.1f", lost ? 100.0 * stage[s] / lost : 0.0);
	std::printf("\n");
}

} // namespace

int main(int argc, char **argv)
{
	bool list = false;
	std::vector<std::string> dirs;
	for (int i = 1; i < argc; ++i) {
		const std::string a = argv[i];
		if (a == "--list")
			list = true;
		else if (a == "-h" || a == "--help") {
			std::printf("usage: mocapi-lossdiag [--list] TAKE...\n");
			return 0;
		} else
			dirs.push_back(a);
	}
	if (dirs.empty()) {
		std::fprintf(stderr, "usage: mocapi-lossdiag [--list] TAKE...\n");
		return 2;
	}
	std::vector<std::pair<std::string, Counts>> all;
	Counts total;
	for (const std::string &d : dirs) {
		Counts c;
		std::string err;
		if (!diagnose(d, list, &c, &err)) {
			std::fprintf(stderr, "mocapi-lossdiag: %s: %s\n", d.c_str(), err.c_str());
			return 1;
		}
		all.emplace_back(d, c);
		total.visible += c.visible;
		total.plainFound += c.plainFound;
		total.plainFoundLost += c.plainFoundLost;
		total.plainFound10 += c.plainFound10;
		total.plainFoundLost10 += c.plainFoundLost10;
		total.reported += c.reported;
		for (int s = 0; s < kStages; ++s) {
			total.stage[s] += c.stage[s];
			total.maskShareSum[s] += c.maskShareSum[s];
			for (int k = 0; k < 3; ++k)
				total.cond[s][k] += c.cond[s][k];
			for (int k = 0; k < dsp::kNumColours; ++k)
				total.perColour[k][s] += c.perColour[k][s];
		}
		for (int k = 0; k < dsp::kNumColours; ++k) {
			total.visColour[k] += c.visColour[k];
			total.repColour[k] += c.repColour[k];
		}
	}
	std::printf("%-14s %6s %5s %6s", "take", "vis", "rep%", "lost");
	for (int s = 0; s < kStages; ++s)
		std::printf(" %6s", kStageName[s]);
	std::printf("   (%% of the lost marker-frames)\n");
	for (const auto &[d, c] : all) {
		const size_t slash = d.find_last_of('/');
		printRow(slash == std::string::npos ? d : d.substr(slash + 1), c.visible,
			 c.reported, c.stage);
	}
	printRow("all", total.visible, total.reported, total.stage);
	const char *colourName[dsp::kNumColours] = {"  shoulders", "  elbows", "  hands"};
	for (int k = 0; k < dsp::kNumColours; ++k)
		printRow(colourName[k], total.visColour[k], total.repColour[k], total.perColour[k]);
	std::printf("%-14s %6s %5s %6s", "mask/visible", "", "", "");
	for (int s = 0; s < kStages; ++s)
		std::printf(" %6.2f",
			    total.stage[s] ? total.maskShareSum[s] / double(total.stage[s]) : 0.0);
	std::printf("   (mean, in the losing view)\n");
	const long lost = total.visible - total.reported;
	for (int k = 0; k < 3; ++k) {
		std::printf("  %-12s %6s %5s %6s", kCondName[k], "", "", "");
		for (int s = 0; s < kStages; ++s)
			std::printf(" %6.1f", lost ? 100.0 * total.cond[s][k] / lost : 0.0);
		std::printf("\n");
	}
	std::printf("plain method (two largest components, centroids, true cameras): within 10 / "
		    "20 mm %.1f / "
		    "%.1f %% of the visible, %.1f / %.1f %% of the lost\n",
		    total.visible ? 100.0 * total.plainFound10 / total.visible : 0.0,
		    total.visible ? 100.0 * total.plainFound / total.visible : 0.0,
		    lost ? 100.0 * total.plainFoundLost10 / lost : 0.0,
		    lost ? 100.0 * total.plainFoundLost / lost : 0.0);
	return 0;
}
