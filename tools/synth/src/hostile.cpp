#include "hostile.hpp"

#include <cmath>

#include <turbojpeg.h>

namespace mocapi::synth {

Rgb whiteBalance(const HostileOptions &h, Rgb wb, int cam, double t)
{
	if (h.awbDrift == 0)
		return wb;
	// The two cameras' white balance loops hunt independently (different phase).
	const double a = h.awbDrift * std::sin(2 * M_PI * t / h.awbPeriod + (cam == 0 ? 0.4 : 2.5));
	return {wb.r * (1 + a), wb.g, wb.b * (1 - a)};
}

std::vector<WallPatch> markerPatches(const SynthCamera cams[2], const Motion &motion, const Actor &actor,
				     double durationSec, double motionSpeed, double wallZ)
{
	// Paint (8-bit sRGB): sky blue, pink, cream yellow. Each is a few degrees of hue from its
	// marker and a little less saturated, as a sky, a cushion or a cream wall would be.
	static const int kPaint[3][3] = {{128, 186, 228}, {226, 128, 184}, {236, 214, 120}};
	static const double kWhen[3] = {0.3, 0.55, 0.8};  // fraction of the take, per class
	std::vector<WallPatch> out;
	for (int k = 0; k < 3; ++k)
		for (int c = 0; c < 2; ++c) {
			const double t = durationSec * (kWhen[k] + 0.1 * c);
			V3 m[kMarkers];
			actor.markers(motion.at(t * motionSpeed), m);
			const V3 x = m[3 * ((k + c) % 2) + k];
			const V3 d = x - cams[c].centre;
			if (std::fabs(d.z) < 1e-9)
				continue;
			const V3 w = cams[c].centre + d * ((wallZ - cams[c].centre.z) / d.z);
			WallPatch p;
			p.x = w.x;
			p.y = w.y;
			p.halfW = 170;
			p.halfH = 125;
			p.albedo = linearFromSrgb8(kPaint[k][0], kPaint[k][1], kPaint[k][2]);
			p.salt = 2 * k + c;
			out.push_back(p);
		}
	return out;
}

JpegRoundTrip::~JpegRoundTrip()
{
	if (enc_)
		tjDestroy(enc_);
	if (dec_)
		tjDestroy(dec_);
}

bool JpegRoundTrip::run(YuvFrame *f, int quality, std::string *err)
{
	if (!enc_)
		enc_ = tjInitCompress();
	if (!dec_)
		dec_ = tjInitDecompress();
	if (!enc_ || !dec_) {
		*err = "libturbojpeg: cannot create a codec";
		return false;
	}
	const int samp = f->chroma == fw::Y4mChroma::k422 ? TJSAMP_422 : TJSAMP_420;
	const int cw = f->chromaWidth();
	if (tjPlaneWidth(1, f->width, samp) != cw || tjPlaneHeight(1, f->height, samp) != f->chromaHeight()) {
		*err = "libturbojpeg: chroma plane size differs from the frame's";
		return false;
	}
	const unsigned char *src[3] = {f->y.data(), f->u.data(), f->v.data()};
	int strides[3] = {f->width, cw, cw};
	unsigned char *jpeg = nullptr;
	unsigned long size = 0;
	// Accurate (integer, islow) DCT both ways.
	if (tjCompressFromYUVPlanes(enc_, src, f->width, strides, f->height, samp, &jpeg, &size, quality,
				    TJFLAG_ACCURATEDCT) != 0) {
		*err = std::string("libturbojpeg compress: ") + tjGetErrorStr2(enc_);
		tjFree(jpeg);
		return false;
	}
	unsigned char *dst[3] = {f->y.data(), f->u.data(), f->v.data()};
	const int rc = tjDecompressToYUVPlanes(dec_, jpeg, size, dst, f->width, strides, f->height, TJFLAG_ACCURATEDCT);
	tjFree(jpeg);
	if (rc != 0) {
		*err = std::string("libturbojpeg decompress: ") + tjGetErrorStr2(dec_);
		return false;
	}
	lastSize_ = size;
	return true;
}


} // namespace mocapi::synth
