// The page's decoder (src/protocol.js) against the worked example of firmware/PROTOCOL.md
// (the golden raw and framed bytes), corrupted and foreign packets, and, when the test
// runner is given one, a `mocapi replay --capture` file compared row by row with
// `mocapi decode` of the same file:
//   MOCAPI_CAPTURE=FILE MOCAPI_DECODE_CSV=CSV node --test test/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

import { crc16, parsePacket, cobsFrame, Deframer, Receiver, ERR, decodeRow, q14Fixed6 } from '../src/protocol.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const protocolMd = process.env.MOCAPI_PROTOCOL_MD || path.join(here, '../../../firmware/PROTOCOL.md');

function golden(name) {
	const md = readFileSync(protocolMd, 'utf8');
	const m = md.match(new RegExp('<!-- golden:' + name + ' -->\\s*```text\\n([^`]*)```'));
	assert.ok(m, 'PROTOCOL.md has the golden:' + name + ' block');
	return Uint8Array.from(m[1].trim().split(/\s+/).map((h) => parseInt(h, 16)));
}

test('CRC-16/CCITT-FALSE check value', () => {
	assert.equal(crc16(new TextEncoder().encode('123456789')), 0x29b1);
});

test('golden raw packet decodes to the worked example', () => {
	const raw = golden('raw');
	assert.equal(raw.length, 110);
	assert.equal(crc16(raw, 0, 108), 0x811b);
	const { pose, error } = parsePacket(raw);
	assert.equal(error, undefined);
	assert.equal(pose.seq, 7);
	assert.equal(pose.tUs, 1234567n);
	assert.equal(pose.flags, 7);
	assert.deepEqual(
		pose.joints.map((j) => [j.id, j.state, j.w, j.x, j.y, j.z]),
		[
			[0, 1, 15137, 0, 0, 6270],
			[1, 3, 16384, -46, 188, -1507],
			[2, 1, 11585, 11585, 0, 0],
			[3, 0, 16384, 0, 0, 0],
		],
	);
	assert.deepEqual(
		pose.markers.map((m) => [m.id, m.state, m.x, m.y, m.z]),
		[
			[0, 1, -150, 1301, 2000],
			[1, 2, -381, 1050, 2010],
			[2, 3, -400, 800, 1900],
			[3, 1, 150, 1300, 2000],
			[4, 1, 391, 1050, 2000],
			[5, 0, 0, 0, 0],
		],
	);
	assert.equal(decodeRow(pose).split(',').length, 2 + 6 * 4 + 4 * 5 + 2);
});

test('golden framed bytes: our COBS encoder makes them, the de-framer undoes them', () => {
	const raw = golden('raw');
	const framed = golden('framed');
	assert.equal(framed.length, 112);
	assert.deepEqual(cobsFrame(raw), framed);
	const frames = [];
	const errors = [];
	const d = new Deframer((f) => frames.push(f), (e) => errors.push(e));
	// Byte at a time, after a torn frame and repeated delimiters (a receiver starting
	// mid-stream): the torn frame is one COBS error, the packet comes through whole.
	for (const b of [0x13, 0x37, 0x00, 0x00, ...framed, 0x00]) d.push([b]);
	assert.deepEqual(errors, [ERR.COBS]);
	assert.equal(frames.length, 1);
	assert.deepEqual(frames[0], raw);
	// A frame longer than 256 bytes is dropped as an overflow.
	d.push(cobsFrame(new Uint8Array(300).fill(9)));
	assert.deepEqual(errors, [ERR.COBS, ERR.OVERFLOW]);
});

test('COBS of runs longer than 254 bytes round-trips', () => {
	for (const n of [0, 1, 253, 254, 255, 256]) {
		// Non-zero runs of 254 and more (code 0xFF), and zeros at the ends and in the middle.
		const p = Uint8Array.from({ length: n }, (_, i) => (i === 0 || i === 100 || i === n - 1 ? 0 : (i % 255) + 1));
		if (n > 0) assert.ok(cobsFrame(p).length <= n + 2 + Math.floor(n / 254));
		const got = [];
		new Deframer((f) => got.push(f)).push(cobsFrame(p));
		assert.deepEqual(got.length ? got[0] : new Uint8Array(0), p, 'n=' + n);
	}
	const long = new Uint8Array(254).fill(5);
	assert.equal(cobsFrame(long)[0], 0xff);
});

test('corrupted and foreign packets are classified like packet.h', () => {
	const raw = golden('raw');
	const flip = raw.slice();
	flip[40] ^= 0x01;
	assert.equal(parsePacket(flip).error, ERR.CRC);
	assert.equal(parsePacket(raw.slice(0, 5)).error, ERR.SHORT);
	const reseal = (p) => {
		const c = crc16(p, 0, p.length - 2);
		p[p.length - 2] = c & 0xff;
		p[p.length - 1] = c >> 8;
		return p;
	};
	const v2 = reseal(raw.slice());
	v2[2] = 2;
	reseal(v2);
	assert.equal(parsePacket(v2).error, ERR.VERSION);
	const t9 = raw.slice();
	t9[3] = 9;
	assert.equal(parsePacket(reseal(t9)).error, ERR.TYPE);
	const mg = raw.slice();
	mg[0] = 0x4e;
	assert.equal(parsePacket(reseal(mg)).error, ERR.MAGIC);
	const cnt = raw.slice();
	cnt[18] = 5;
	assert.equal(parsePacket(reseal(cnt)).error, ERR.LENGTH);
	assert.equal(parsePacket(reseal(Uint8Array.from([...raw.slice(0, 108), 0, 0, 0]))).error, ERR.LENGTH);
	const dupId = raw.slice();
	dupId[30] = 0; // joint 1's id -> 0 (repeated)
	assert.equal(parsePacket(reseal(dupId)).error, ERR.FIELD);
	const badState = raw.slice();
	badState[21] = 4;
	assert.equal(parsePacket(reseal(badState)).error, ERR.FIELD);

	// A stream: good, CRC error, gap of 2, unknown type, unknown version, truncated COBS.
	const withSeq = (s) => {
		const p = raw.slice();
		new DataView(p.buffer).setUint32(4, s, true);
		return reseal(p);
	};
	const rx = new Receiver();
	const stream = [
		...cobsFrame(withSeq(1)),
		...cobsFrame(flip),
		...cobsFrame(withSeq(2)),
		...cobsFrame(withSeq(5)),
		...cobsFrame(reseal(t9)),
		...cobsFrame(v2),
		0x05, 0x4d, 0x00, // a block that promises 4 bytes and gets 1
	];
	rx.pushBytes(Uint8Array.from(stream));
	assert.deepEqual(rx.stats, {
		packets: 3, crcErrors: 1, gaps: 1, missing: 2, outOfOrder: 0,
		unknownTypes: 1, unknownVersions: 1, malformed: 1,
	});
	// Datagrams: a sequence wrap is not a gap; a repeat is out of order.
	const ud = new Receiver();
	for (const s of [0xfffffffe, 0xffffffff, 0, 0]) ud.pushDatagram(withSeq(s));
	assert.equal(ud.stats.gaps, 0);
	assert.equal(ud.stats.outOfOrder, 1);
});

test('quaternion components print as the C++ decoder prints them', () => {
	assert.equal(q14Fixed6(16384), '1.000000');
	assert.equal(q14Fixed6(15137), '0.923889');
	assert.equal(q14Fixed6(-46), '-0.002808');
	assert.equal(q14Fixed6(-1), '-0.000061');
	assert.equal(q14Fixed6(0), '0.000000');
});

const capture = process.env.MOCAPI_CAPTURE;
test('a mocapi replay --capture file decodes to the rows of mocapi decode', { skip: !capture && 'MOCAPI_CAPTURE not set (ctest sets it)' }, () => {
	const bytes = readFileSync(capture);
	const csv = readFileSync(process.env.MOCAPI_DECODE_CSV, 'utf8').trim().split('\n');
	const rows = [];
	const rx = new Receiver((p) => rows.push(decodeRow(p)));
	// In uneven chunks, as a serial port delivers them.
	for (let i = 0; i < bytes.length; i += 37) rx.pushBytes(bytes.subarray(i, i + 37));
	assert.ok(rows.length > 10, 'capture holds packets');
	assert.equal(rows.length, csv.length - 1);
	for (let i = 0; i < rows.length; ++i) assert.equal(rows[i], csv[i + 1], 'row ' + i);
	assert.equal(rx.stats.crcErrors + rx.stats.malformed + rx.stats.gaps, 0);
});
