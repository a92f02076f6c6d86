#include "wire/pose_packet.hpp"

#include "take/poses_csv.hpp"

namespace mocapi::wire {

namespace {

// v / 2^shift rounded half away from zero, then clamped to i16.
int16_t roundShiftSat16(int32_t v, int shift)
{
	const int64_t half = int64_t(1) << (shift - 1);
	const int64_t mag = v < 0 ? -int64_t(v) : int64_t(v);
	int64_t r = (mag + half) >> shift;
	if (v < 0)
		r = -r;
	if (r > 32767)
		r = 32767;
	if (r < -32768)
		r = -32768;
	return int16_t(r);
}

uint8_t stateOf(bool ok, dsp::TrackStatus status)
{
	if (ok)
		return status == dsp::TrackStatus::kMeasured ? MC_STATE_MEASURED : MC_STATE_SINGLE_VIEW;
	return status == dsp::TrackStatus::kMissing ? MC_STATE_MISSING : MC_STATE_PREDICTED;
}

void put16(uint8_t *p, uint16_t v)
{
	p[0] = uint8_t(v);
	p[1] = uint8_t(v >> 8);
}

void put32(uint8_t *p, uint32_t v)
{
	for (int i = 0; i < 4; ++i)
		p[i] = uint8_t(v >> (8 * i));
}

void put64(uint8_t *p, uint64_t v)
{
	for (int i = 0; i < 8; ++i)
		p[i] = uint8_t(v >> (8 * i));
}

} // namespace

uint8_t markerState(const dsp::MarkerEstimate &m)
{
	return stateOf(dsp::seenThisFrame(m), m.status);
}

uint8_t jointState(const dsp::PoseFrame &p, int k)
{
	return stateOf(fw::jointSeenThisFrame(p, k), p.joints[k].status);
}

int16_t q14FromQ30(int32_t v)
{
	return roundShiftSat16(v, dsp::kQ30 - 14);
}

int16_t mmFromQ16(int32_t v)
{
	return roundShiftSat16(v, dsp::kQ16);
}

size_t encodePosePacket(const dsp::PoseFrame &pose, uint32_t seq, uint16_t flags,
			uint8_t (&out)[kPosePacketBytes])
{
	static_assert(dsp::kNumJoints == MC_JOINTS && dsp::kNumMarkers == MC_MARKERS);
	uint8_t *p = out;
	p[0] = MC_MAGIC0;
	p[1] = MC_MAGIC1;
	p[2] = MC_VERSION;
	p[3] = MC_TYPE_POSE;
	put32(p + 4, seq);
	put64(p + 8, pose.tUs);
	put16(p + 16, flags);
	p[18] = uint8_t(dsp::kNumJoints);
	p[19] = uint8_t(dsp::kNumMarkers);
	size_t o = MC_POSE_HEADER;
	for (int k = 0; k < dsp::kNumJoints; ++k, o += MC_JOINT_BYTES) {
		const dsp::QuatQ30 &q = pose.joints[k].q;
		p[o] = uint8_t(k);
		p[o + 1] = jointState(pose, k);
		put16(p + o + 2, uint16_t(q14FromQ30(q.w)));
		put16(p + o + 4, uint16_t(q14FromQ30(q.x)));
		put16(p + o + 6, uint16_t(q14FromQ30(q.y)));
		put16(p + o + 8, uint16_t(q14FromQ30(q.z)));
	}
	for (int m = 0; m < dsp::kNumMarkers; ++m, o += MC_MARKER_BYTES) {
		const dsp::MarkerEstimate &e = pose.markers[m];
		p[o] = uint8_t(m);
		p[o + 1] = markerState(e);
		put16(p + o + 2, uint16_t(mmFromQ16(e.posMmQ16.x)));
		put16(p + o + 4, uint16_t(mmFromQ16(e.posMmQ16.y)));
		put16(p + o + 6, uint16_t(mmFromQ16(e.posMmQ16.z)));
	}
	put16(p + o, mc_crc16(p, o));
	return o + MC_CRC_BYTES;
}

size_t cobsFrame(const uint8_t *in, size_t n, uint8_t *out, size_t cap)
{
	if (cap < framedCapacity(n))
		return 0;
	size_t codeAt = 0, o = 1;
	uint8_t code = 1;
	for (size_t i = 0; i < n; ++i) {
		if (in[i] == 0) {
			out[codeAt] = code;
			codeAt = o++;
			code = 1;
			continue;
		}
		out[o++] = in[i];
		// A full block of 254 data bytes carries no implied zero; start the next one
		// only when more input follows.
		if (++code == 0xFF && i + 1 < n) {
			out[codeAt] = code;
			codeAt = o++;
			code = 1;
		}
	}
	out[codeAt] = code;
	out[o++] = 0x00;
	return o;
}

} // namespace mocapi::wire
