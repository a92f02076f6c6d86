// `mocapi bridge --serial` on a pseudo-terminal (ctest viewer_bridge_serial): a capture
// file's bytes written into the line, in small chunks, come out of /ws as one binary message
// per packet, each the raw (COBS-decoded) packet, to two WebSocket clients at once.
// Usage: node bridge_serial.mjs MOCAPI PYTHON3 CAPTURE
import { spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import net from 'node:net';
import assert from 'node:assert/strict';

import { Deframer } from '../src/protocol.js';

const [mocapi, python, capture] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const children = [];
const fail = (m) => {
	for (const c of children) c.kill('SIGTERM');
	console.error('bridge_serial: FAIL: ' + m);
	process.exit(1);
};
process.on('unhandledRejection', (e) => fail(e && e.stack ? e.stack : String(e)));
process.on('uncaughtException', (e) => fail(e && e.stack ? e.stack : String(e)));
// Whatever ends this script (a failed assertion included) ends the programs it started.
process.on('exit', () => children.forEach((c) => c.exitCode === null && c.kill('SIGTERM')));
async function waitFor(what, fn, ms = 10000) {
	const end = Date.now() + ms;
	for (;;) {
		const v = fn();
		if (v) return v;
		if (Date.now() > end) fail('timed out waiting for ' + what);
		await sleep(20);
	}
}

// The line: a pty pair held by python; it writes the capture into the master on "go".
const pyCode = `
import os, pty, sys, time
m, s = pty.openpty()
print(os.ttyname(s), flush=True)
sys.stdin.readline()
data = open(sys.argv[1], 'rb').read()
for i in range(0, len(data), 61):
    os.write(m, data[i:i + 61])
    time.sleep(0.001)
print('written', flush=True)
sys.stdin.readline()
`;
const line = spawn(python, ['-c', pyCode, capture], { stdio: ['pipe', 'pipe', 'inherit'] });
children.push(line);
let lineOut = '';
line.stdout.on('data', (d) => (lineOut += d));
const tty = (await waitFor('the pty', () => lineOut.match(/^(\/dev\/\S+)\n/)))[1];

const bridge = spawn(mocapi, ['bridge', '--serial', tty + '@115200', '--http', '0'], { stdio: ['ignore', 'ignore', 'pipe'] });
children.push(bridge);
let log = '';
bridge.stderr.on('data', (d) => (log += d));
const port = Number((await waitFor('the bridge', () => log.match(/http:\/\/127\.0\.0\.1:(\d+)\//)))[1]);

// A minimal WebSocket client: the handshake, then the server's unmasked frames.
async function client() {
	const sock = net.connect(port, '127.0.0.1');
	await new Promise((r) => sock.once('connect', r));
	sock.write(`GET /ws HTTP/1.1\r\nHost: 127.0.0.1:${port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
		'Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n');
	const c = { binary: [], text: [], buf: Buffer.alloc(0), upgraded: false };
	sock.on('data', (d) => {
		c.buf = Buffer.concat([c.buf, d]);
		if (!c.upgraded) {
			const e = c.buf.indexOf('\r\n\r\n');
			if (e < 0) return;
			assert.match(String(c.buf.subarray(0, e)), /^HTTP\/1\.1 101/);
			c.upgraded = true;
			c.buf = c.buf.subarray(e + 4);
		}
		for (;;) {
			if (c.buf.length < 2) return;
			let len = c.buf[1] & 0x7f;
			let off = 2;
			if (len === 126) {
				if (c.buf.length < 4) return;
				len = c.buf.readUInt16BE(2);
				off = 4;
			}
			if (c.buf.length < off + len) return;
			const op = c.buf[0] & 0x0f;
			const payload = c.buf.subarray(off, off + len);
			if (op === 2) c.binary.push(Uint8Array.from(payload));
			else if (op === 1) c.text.push(String(payload));
			c.buf = c.buf.subarray(off + len);
		}
	});
	c.sock = sock;
	return c;
}
const a = await client();
const b = await client();
await waitFor('both clients counted by the bridge', () => a.text.some((t) => JSON.parse(t).clients === 2), 5000);
line.stdin.write('go\n');
await waitFor('the line written', () => lineOut.includes('written'));

const want = [];
new Deframer((f) => want.push(f)).push(readFileSync(capture));
await waitFor(`${want.length} packets at both clients`, () => a.binary.length >= want.length && b.binary.length >= want.length, 10000);
for (const c of [a, b]) {
	assert.equal(c.binary.length, want.length);
	for (let i = 0; i < want.length; ++i) assert.deepEqual(c.binary[i], want[i], 'packet ' + i);
}
await sleep(1100);
const st = JSON.parse(a.text[a.text.length - 1]);
assert.equal(st.frames, want.length);
assert.equal(st.bad_frames, 0);
a.sock.destroy();
b.sock.destroy();
bridge.kill('SIGTERM');
await new Promise((r) => bridge.on('exit', r));
line.stdin.write('quit\n');
console.log(log.trim());
console.log(`bridge_serial: ${want.length} packets to 2 clients, byte for byte; OK`);
