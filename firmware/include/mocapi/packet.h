/*
 * mocapi wire protocol, version 1: a dependency-free decoder (C99 and C++).
 *
 * Receives the pose packets of firmware/PROTOCOL.md on a microcontroller or a PC:
 *   - mc_deframer: a streaming COBS de-framer for the serial stream, fed one byte at a
 *     time (each packet is COBS-encoded and followed by one 0x00 byte);
 *   - mc_crc16: CRC-16/CCITT-FALSE;
 *   - mc_parse: a bounds-checked parser of one raw packet (a de-framed serial packet or
 *     one UDP datagram) into the plain struct mc_pose.
 * No allocation, no global state, no libc beyond <stdint.h>, <stddef.h>, <string.h>.
 * Everything is `static inline`: include this header where it is used.
 *
 * Memory: one mc_deframer is sizeof(mc_deframer) = MC_MAX_PACKET + 8 bytes (264); one
 * mc_pose is 104 bytes on common ABIs. The caller owns both.
 */
#ifndef MOCAPI_PACKET_H
#define MOCAPI_PACKET_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define MC_MAGIC0 0x4Du /* 'M' */
#define MC_MAGIC1 0x43u /* 'C' */
#define MC_VERSION 1u
#define MC_TYPE_POSE 1u

#define MC_JOINTS 4u  /* l_upper l_fore r_upper r_fore */
#define MC_MARKERS 6u /* l_shoulder l_elbow l_hand r_shoulder r_elbow r_hand */

/* Entry states. A poses-CSV `ok` of 1 is state 1 or 2. */
#define MC_STATE_MISSING 0u
#define MC_STATE_MEASURED 1u
#define MC_STATE_SINGLE_VIEW 2u
#define MC_STATE_PREDICTED 3u

/* flags bits */
#define MC_FLAG_TRACKING 0x0001u
#define MC_FLAG_CALIBRATED 0x0002u
#define MC_FLAG_BACKGROUND 0x0004u

/* Byte sizes. Every packet of every version and type starts with magic, version and type
 * and ends with the CRC: MC_MIN_PACKET = 2 + 1 + 1 + 2. */
#define MC_MIN_PACKET 6u
#define MC_POSE_HEADER 20u /* magic 2, version 1, type 1, seq 4, t_us 8, flags 2, counts 2 */
#define MC_JOINT_BYTES 10u /* id, state, w, x, y, z */
#define MC_MARKER_BYTES 8u /* id, state, x, y, z */
#define MC_CRC_BYTES 2u
/* 20 + 4 * 10 + 6 * 8 + 2 = 110 */
#define MC_POSE_PACKET_MAX (MC_POSE_HEADER + MC_JOINTS * MC_JOINT_BYTES + MC_MARKERS * MC_MARKER_BYTES + MC_CRC_BYTES)
/* Largest packet a receiver keeps (bigger frames are dropped as MC_ERR_OVERFLOW). */
#define MC_MAX_PACKET 256u

#define MC_Q14_ONE 16384 /* quaternion components: value / 16384 */

/* Results. mc_parse returns MC_OK or a negative error; mc_deframer_push returns
 * MC_NEED_MORE, MC_FRAME or a negative error. */
#define MC_OK 0
#define MC_NEED_MORE 0
#define MC_FRAME 1
#define MC_ERR_SHORT (-1)    /* shorter than MC_MIN_PACKET */
#define MC_ERR_CRC (-2)      /* CRC mismatch */
#define MC_ERR_MAGIC (-3)    /* CRC good but not "MC" */
#define MC_ERR_VERSION (-4)  /* a version this decoder does not know */
#define MC_ERR_TYPE (-5)     /* a type this decoder does not know: skip it */
#define MC_ERR_LENGTH (-6)   /* counts disagree with the packet length, or exceed 4 / 6 */
#define MC_ERR_FIELD (-7)    /* an id out of range or repeated, or a state above 3 */
#define MC_ERR_COBS (-8)     /* a frame that is not valid COBS (truncated block) */
#define MC_ERR_OVERFLOW (-9) /* a frame longer than MC_MAX_PACKET */

typedef struct {
	uint8_t id;    /* 0..3, the order above */
	uint8_t state; /* MC_STATE_* */
	int16_t w, x, y, z; /* unit quaternion, Q14 */
} mc_joint;

typedef struct {
	uint8_t id;    /* 0..5, the order above */
	uint8_t state; /* MC_STATE_* */
	int16_t x, y, z; /* world millimetres */
} mc_marker;

typedef struct {
	uint8_t version;
	uint8_t type;
	uint32_t seq;
	uint64_t t_us;
	uint16_t flags;
	uint8_t joint_count;  /* entries filled in joints[] */
	uint8_t marker_count; /* entries filled in markers[] */
	mc_joint joints[MC_JOINTS];
	mc_marker markers[MC_MARKERS];
} mc_pose;

/* CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, MSB first, no final xor.
 * mc_crc16((const uint8_t *)"123456789", 9) == 0x29B1. */
static inline uint16_t mc_crc16(const uint8_t *p, size_t n)
{
	uint16_t crc = 0xFFFFu;
	size_t i;
	int b;
	for (i = 0; i < n; ++i) {
		crc = (uint16_t)(crc ^ (uint16_t)((uint16_t)p[i] << 8));
		for (b = 0; b < 8; ++b)
			crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
	}
	return crc;
}

static inline uint16_t mc_get_u16(const uint8_t *p)
{
	return (uint16_t)(p[0] | (p[1] << 8));
}

static inline int16_t mc_get_i16(const uint8_t *p)
{
	uint16_t u = mc_get_u16(p);
	return u < 0x8000u ? (int16_t)u : (int16_t)(-(int32_t)(0x10000u - u));
}

static inline uint32_t mc_get_u32(const uint8_t *p)
{
	return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static inline uint64_t mc_get_u64(const uint8_t *p)
{
	return (uint64_t)mc_get_u32(p) | ((uint64_t)mc_get_u32(p + 4) << 32);
}

/* Checks and parses one raw packet of n bytes. On MC_OK every field of *out is set. On
 * MC_ERR_VERSION / MC_ERR_TYPE, out->version and out->type are set (the CRC was good). */
static inline int mc_parse(const uint8_t *p, size_t n, mc_pose *out)
{
	size_t need, off, i;
	uint8_t seen;
	memset(out, 0, sizeof(*out));
	if (n < MC_MIN_PACKET)
		return MC_ERR_SHORT;
	if (mc_crc16(p, n - MC_CRC_BYTES) != mc_get_u16(p + n - MC_CRC_BYTES))
		return MC_ERR_CRC;
	if (p[0] != MC_MAGIC0 || p[1] != MC_MAGIC1)
		return MC_ERR_MAGIC;
	out->version = p[2];
	out->type = p[3];
	if (p[2] != MC_VERSION)
		return MC_ERR_VERSION;
	if (p[3] != MC_TYPE_POSE)
		return MC_ERR_TYPE;
	if (n < MC_POSE_HEADER + MC_CRC_BYTES)
		return MC_ERR_LENGTH;
	out->joint_count = p[18];
	out->marker_count = p[19];
	if (p[18] > MC_JOINTS || p[19] > MC_MARKERS) {
		out->joint_count = out->marker_count = 0;
		return MC_ERR_LENGTH;
	}
	need = MC_POSE_HEADER + (size_t)p[18] * MC_JOINT_BYTES + (size_t)p[19] * MC_MARKER_BYTES +
	       MC_CRC_BYTES;
	if (n != need) {
		out->joint_count = out->marker_count = 0;
		return MC_ERR_LENGTH;
	}
	out->seq = mc_get_u32(p + 4);
	out->t_us = mc_get_u64(p + 8);
	out->flags = mc_get_u16(p + 16);
	off = MC_POSE_HEADER;
	seen = 0;
	for (i = 0; i < out->joint_count; ++i, off += MC_JOINT_BYTES) {
		mc_joint *j = &out->joints[i];
		j->id = p[off];
		j->state = p[off + 1];
		if (j->id >= MC_JOINTS || j->state > MC_STATE_PREDICTED || (seen & (1u << j->id)))
			return MC_ERR_FIELD;
		seen = (uint8_t)(seen | (1u << j->id));
		j->w = mc_get_i16(p + off + 2);
		j->x = mc_get_i16(p + off + 4);
		j->y = mc_get_i16(p + off + 6);
		j->z = mc_get_i16(p + off + 8);
	}
	seen = 0;
	for (i = 0; i < out->marker_count; ++i, off += MC_MARKER_BYTES) {
		mc_marker *m = &out->markers[i];
		m->id = p[off];
		m->state = p[off + 1];
		if (m->id >= MC_MARKERS || m->state > MC_STATE_PREDICTED || (seen & (1u << m->id)))
			return MC_ERR_FIELD;
		seen = (uint8_t)(seen | (1u << m->id));
		m->x = mc_get_i16(p + off + 2);
		m->y = mc_get_i16(p + off + 4);
		m->z = mc_get_i16(p + off + 6);
	}
	return MC_OK;
}

/* Streaming COBS de-framer. Zero-initialise (or mc_deframer_init), then push every byte
 * received. MC_FRAME: buf[0..len) holds one de-framed packet until the next push.
 * Empty frames (repeated 0x00) are skipped. After an error the bytes up to the next 0x00
 * are discarded and the error is reported once, at that 0x00. */
typedef struct {
	uint8_t buf[MC_MAX_PACKET];
	uint16_t len;    /* decoded bytes of the current frame */
	uint8_t left;    /* data bytes left in the current COBS block */
	uint8_t code;    /* code byte of the current block (0 before the first) */
	int8_t error;    /* pending MC_ERR_OVERFLOW for the current frame, else 0 */
	uint8_t started; /* bytes of the current frame seen */
	uint8_t pad[2];
} mc_deframer;

static inline void mc_deframer_init(mc_deframer *d)
{
	memset(d, 0, sizeof(*d));
}

static inline int mc_deframer_push(mc_deframer *d, uint8_t byte)
{
	if (byte == 0x00u) {
		int r = MC_FRAME;
		if (!d->started)
			r = MC_NEED_MORE;
		else if (d->error)
			r = d->error;
		else if (d->left != 0)
			r = MC_ERR_COBS;
		d->started = 0;
		d->left = 0;
		d->code = 0;
		d->error = 0;
		if (r != MC_FRAME)
			d->len = 0;
		return r;
	}
	if (!d->started) {
		d->started = 1;
		d->len = 0;
	}
	if (d->error)
		return MC_NEED_MORE;
	if (d->left == 0) {
		/* A code byte: the previous block (if any, and shorter than 254) ended in a zero. */
		if (d->code != 0 && d->code != 0xFFu) {
			if (d->len >= MC_MAX_PACKET) {
				d->error = MC_ERR_OVERFLOW;
				return MC_NEED_MORE;
			}
			d->buf[d->len++] = 0x00u;
		}
		d->code = byte;
		d->left = (uint8_t)(byte - 1u);
		return MC_NEED_MORE;
	}
	if (d->len >= MC_MAX_PACKET) {
		d->error = MC_ERR_OVERFLOW;
		return MC_NEED_MORE;
	}
	d->buf[d->len++] = byte;
	d->left--;
	return MC_NEED_MORE;
}

#endif /* MOCAPI_PACKET_H */
