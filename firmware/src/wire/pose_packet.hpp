#pragma once
// Encoder of the wire protocol v1 (firmware/PROTOCOL.md): one dsp::PoseFrame -> one raw
// pose packet (UDP datagram), and COBS framing for the serial line. Allocation-free:
// the caller owns every buffer; sizes are compile-time constants below.
//
// Scaling and rounding (the poses CSV prints the same fixed-point values):
//   quaternion q1_30 -> Q14: v / 2^16, rounded half away from zero, saturated to i16
//   (|v| <= 2^30 gives |Q14| <= 16384, so saturation never triggers on unit quaternions);
//   position q15_16 mm -> mm: v / 2^16, rounded half away from zero, saturated to
//   -32768..32767 mm.
#include <cstddef>
#include <cstdint>

#include "dsp/pose.hpp"
#include "mocapi/packet.h"

namespace mocapi::wire {

// 20 header + 4 joints x 10 + 6 markers x 8 + 2 CRC.
inline constexpr size_t kPosePacketBytes = MC_POSE_PACKET_MAX;
static_assert(kPosePacketBytes == 110);

// COBS adds one code byte per started run of up to 254 non-zero bytes: at most
// n + n / 254 + 1 bytes, plus the 0x00 delimiter.
[[nodiscard]] constexpr size_t framedCapacity(size_t n)
{
	return n + n / 254 + 2;
}
inline constexpr size_t kFramedPoseBytes = framedCapacity(kPosePacketBytes); // 112

// Wire state (MC_STATE_*) of a marker / of joint k: ok in the poses CSV <=> state 1 or 2.
//   CSV ok = 1, status measured     -> 1 measured
//   CSV ok = 1, status single view  -> 2 single view
//   CSV ok = 0, status missing      -> 0 missing
//   CSV ok = 0, any other status    -> 3 predicted (the value leans on the track)
[[nodiscard]] uint8_t markerState(const dsp::MarkerEstimate &m);
[[nodiscard]] uint8_t jointState(const dsp::PoseFrame &p, int k);

[[nodiscard]] int16_t q14FromQ30(int32_t v);
[[nodiscard]] int16_t mmFromQ16(int32_t v);

// Writes the pose packet of `pose` with sequence number `seq` and `flags` (MC_FLAG_*)
// into out[0..kPosePacketBytes); returns kPosePacketBytes.
size_t encodePosePacket(const dsp::PoseFrame &pose, uint32_t seq, uint16_t flags,
			uint8_t (&out)[kPosePacketBytes]);

// COBS-encodes in[0..n) into out and appends the 0x00 delimiter. Returns the bytes
// written, or 0 when cap < framedCapacity(n) (nothing written).
size_t cobsFrame(const uint8_t *in, size_t n, uint8_t *out, size_t cap);

// Packet stream state of one sender: the sequence number increments by one per packet.
class PoseEncoder {
public:
	size_t encode(const dsp::PoseFrame &pose, uint16_t flags, uint8_t (&out)[kPosePacketBytes])
	{
		return encodePosePacket(pose, seq_++, flags, out);
	}
	[[nodiscard]] uint32_t nextSeq() const { return seq_; }

private:
	uint32_t seq_ = 0;
};

} // namespace mocapi::wire
