// End-to-end check of the viewer in headless Chromium (ctest viewer_headless):
//   mocapi bridge --udp 0 --http 0        serves the page, forwards UDP to WebSocket viewers
//   a second, stalled WebSocket client    connects and never reads
//   Chromium                              loads the page from the bridge
//   mocapi replay TAKE --udp ...          sends the take's packets in real time
// then checks that every packet reached the page (overlay counters, no gaps, no CRC
// errors), that the last pose shown is the take's last pose (poses CSV), that display
// frames fell between keyframes (interpolation), that the hand's tint is drawn where the
// hand projects, that no console errors occurred, and that a burst the stalled client
// cannot take is dropped for it while the page still gets the newest packet.
// Then a second page replays the replay's --capture file (?replay=URL, fetched from a plain
// HTTP server on another port): every packet of the capture reaches it, no CRC errors, its
// last pose is the poses CSV's.
//
// Usage: node headless.mjs --mocapi BIN --take DIR --chromium PATH --out DIR
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { readFileSync, mkdirSync } from 'node:fs';
import dgram from 'node:dgram';
import http from 'node:http';
import net from 'node:net';
import path from 'node:path';
import assert from 'node:assert/strict';

import { crc16, Receiver } from '../src/protocol.js';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const require = createRequire(process.env.MOCAPI_NODE_MODULES ? path.join(process.env.MOCAPI_NODE_MODULES, 'x.js') : import.meta.url);
const puppeteer = require('puppeteer-core');
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
mkdirSync(args.out, { recursive: true });
const children = [];
const fail = (msg) => {
	for (const c of children) c.kill('SIGTERM');
	console.error('viewer_headless: FAIL: ' + msg);
	process.exit(1);
};
process.on('unhandledRejection', (e) => fail(e && e.stack ? e.stack : String(e)));
process.on('uncaughtException', (e) => fail(e && e.stack ? e.stack : String(e)));
// Whatever ends this script (a failed assertion included) ends the programs it started.
process.on('exit', () => children.forEach((c) => c.exitCode === null && c.kill('SIGTERM')));

async function waitFor(what, fn, ms = 15000) {
	const end = Date.now() + ms;
	for (;;) {
		const v = await fn();
		if (v) return v;
		if (Date.now() > end) fail('timed out waiting for ' + what);
		await sleep(50);
	}
}

// ---- the bridge ----
const bridge = spawn(args.mocapi, ['bridge', '--udp', '127.0.0.1:0', '--http', '0'], { stdio: ['ignore', 'ignore', 'pipe'] });
children.push(bridge);
let bridgeLog = '';
bridge.stderr.on('data', (d) => (bridgeLog += d));
const m = await waitFor('the bridge to listen', () => bridgeLog.match(/udp (\d+) -> http:\/\/127\.0\.0\.1:(\d+)\//));
const udpPort = Number(m[1]);
const httpPort = Number(m[2]);
console.log(`bridge: udp ${udpPort}, http ${httpPort}`);

// ---- a stalled viewer: handshake, then never read ----
const stalled = net.connect(httpPort, '127.0.0.1');
await new Promise((r) => stalled.once('connect', r));
stalled.write(`GET /ws HTTP/1.1\r\nHost: 127.0.0.1:${httpPort}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
	'Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n');
const hello = await new Promise((r) => stalled.once('data', (d) => r(String(d))));
assert.match(hello, /^HTTP\/1\.1 101/, 'the stalled client is upgraded');
stalled.pause();

// ---- the page ----
const browser = await puppeteer.launch({
	executablePath: args.chromium,
	headless: true,
	args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox'],
});
const consoleErrors = [];
const page = await browser.newPage();
page.on('console', (msg) => msg.type() === 'error' && consoleErrors.push(msg.text()));
page.on('pageerror', (e) => consoleErrors.push(e.message));
await page.setViewport({ width: 800, height: 600 });
await page.goto(`http://127.0.0.1:${httpPort}/`);
await waitFor('the page to connect (bridge: 2 viewers)', () =>
	page.evaluate(() => window.mocapiViewer && window.mocapiViewer.bridge && window.mocapiViewer.bridge.clients === 2));

// ---- replay the take in real time; sample the display while it plays ----
const csvPath = path.join(args.out, 'poses.csv');
const capturePath = path.join(args.out, 'capture.bin');
const replay = spawn(args.mocapi, ['replay', args.take, '--udp', `127.0.0.1:${udpPort}`, '--csv', csvPath, '--capture', capturePath, '--no-progress'], { stdio: ['ignore', 'ignore', 'inherit'] });
children.push(replay);
const replayDone = new Promise((r) => replay.on('exit', (code) => r(code)));
const samples = [];
let exited = null;
replayDone.then((c) => (exited = c));
while (exited === null) {
	samples.push(await page.evaluate(() => JSON.parse(JSON.stringify(window.mocapiViewer.shown))));
	await sleep(20);
}
assert.equal(exited, 0, 'mocapi replay succeeded');
await sleep(600); // the playout delay and the last frames

// ---- what the page saw vs. the take ----
const csv = readFileSync(csvPath, 'utf8').trim().split('\n');
const head = csv[0].split(',');
const rows = csv.slice(1).map((l) => l.split(','));
const col = (name) => head.indexOf(name);
const st = await page.evaluate(() => ({ ...window.mocapiViewer, projectHand: undefined, stats: { ...window.mocapiViewer.stats } }));
const overlay = await page.$eval('#overlay', (e) => e.textContent);
console.log(overlay);
assert.equal(st.stats.packets, rows.length, 'every packet of the take reached the page');
assert.equal(st.stats.gaps, 0);
assert.equal(st.stats.crcErrors, 0);
assert.equal(st.stats.malformed, 0);
assert.match(overlay, new RegExp(`packets  ${rows.length} `), 'overlay packet count');
assert.match(overlay, /gaps     0 \(0 lost\)/, 'overlay gaps');
assert.match(overlay, /CRC err  0 /, 'overlay CRC errors');
const last = rows[rows.length - 1];
const joints = ['l_upper', 'l_fore', 'r_upper', 'r_fore'];
// The last packet and the pose shown (held on the last keyframe once the stream has ended)
// against the CSV's last row, to Q14 rounding.
function expectLastPose(v, what) {
	for (let k = 0; k < 4; ++k) {
		const want = ['w', 'x', 'y', 'z'].map((c) => Number(last[col(`${joints[k]}_${c}`)]));
		for (let i = 0; i < 4; ++i) {
			assert.ok(Math.abs(v.lastPose.joints[k][i] - want[i]) <= 1 / 32768 + 1e-6, `${what}: last packet ${joints[k]} matches the CSV`);
			assert.ok(Math.abs(v.shown.joints[k][i] - want[i]) <= 1 / 32768 + 1e-6, `${what}: shown ${joints[k]} matches the CSV`);
		}
	}
}
expectLastPose(st, 'bridge');

// Interpolation: samples strictly between two keyframes, with rotations between theirs.
const between = samples.filter((s) => s && s.f > 0.05 && s.f < 0.95 && s.keyframes[0] !== s.keyframes[1]);
console.log(`display: ${st.renderedFrames} frames, ${st.interpolatedFrames} between keyframes; ${between.length} of ${samples.length} samples mid-interval`);
// (Headless software GL on a loaded machine draws 20-60 frames a second over the take's 3 s:
// at least 15 must fall between keyframes.)
assert.ok(st.interpolatedFrames >= 15, `display frames between keyframes: ${st.interpolatedFrames}`);
assert.ok(between.length >= 10, `sampled mid-interval display frames: ${between.length}`);

// The hand's tint where the hand projects (left hand: its marker state's colour).
const tint = await page.evaluate(() => {
	const v = window.mocapiViewer;
	const c = document.getElementById('view');
	const g = document.createElement('canvas');
	g.width = c.width;
	g.height = c.height;
	const x2 = g.getContext('2d');
	x2.drawImage(c, 0, 0);
	const out = [];
	for (const side of [0, 1]) {
		const [x, y] = v.projectHand(side);
		const px = x2.getImageData(Math.round((x * c.width) / c.clientWidth), Math.round((y * c.height) / c.clientHeight), 1, 1).data;
		out.push({ side, x, y, px: [px[0], px[1], px[2]], want: v.tint[v.shown.markerStates[side * 3 + 2]] });
	}
	return out;
});
for (const t of tint) {
	const want = [(t.want >> 16) & 255, (t.want >> 8) & 255, t.want & 255];
	// Lit and shaded, so compare chromaticity: each channel over the brightest one.
	const chroma = (c) => c.map((v) => v / Math.max(1, ...c));
	console.log(`hand ${t.side} at (${t.x.toFixed(0)}, ${t.y.toFixed(0)}): pixel ${t.px} tint ${want}`);
	const a = chroma(t.px);
	const b = chroma(want);
	for (let i = 0; i < 3; ++i) assert.ok(Math.abs(a[i] - b[i]) < 0.15, `hand ${t.side}'s pixel has its state's tint`);
}
await page.screenshot({ path: path.join(args.out, 'viewer.png') });

// ---- a burst the stalled client cannot take; the page still gets the newest packet ----
const sock = dgram.createSocket('udp4');
const junk = Buffer.alloc(500, 0x55);
for (let i = 0; i < 6000; ++i) {
	sock.send(junk, udpPort, '127.0.0.1');
	if (i % 200 === 0) await sleep(2);
}
await sleep(300);
// Stamped like the live board stamps its packets: CLOCK_MONOTONIC (node's hrtime), so the
// page can show the end-to-end latency against the bridge's clock.
const lastPkt = Buffer.from(makePacket(123456, process.hrtime.bigint() / 1000n));
sock.send(lastPkt, udpPort, '127.0.0.1');
await waitFor('the newest packet after the burst', () => page.evaluate(() => window.mocapiViewer.lastSeq === 123456), 5000);
const latency = await page.evaluate(() => window.mocapiViewer.latencyMs);
console.log(`end-to-end latency of a CLOCK_MONOTONIC-stamped packet: ${latency} ms`);
assert.ok(latency !== null && latency > -20 && latency < 1000, `latency ${latency} ms`);
const status = await waitFor('a bridge status after the burst', async () => {
	const b = await page.evaluate(() => window.mocapiViewer.bridge);
	return b.frames > rows.length + 100 ? b : null;
}, 5000);
console.log('bridge status: ' + JSON.stringify(status));
assert.ok(status.dropped > 0, 'the stalled viewer lost old messages');
sock.close();
assert.deepEqual(consoleErrors, [], 'no console errors');

// ---- a second page replays the capture file (?replay=URL) ----
const capture = readFileSync(capturePath);
const counted = new Receiver();
counted.pushBytes(new Uint8Array(capture));
assert.equal(counted.stats.packets, rows.length, 'the capture holds one packet per CSV row');
assert.equal(counted.stats.crcErrors + counted.stats.malformed, 0, 'the capture decodes cleanly');
const files = http.createServer((req, res) => {
	if (req.url !== '/capture.bin') {
		res.writeHead(404).end();
		return;
	}
	res.writeHead(200, { 'Content-Type': 'application/octet-stream', 'Access-Control-Allow-Origin': '*' });
	res.end(capture);
});
await new Promise((r) => files.listen(0, '127.0.0.1', r));
const replayUrl = `http://127.0.0.1:${files.address().port}/capture.bin`;
const replayErrors = [];
const rpage = await browser.newPage();
rpage.on('console', (msg) => msg.type() === 'error' && replayErrors.push(msg.text()));
rpage.on('pageerror', (e) => replayErrors.push(e.message));
await rpage.setViewport({ width: 800, height: 600 });
await rpage.goto(`http://127.0.0.1:${httpPort}/?replay=${encodeURIComponent(replayUrl)}`);
await waitFor('the page to play the capture to its end', () => rpage.evaluate(() => window.mocapiViewer && window.mocapiViewer.replayDone));
await sleep(600); // the playout delay and the last frames
const rs = await rpage.evaluate(() => ({ ...window.mocapiViewer, projectHand: undefined, stats: { ...window.mocapiViewer.stats } }));
const roverlay = await rpage.$eval('#overlay', (e) => e.textContent);
console.log(`replay page (${rs.source}):\n${roverlay}`);
assert.deepEqual(rs.errors, [], 'the replay page reports no errors');
assert.equal(rs.stats.packets, counted.stats.packets, 'every packet of the capture reached the replay page');
assert.equal(rs.stats.crcErrors, 0);
assert.equal(rs.stats.gaps, 0);
assert.equal(rs.stats.malformed, 0);
assert.match(roverlay, new RegExp(`packets  ${counted.stats.packets} `), 'replay overlay packet count');
assert.match(roverlay, /CRC err  0 /, 'replay overlay CRC errors');
expectLastPose(rs, 'replay');
assert.deepEqual(replayErrors, [], 'no console errors on the replay page');
await rpage.close();
files.close();

await browser.close();
stalled.destroy();
bridge.kill('SIGTERM');
await new Promise((r) => bridge.on('exit', r));
console.log(bridgeLog.trim());
console.log('viewer_headless: OK');

// A valid pose packet with sequence number seq and time tUs (identity joints, missing markers).
function makePacket(seq, tUs) {
	const p = new Uint8Array(110);
	const dv = new DataView(p.buffer);
	p.set([0x4d, 0x43, 1, 1]);
	dv.setUint32(4, seq, true);
	dv.setBigUint64(8, tUs, true);
	p[18] = 4;
	p[19] = 6;
	for (let k = 0; k < 4; ++k) {
		p[20 + k * 10] = k;
		dv.setInt16(22 + k * 10, 16384, true);
	}
	for (let i = 0; i < 6; ++i) p[60 + i * 8] = i;
	dv.setUint16(108, crc16(p, 0, 108), true);
	return p;
}
