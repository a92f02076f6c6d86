/* mocapi/packet.h compiled as C99 (-std=c99 -pedantic): the CRC check value, a packet
 * built here byte by byte, framed with COBS by hand and fed to the de-framer. */
#include <stdio.h>

#include "mocapi/packet.h"

static int failures = 0;

#define CHECK(c)                                                                     \
	do {                                                                         \
		if (!(c)) {                                                          \
			fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #c); \
			++failures;                                                  \
		}                                                                    \
	} while (0)

int main(void)
{
	uint8_t pkt[MC_POSE_PACKET_MAX];
	uint8_t enc[MC_POSE_PACKET_MAX + 3];
	size_t n = 0, i, o, code_at;
	uint8_t code;
	uint16_t crc;
	mc_pose pose;
	mc_deframer d;
	int frames = 0, r;

	CHECK(mc_crc16((const uint8_t *)"123456789", 9) == 0x29B1u);

	memset(pkt, 0, sizeof(pkt));
	pkt[n++] = MC_MAGIC0;
	pkt[n++] = MC_MAGIC1;
	pkt[n++] = MC_VERSION;
	pkt[n++] = MC_TYPE_POSE;
	pkt[n++] = 0x2A; /* seq 42 */
	n += 3;
	pkt[n++] = 0x10; /* t_us 0x2710 = 10000 */
	pkt[n++] = 0x27;
	n += 6;
	pkt[n++] = MC_FLAG_TRACKING | MC_FLAG_CALIBRATED;
	pkt[n++] = 0;
	pkt[n++] = MC_JOINTS;
	pkt[n++] = MC_MARKERS;
	for (i = 0; i < MC_JOINTS; ++i) {
		pkt[n++] = (uint8_t)i;
		pkt[n++] = MC_STATE_MEASURED;
		pkt[n++] = 0x00; /* w = 16384 */
		pkt[n++] = 0x40;
		n += 4;
		pkt[n++] = 0xFF; /* z = -1 */
		pkt[n++] = 0xFF;
	}
	for (i = 0; i < MC_MARKERS; ++i) {
		pkt[n++] = (uint8_t)i;
		pkt[n++] = MC_STATE_PREDICTED;
		pkt[n++] = (uint8_t)(100 + i);
		n += 5;
	}
	crc = mc_crc16(pkt, n);
	pkt[n++] = (uint8_t)crc;
	pkt[n++] = (uint8_t)(crc >> 8);
	CHECK(n == MC_POSE_PACKET_MAX);
	CHECK(mc_parse(pkt, n, &pose) == MC_OK);
	CHECK(pose.seq == 42u && pose.t_us == 10000u && pose.flags == 3u);
	CHECK(pose.joints[3].w == MC_Q14_ONE && pose.joints[3].z == -1);
	CHECK(pose.markers[5].x == 105 && pose.markers[5].state == MC_STATE_PREDICTED);
	pkt[30] ^= 0x01;
	CHECK(mc_parse(pkt, n, &pose) == MC_ERR_CRC);
	pkt[30] ^= 0x01;

	/* COBS by hand (n < 254: no 0xFF blocks), then two copies through the de-framer. */
	o = 1;
	code_at = 0;
	code = 1;
	for (i = 0; i < n; ++i) {
		if (pkt[i] == 0) {
			enc[code_at] = code;
			code_at = o++;
			code = 1;
		} else {
			enc[o++] = pkt[i];
			++code;
		}
	}
	enc[code_at] = code;
	enc[o++] = 0;
	mc_deframer_init(&d);
	for (r = 0; r < 2; ++r) {
		for (i = 0; i < o; ++i) {
			if (mc_deframer_push(&d, enc[i]) == MC_FRAME) {
				CHECK(i == o - 1);
				CHECK(d.len == n && memcmp(d.buf, pkt, n) == 0);
				CHECK(mc_parse(d.buf, d.len, &pose) == MC_OK);
				++frames;
			}
		}
	}
	CHECK(frames == 2);
	if (failures == 0)
		printf("packet.h as C99: all checks passed\n");
	return failures ? 1 : 0;
}
