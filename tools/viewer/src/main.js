// The avatar display: torso, head and two segments per arm posed from the joint rotations
// of mocapi pose packets (firmware/PROTOCOL.md), interpolated at the display's frame rate
// (playout.js), each part tinted by its state, with an overlay of the stream's health.
//
// Inputs (URL parameters):
//   ?replay=URL      a recorded serial byte stream (`mocapi replay/decode --capture`),
//                    played at its packets' timestamps (&loop=1 repeats it)
//   ?ws=URL          a WebSocket sending one raw packet per binary message (`mocapi bridge`);
//                    served by the bridge over http, the page connects to its /ws by itself
//   Web Serial       the "serial" button (Chromium): the board's line, COBS-framed
// Body model: ?rest=x,y,z (the take's [body] rest, default 0,-1,0), ?left=+x|-x (default
// +x), ?delay=MS playout delay (default 100).
// State for tests and tools: window.mocapiViewer (see `state` below).
import * as THREE from 'three';

import { Receiver, jointQuat, STATE, STATE_NAMES, JOINT_NAMES } from './protocol.js';
import { Playout, DEFAULT_DELAY_US } from './playout.js';

const params = new URLSearchParams(location.search);
const nowUs = () => performance.now() * 1000;

function vec3Param(name, dflt) {
	const v = (params.get(name) || dflt).split(',').map(Number);
	return v.length === 3 && v.every(Number.isFinite) && Math.hypot(...v) > 0 ? v : dflt.split(',').map(Number);
}
const rest = new THREE.Vector3(...vec3Param('rest', '0,-1,0')).normalize();
const leftSign = params.get('left') === '-x' ? -1 : 1;
const delayMs = Number(params.get('delay'));
const playout = new Playout(Number.isFinite(delayMs) && delayMs >= 0 && params.has('delay') ? delayMs * 1000 : DEFAULT_DELAY_US);

// Tints: measured green, single view amber, predicted blue, missing grey.
export const TINT = { [STATE.MEASURED]: 0x2ecc40, [STATE.SINGLE_VIEW]: 0xffb000, [STATE.PREDICTED]: 0x3d7dff, [STATE.MISSING]: 0x808080 };

// ---- scene ----
const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1b1f24);
const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 50);
// The viewer stands in front of the actor (world +z, where the cameras are) looking back.
camera.position.set(0, -0.05, 2.6);
camera.lookAt(0, -0.12, 0);
scene.add(new THREE.HemisphereLight(0xffffff, 0x303030, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, 2, 3);
scene.add(sun);

const skin = new THREE.MeshStandardMaterial({ color: 0xc8b8a8, roughness: 0.8 });
// Body in metres, shoulder centre at the origin; arm lengths follow the measured markers.
const SHOULDER_HALF = 0.19;
const lengths = { upper: [0.3, 0.3], fore: [0.28, 0.28] }; // [left, right]
const torso = new THREE.Mesh(new THREE.BoxGeometry(0.34, 0.55, 0.18), skin);
torso.position.set(0, -0.3, 0);
scene.add(torso);
const head = new THREE.Mesh(new THREE.SphereGeometry(0.11, 24, 16), skin);
head.position.set(0, 0.2, 0);
scene.add(head);

function segment(radius) {
	// A cylinder from the group's origin along the rest direction, unit length (scaled).
	const g = new THREE.Group();
	const mat = new THREE.MeshStandardMaterial({ color: TINT[STATE.MISSING], roughness: 0.6 });
	const geo = new THREE.CylinderGeometry(radius, radius, 1, 16);
	geo.translate(0, 0.5, 0);
	const mesh = new THREE.Mesh(geo, mat);
	mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), rest);
	g.add(mesh);
	return { g, mesh, mat };
}
function ball(radius) {
	const mat = new THREE.MeshStandardMaterial({ color: TINT[STATE.MISSING], roughness: 0.5 });
	return { mesh: new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12), mat), mat };
}

// arms[0] left, arms[1] right: upper group at the shoulder turned by q_upper; fore group at
// the elbow (rest * upper length in the upper arm's frame) turned by q_fore (relative).
const arms = [0, 1].map((side) => {
	const x = (side === 0 ? 1 : -1) * leftSign * SHOULDER_HALF;
	const upper = segment(0.04);
	upper.g.position.set(x, 0, 0);
	const fore = segment(0.033);
	upper.g.add(fore.g);
	const shoulder = ball(0.05);
	shoulder.mesh.position.set(x, 0, 0);
	const elbow = ball(0.045);
	upper.g.add(elbow.mesh);
	const hand = ball(0.06);
	fore.g.add(hand.mesh);
	scene.add(shoulder.mesh);
	scene.add(upper.g);
	return { upper, fore, shoulder, elbow, hand };
});

function layoutArms() {
	for (let s = 0; s < 2; ++s) {
		const a = arms[s];
		a.upper.mesh.scale.set(1, lengths.upper[s], 1);
		a.fore.mesh.scale.set(1, lengths.fore[s], 1);
		a.fore.g.position.copy(rest).multiplyScalar(lengths.upper[s]);
		a.elbow.mesh.position.copy(rest).multiplyScalar(lengths.upper[s]);
		a.hand.mesh.position.copy(rest).multiplyScalar(lengths.fore[s]);
	}
}
layoutArms();

// ---- stream state ----
const state = {
	ready: false,
	source: 'none',
	stats: null,          // the Receiver's counters (packets, crcErrors, gaps, missing, ...)
	rateHz: 0,            // packets in the last second
	latencyMs: null,      // end-to-end: bridge clock at arrival minus the packet's t_us
	jitterMs: null,       // arrival - t_us above its minimum, mean of the last second
	lastSeq: null,
	lastPose: null,       // the newest decoded packet: { seq, tUs, joints: [[w,x,y,z]], states }
	shown: null,          // what is drawn: { t, f, joints, states, markerStates }
	renderedFrames: 0,
	interpolatedFrames: 0,
	bridge: null,         // the bridge's last status message
	errors: [],
	replayDone: false,
};
window.mocapiViewer = state;

const arrivals = []; // [arrival µs, arrival - t_us]
let bridgeOffsetUs = null; // receiver µs - bridge monotonic µs

const receiver = new Receiver((p) => {
	const arrival = nowUs();
	const t = Number(p.tUs);
	const joints = [];
	const states = [];
	for (let k = 0; k < 4; ++k) {
		joints.push([1, 0, 0, 0]);
		states.push(STATE.MISSING);
	}
	for (const j of p.joints) {
		joints[j.id] = jointQuat(j);
		states[j.id] = j.state;
	}
	const markers = [];
	const markerStates = [];
	for (let m = 0; m < 6; ++m) {
		markers.push([0, 0, 0]);
		markerStates.push(STATE.MISSING);
	}
	for (const m of p.markers) {
		markers[m.id] = [m.x / 1000, m.y / 1000, m.z / 1000];
		markerStates[m.id] = m.state;
	}
	learnLengths(markers, markerStates);
	playout.push({ t, joints, states, markers, markerStates }, arrival);
	arrivals.push([arrival, arrival - t]);
	state.lastSeq = p.seq;
	state.lastPose = { seq: p.seq, tUs: t, joints, states, markerStates };
	if (bridgeOffsetUs !== null) {
		const lat = (arrival - bridgeOffsetUs - t) / 1000;
		// Meaningful only when t_us is the bridge host's CLOCK_MONOTONIC (the live board).
		state.latencyMs = lat > -1000 && lat < 60000 ? lat : null;
	}
});
state.stats = receiver.stats;

// Bone lengths from measured markers: an exponential mean of both-ends-measured frames.
function learnLengths(mk, ms) {
	const d = (a, b) => Math.hypot(mk[a][0] - mk[b][0], mk[a][1] - mk[b][1], mk[a][2] - mk[b][2]);
	const measured = (i) => ms[i] === STATE.MEASURED;
	let changed = false;
	for (let s = 0; s < 2; ++s) {
		const o = s * 3;
		for (const [key, a, b] of [['upper', o, o + 1], ['fore', o + 1, o + 2]]) {
			if (!measured(a) || !measured(b)) continue;
			const l = d(a, b);
			if (l < 0.1 || l > 0.6) continue;
			lengths[key][s] += 0.05 * (l - lengths[key][s]);
			changed = true;
		}
	}
	if (changed) layoutArms();
}

// ---- inputs ----
function setSource(s) {
	state.source = s;
}

async function startReplay(url) {
	setSource('replay ' + url);
	let bytes;
	try {
		const r = await fetch(url);
		if (!r.ok) throw new Error('HTTP ' + r.status);
		bytes = new Uint8Array(await r.arrayBuffer());
	} catch (e) {
		state.errors.push('replay: ' + e.message);
		return;
	}
	// Split the capture into its packets first, then feed them at their timestamps.
	const packets = [];
	const splitter = new Receiver((p) => packets.push(p));
	const frames = [];
	splitter.deframer.onFrame = (f) => frames.push(f);
	splitter.pushBytes(bytes);
	const times = frames.map((f) => {
		const dv = new DataView(f.buffer, f.byteOffset, f.length);
		return f.length >= 16 ? Number(dv.getBigUint64(8, true)) : null;
	});
	const loop = params.get('loop') === '1';
	let i = 0;
	let t0 = null;
	let start = nowUs();
	const tick = () => {
		const el = nowUs() - start;
		while (i < frames.length) {
			const t = times[i];
			if (t !== null && t0 === null) t0 = t;
			if (t !== null && t - t0 > el) break;
			receiver.pushDatagram(frames[i]);
			i++;
		}
		if (i < frames.length) setTimeout(tick, 4);
		else if (loop) {
			i = 0;
			t0 = null;
			start = nowUs() + 200000;
			setTimeout(tick, 200);
		} else state.replayDone = true;
	};
	tick();
}

function startWebSocket(url) {
	setSource('websocket ' + url);
	const ws = new WebSocket(url);
	ws.binaryType = 'arraybuffer';
	ws.onmessage = (ev) => {
		if (typeof ev.data === 'string') {
			try {
				const m = JSON.parse(ev.data);
				state.bridge = m;
				if (typeof m.mono_us === 'number') {
					const off = nowUs() - m.mono_us;
					if (bridgeOffsetUs === null || off < bridgeOffsetUs) bridgeOffsetUs = off;
				}
			} catch (e) {
				state.errors.push('bridge message: ' + e.message);
			}
			return;
		}
		receiver.pushDatagram(new Uint8Array(ev.data));
	};
	ws.onclose = () => {
		state.source = 'websocket closed; retrying';
		setTimeout(() => startWebSocket(url), 1000);
	};
}

async function startSerial() {
	if (!('serial' in navigator)) {
		state.errors.push('Web Serial is not available in this browser (Chromium has it)');
		return;
	}
	const baud = Number(document.getElementById('baud').value) || 921600;
	const port = await navigator.serial.requestPort();
	await port.open({ baudRate: baud });
	setSource('serial @' + baud);
	const reader = port.readable.getReader();
	for (;;) {
		const { value, done } = await reader.read();
		if (done) break;
		receiver.pushBytes(value);
	}
}

document.getElementById('serial').onclick = () => startSerial().catch((e) => state.errors.push('serial: ' + e.message));

if (params.has('replay')) startReplay(params.get('replay'));
else if (params.has('ws')) startWebSocket(params.get('ws'));
else if (location.protocol.startsWith('http')) startWebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws');

// ---- drawing ----
const tmpQ = new THREE.Quaternion();
function pose(shown) {
	for (let s = 0; s < 2; ++s) {
		const a = arms[s];
		const qu = shown.joints[s * 2];
		const qf = shown.joints[s * 2 + 1];
		a.upper.g.quaternion.copy(tmpQ.set(qu[1], qu[2], qu[3], qu[0]));
		a.fore.g.quaternion.copy(tmpQ.set(qf[1], qf[2], qf[3], qf[0]));
		a.upper.mat.color.setHex(TINT[shown.states[s * 2]]);
		a.fore.mat.color.setHex(TINT[shown.states[s * 2 + 1]]);
		const ms = shown.markerStates;
		a.shoulder.mat.color.setHex(TINT[ms[s * 3]]);
		a.elbow.mat.color.setHex(TINT[ms[s * 3 + 1]]);
		a.hand.mat.color.setHex(TINT[ms[s * 3 + 2]]);
	}
}

// Where a hand is drawn, in canvas pixels (for tests: the tint must be there).
function projectHand(side) {
	const v = new THREE.Vector3();
	arms[side].hand.mesh.getWorldPosition(v);
	v.project(camera);
	return [((v.x + 1) / 2) * canvas.clientWidth, ((1 - v.y) / 2) * canvas.clientHeight];
}
state.projectHand = projectHand;
state.tint = TINT;

const overlay = document.getElementById('overlay');
function updateOverlay() {
	const now = nowUs();
	while (arrivals.length && arrivals[0][0] < now - 1e6) arrivals.shift();
	state.rateHz = arrivals.length;
	if (arrivals.length) {
		const minT = Math.min(...arrivals.map((a) => a[1]));
		state.jitterMs = arrivals.reduce((s, a) => s + a[1] - minT, 0) / arrivals.length / 1000;
	}
	const st = receiver.stats;
	const lat = state.latencyMs === null ? 'n/a' : state.latencyMs.toFixed(1) + ' ms';
	const sh = state.shown;
	const lines = [
		`source   ${state.source}`,
		`packets  ${st.packets}   rate ${state.rateHz} /s   seq ${state.lastSeq ?? '-'}`,
		`gaps     ${st.gaps} (${st.missing} lost)   out of order ${st.outOfOrder}`,
		`CRC err  ${st.crcErrors}   malformed ${st.malformed}   other type/version ${st.unknownTypes}/${st.unknownVersions}`,
		`latency  ${lat} end to end   jitter ${state.jitterMs === null ? 'n/a' : state.jitterMs.toFixed(1) + ' ms'}   playout ${(playout.delayUs / 1000).toFixed(0)} ms`,
		sh ? JOINT_NAMES.map((n, k) => `${n} ${STATE_NAMES[sh.states[k]]}`).join('  ') : 'waiting for packets',
	];
	overlay.textContent = lines.join('\n');
}

function resize() {
	const w = canvas.clientWidth;
	const h = canvas.clientHeight;
	if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
		renderer.setSize(w, h, false);
		camera.aspect = w / h;
		camera.updateProjectionMatrix();
	}
}

let lastOverlay = 0;
function frame() {
	resize();
	const shown = playout.sample(nowUs());
	if (shown) {
		pose(shown);
		state.shown = { t: shown.t, f: shown.f, joints: shown.joints, states: shown.states, markerStates: shown.markerStates, keyframes: [shown.a.t, shown.b.t] };
	}
	renderer.render(scene, camera);
	state.renderedFrames++;
	state.interpolatedFrames = playout.interpolatedFrames;
	if (performance.now() - lastOverlay > 100) {
		updateOverlay();
		lastOverlay = performance.now();
	}
	requestAnimationFrame(frame);
}
state.ready = true;
requestAnimationFrame(frame);
