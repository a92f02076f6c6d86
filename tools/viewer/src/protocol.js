// Decoder of the mocapi wire protocol, version 1 (firmware/PROTOCOL.md), for the browser
// and node: CRC-16/CCITT-FALSE, a streaming COBS de-framer for the serial byte stream, a
// bounds-checked parser of one raw packet (a de-framed frame or a UDP-style datagram), and
// a Receiver that counts what `mocapi decode` counts. No dependencies.

export const MAGIC0 = 0x4d;
export const MAGIC1 = 0x43;
export const VERSION = 1;
export const TYPE_POSE = 1;
export const JOINTS = 4;
export const MARKERS = 6;
export const POSE_HEADER = 20;
export const JOINT_BYTES = 10;
export const MARKER_BYTES = 8;
export const CRC_BYTES = 2;
export const MIN_PACKET = 6;
export const MAX_PACKET = 256;
export const Q14_ONE = 16384;

export const JOINT_NAMES = ['l_upper', 'l_fore', 'r_upper', 'r_fore'];
export const MARKER_NAMES = ['l_shoulder', 'l_elbow', 'l_hand', 'r_shoulder', 'r_elbow', 'r_hand'];
export const STATE_NAMES = ['missing', 'measured', 'single view', 'predicted'];
export const STATE = { MISSING: 0, MEASURED: 1, SINGLE_VIEW: 2, PREDICTED: 3 };

// Results of parsePacket / Deframer.push, the names of packet.h's MC_ERR_*.
export const ERR = {
	SHORT: 'short',
	CRC: 'crc',
	MAGIC: 'magic',
	VERSION: 'version',
	TYPE: 'type',
	LENGTH: 'length',
	FIELD: 'field',
	COBS: 'cobs',
	OVERFLOW: 'overflow',
};

// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, MSB first, no final xor.
export function crc16(bytes, start = 0, end = bytes.length) {
	let crc = 0xffff;
	for (let i = start; i < end; ++i) {
		crc ^= bytes[i] << 8;
		for (let b = 0; b < 8; ++b)
			crc = crc & 0x8000 ? ((crc << 1) ^ 0x1021) & 0xffff : (crc << 1) & 0xffff;
	}
	return crc;
}

// Parses one raw packet. Returns { pose } or { error, version?, type? } (the receiving
// rules 1..6 of PROTOCOL.md, in that order).
export function parsePacket(bytes) {
	const n = bytes.length;
	if (n < MIN_PACKET) return { error: ERR.SHORT };
	const dv = new DataView(bytes.buffer, bytes.byteOffset, n);
	if (crc16(bytes, 0, n - CRC_BYTES) !== dv.getUint16(n - CRC_BYTES, true)) return { error: ERR.CRC };
	if (bytes[0] !== MAGIC0 || bytes[1] !== MAGIC1) return { error: ERR.MAGIC };
	const version = bytes[2];
	const type = bytes[3];
	if (version !== VERSION) return { error: ERR.VERSION, version, type };
	if (type !== TYPE_POSE) return { error: ERR.TYPE, version, type };
	if (n < POSE_HEADER + CRC_BYTES) return { error: ERR.LENGTH };
	const jc = bytes[18];
	const mc = bytes[19];
	if (jc > JOINTS || mc > MARKERS) return { error: ERR.LENGTH };
	if (n !== POSE_HEADER + jc * JOINT_BYTES + mc * MARKER_BYTES + CRC_BYTES) return { error: ERR.LENGTH };
	const pose = {
		version,
		type,
		seq: dv.getUint32(4, true),
		tUs: dv.getBigUint64(8, true),
		flags: dv.getUint16(16, true),
		joints: [],
		markers: [],
	};
	let off = POSE_HEADER;
	let seen = 0;
	for (let i = 0; i < jc; ++i, off += JOINT_BYTES) {
		const id = bytes[off];
		const state = bytes[off + 1];
		if (id >= JOINTS || state > STATE.PREDICTED || seen & (1 << id)) return { error: ERR.FIELD };
		seen |= 1 << id;
		pose.joints.push({
			id,
			state,
			w: dv.getInt16(off + 2, true),
			x: dv.getInt16(off + 4, true),
			y: dv.getInt16(off + 6, true),
			z: dv.getInt16(off + 8, true),
		});
	}
	seen = 0;
	for (let i = 0; i < mc; ++i, off += MARKER_BYTES) {
		const id = bytes[off];
		const state = bytes[off + 1];
		if (id >= MARKERS || state > STATE.PREDICTED || seen & (1 << id)) return { error: ERR.FIELD };
		seen |= 1 << id;
		pose.markers.push({
			id,
			state,
			x: dv.getInt16(off + 2, true),
			y: dv.getInt16(off + 4, true),
			z: dv.getInt16(off + 6, true),
		});
	}
	return { pose };
}

// COBS-encodes one packet and appends the 0x00 delimiter (the serial form).
export function cobsFrame(bytes) {
	const out = [];
	let codeAt = 0;
	out.push(0);
	let code = 1;
	for (const b of bytes) {
		if (b === 0) {
			out[codeAt] = code;
			codeAt = out.length;
			out.push(0);
			code = 1;
			continue;
		}
		out.push(b);
		if (++code === 0xff) {
			out[codeAt] = code;
			codeAt = out.length;
			out.push(0);
			code = 1;
		}
	}
	out[codeAt] = code;
	out.push(0);
	return Uint8Array.from(out);
}

// Streaming COBS de-framer: push() any chunk of serial bytes; onFrame(frame) gets each
// de-framed packet, onError(ERR.*) each frame that is not valid COBS or is too long.
// Repeated 0x00 bytes (empty frames) are skipped; after an error the bytes up to the
// next 0x00 are discarded, as in packet.h.
export class Deframer {
	constructor(onFrame, onError = () => {}) {
		this.onFrame = onFrame;
		this.onError = onError;
		this.buf = new Uint8Array(MAX_PACKET);
		this.reset();
	}

	reset() {
		this.len = 0;
		this.left = 0;
		this.code = 0;
		this.error = null;
		this.started = false;
	}

	push(chunk) {
		for (const byte of chunk) {
			if (byte === 0) {
				if (this.started) {
					if (this.error) this.onError(this.error);
					else if (this.left !== 0) this.onError(ERR.COBS);
					else this.onFrame(this.buf.slice(0, this.len));
				}
				this.reset();
				continue;
			}
			this.started = true;
			if (this.error) continue;
			if (this.left === 0) {
				if (this.code !== 0 && this.code !== 0xff) {
					if (this.len >= MAX_PACKET) {
						this.error = ERR.OVERFLOW;
						continue;
					}
					this.buf[this.len++] = 0;
				}
				this.code = byte;
				this.left = byte - 1;
				continue;
			}
			if (this.len >= MAX_PACKET) {
				this.error = ERR.OVERFLOW;
				continue;
			}
			this.buf[this.len++] = byte;
			this.left--;
		}
	}
}

// Counts a packet stream the way `mocapi decode` does and hands each good pose to onPose.
// Feed it serial bytes (pushBytes) or whole datagrams (pushDatagram).
export class Receiver {
	constructor(onPose = () => {}) {
		this.onPose = onPose;
		this.stats = {
			packets: 0,
			crcErrors: 0,
			gaps: 0,
			missing: 0,
			outOfOrder: 0,
			unknownTypes: 0,
			unknownVersions: 0,
			malformed: 0,
		};
		this.prevSeq = null;
		this.deframer = new Deframer(
			(f) => this.pushDatagram(f),
			() => this.stats.malformed++,
		);
	}

	pushBytes(chunk) {
		this.deframer.push(chunk);
	}

	pushDatagram(bytes) {
		const r = parsePacket(bytes);
		const st = this.stats;
		switch (r.error) {
			case undefined:
				break;
			case ERR.CRC:
				st.crcErrors++;
				return;
			case ERR.TYPE:
				st.unknownTypes++;
				return;
			case ERR.VERSION:
				st.unknownVersions++;
				return;
			default:
				st.malformed++;
				return;
		}
		const p = r.pose;
		if (this.prevSeq !== null) {
			const step = (p.seq - this.prevSeq) >>> 0;
			if (step === 0 || step > 0x80000000) st.outOfOrder++;
			else if (step > 1) {
				st.gaps++;
				st.missing += step - 1;
			}
		}
		this.prevSeq = p.seq;
		st.packets++;
		this.onPose(p);
	}
}

// A joint's quaternion as numbers (w, x, y, z), components value / 16384.
export function jointQuat(j) {
	return [j.w / Q14_ONE, j.x / Q14_ONE, j.y / Q14_ONE, j.z / Q14_ONE];
}

// The row `mocapi decode` prints for a pose (poses CSV columns but M_err, then seq,state),
// without the newline: used by the tests to compare with the C++ decoder.
export function decodeRow(p) {
	const mk = new Array(MARKERS).fill(null);
	const jt = new Array(JOINTS).fill(null);
	for (const m of p.markers) mk[m.id] = m;
	for (const j of p.joints) jt[j.id] = j;
	const ok = (s) => (s === STATE.MEASURED || s === STATE.SINGLE_VIEW ? '1' : '0');
	const cells = [String(p.seq), p.tUs.toString()];
	let states = '';
	for (let m = 0; m < MARKERS; ++m) {
		const e = mk[m] || { x: 0, y: 0, z: 0, state: 0 };
		cells.push(String(e.x), String(e.y), String(e.z), ok(e.state));
		states += String(e.state);
	}
	for (let k = 0; k < JOINTS; ++k) {
		const e = jt[k] || { w: Q14_ONE, x: 0, y: 0, z: 0, state: 0 };
		for (const v of [e.w, e.x, e.y, e.z]) cells.push(q14Fixed6(v));
		cells.push(ok(e.state));
		states += String(e.state);
	}
	cells.push(String(p.seq), states);
	return cells.join(',');
}

// v / 16384 to 6 decimals, rounded half away from zero in exact integer arithmetic
// (v * 10^6 / 2^14), as the C++ decoder's appendFixed prints it.
export function q14Fixed6(v) {
	const neg = v < 0;
	const a = Math.abs(v) * 1000000;
	let q = Math.floor(a / 16384);
	if ((a % 16384) * 2 >= 16384) q++;
	const ip = Math.floor(q / 1000000);
	const fp = String(q % 1000000).padStart(6, '0');
	return (neg && q !== 0 ? '-' : '') + ip + '.' + fp;
}
