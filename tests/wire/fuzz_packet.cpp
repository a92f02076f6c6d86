// libFuzzer harness for the C99 decoder (mocapi/packet.h): the input is fed to the
// streaming de-framer byte by byte, and also parsed as one raw packet (a UDP datagram).
// Invariants: no out-of-bounds access (ASan/UBSan), a de-framed packet never exceeds
// MC_MAX_PACKET, and whatever parses satisfies the layout's constraints.
// Built with clang (-fsanitize=fuzzer); see tests/wire/CMakeLists.txt. Run e.g.
//   wire_fuzz_packet -max_total_time=60
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "mocapi/packet.h"

namespace {

void checkParsed(const uint8_t *p, size_t n)
{
	mc_pose pose;
	if (mc_parse(p, n, &pose) != MC_OK)
		return;
	if (n != MC_POSE_HEADER + size_t(pose.joint_count) * MC_JOINT_BYTES +
		     size_t(pose.marker_count) * MC_MARKER_BYTES + MC_CRC_BYTES ||
	    pose.joint_count > MC_JOINTS || pose.marker_count > MC_MARKERS)
		std::abort();
	for (unsigned i = 0; i < pose.joint_count; ++i)
		if (pose.joints[i].id >= MC_JOINTS || pose.joints[i].state > MC_STATE_PREDICTED)
			std::abort();
	for (unsigned i = 0; i < pose.marker_count; ++i)
		if (pose.markers[i].id >= MC_MARKERS || pose.markers[i].state > MC_STATE_PREDICTED)
			std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	// The raw form, in a block of exactly its size so reads past it fault.
	uint8_t *copy = static_cast<uint8_t *>(std::malloc(size ? size : 1));
	if (size)
		std::memcpy(copy, data, size);
	else
		copy[0] = 0; // never read (size 0); keeps GCC's uninitialised-read analysis quiet
	checkParsed(copy, size);
	std::free(copy);

	mc_deframer d;
	mc_deframer_init(&d);
	for (size_t i = 0; i < size; ++i) {
		if (mc_deframer_push(&d, data[i]) == MC_FRAME) {
			if (d.len > MC_MAX_PACKET)
				std::abort();
			checkParsed(d.buf, d.len);
		}
	}
	return 0;
}
