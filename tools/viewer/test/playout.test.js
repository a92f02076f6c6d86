// Keyframe playout (src/playout.js): slerp, the fixed delay, late packets, held frames.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { slerp, Playout } from '../src/playout.js';

const rz = (deg) => [Math.cos((deg * Math.PI) / 360), 0, 0, Math.sin((deg * Math.PI) / 360)];
const angle = (q) => (2 * Math.atan2(Math.hypot(q[1], q[2], q[3]), q[0]) * 180) / Math.PI;
const frame = (t, deg) => ({ t, joints: [rz(deg), rz(0), rz(0), rz(0)], states: [1, 1, 1, 1], markers: Array(6).fill([0, 0, 0]), markerStates: Array(6).fill(1) });

test('slerp turns at constant rate, the short way', () => {
	for (const f of [0, 0.25, 0.5, 0.75, 1]) assert.ok(Math.abs(angle(slerp(rz(10), rz(90), f)) - (10 + 80 * f)) < 1e-9);
	const neg = rz(90).map((v) => -v); // the same rotation as rz(90)
	assert.ok(Math.abs(angle(slerp(rz(10), neg, 0.5)) - 50) < 1e-9);
});

test('display time trails the newest packet by the delay and interpolates', () => {
	const p = new Playout(100000);
	// 30 fps packets, each arriving 5 ms after its capture time (receiver clock +1 s).
	for (let k = 0; k < 10; ++k) p.push(frame(k * 33333, k * 3), 1e6 + k * 33333 + 5000);
	// At receiver time of packet 9's arrival, display time is 9 x 33333 - 100 ms.
	const s = p.sample(1e6 + 9 * 33333 + 5000);
	const t = 9 * 33333 - 100000;
	assert.equal(s.t, t);
	assert.ok(s.f > 0 && s.f < 1);
	assert.ok(Math.abs(angle(s.joints[0]) - (t / 33333) * 3) < 1e-6);
	assert.equal(p.interpolatedFrames, 1);
});

test('a packet late by less than the delay still interpolates; past the newest it holds', () => {
	const p = new Playout(100000);
	p.push(frame(0, 0), 1000);
	p.push(frame(33333, 10), 1000 + 33333 + 60000); // 60 ms late: transit offset stays 1000
	const s = p.sample(1000 + 100000 + 16667);
	// (The offset crept by 33 us, 0.1 % of the interval: 0.01 deg here.)
	assert.ok(Math.abs(angle(s.joints[0]) - (16667 / 33333) * 10) < 0.02);
	const h = p.sample(1000 + 100000 + 50000);
	assert.equal(h.f, 1);
	assert.ok(Math.abs(angle(h.joints[0]) - 10) < 1e-9);
	assert.equal(p.heldFrames, 1);
});

test('a stream that restarts (t jumps back) starts a new timeline', () => {
	const p = new Playout(0);
	p.push(frame(5e6, 0), 5e6);
	p.push(frame(0, 20), 6e6);
	assert.equal(p.frames.length, 1);
	assert.ok(Math.abs(angle(p.sample(6e6).joints[0]) - 20) < 1e-9);
});

test('a receiver clock running fast does not carry the display past the packets', () => {
	const p = new Playout(100000);
	// 60 fps for 10 minutes; the receiver's clock runs 300 ppm fast; 0..8 ms of jitter.
	let behind = 0;
	for (let k = 0; k < 36000; ++k) {
		const t = k * 16667;
		const arrival = t * 1.0003 + ((k * 7919) % 8000) + 5e6;
		p.push(frame(t, 0), arrival);
		if (k === 35999) behind = t - p.sample(arrival).t; // newest keyframe to display time
	}
	// Without the creep the display would run 300 ppm x 600 s = 180 ms ahead of where the
	// delay puts it, past the newest packet; with it, it stays about the delay behind.
	assert.ok(behind > 100000 - 20000 && behind < 100000 + 10000, `behind ${behind} us`);
});
