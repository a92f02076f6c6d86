// Keyframe playout: poses arrive at the sender's rate with network jitter; the display
// shows, at its own frame rate, the pose the sender had `delayUs` before the newest
// arrival could be expected, slerping between the two keyframes around that time. A
// packet arriving up to delayUs late still lands before it is needed and interpolates.
//
// Clocks: each keyframe carries the sender's t_us. The receiver's clock (performance.now()
// in µs) runs from another origin and, on another machine, at a slightly different rate;
// offset tracks the least-delayed packet's transit (arrival - t_us): it drops to any smaller
// transit at once and otherwise creeps up by DRIFT of the sender time elapsed, so a receiver
// clock running fast by up to 1000 ppm (crystals are within 100) cannot carry the display
// past the newest packet (which would hold frames instead of interpolating). Display time in the sender's clock is now - offset - delayUs. No dependencies
// (tested in node).

export const DEFAULT_DELAY_US = 100000; // 100 ms: a few frames at 30-60 fps plus jitter
const KEEP = 256;                        // keyframes kept (> delay x the highest frame rate)
const RESET_US = 2000000;                // t_us jumping back by more than 2 s: a new stream
const DRIFT = 1e-3;                      // offset creep per µs of sender time

// Hamilton quaternions as [w, x, y, z].
export function slerp(a, b, f) {
	let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
	let s = 1;
	if (dot < 0) {
		// q and -q are one rotation: take the short way.
		dot = -dot;
		s = -1;
	}
	let wa, wb;
	if (dot > 0.9995) {
		wa = 1 - f;
		wb = f;
	} else {
		const th = Math.acos(Math.min(1, dot));
		const sn = Math.sin(th);
		wa = Math.sin((1 - f) * th) / sn;
		wb = Math.sin(f * th) / sn;
	}
	const q = [0, 1, 2, 3].map((i) => wa * a[i] + s * wb * b[i]);
	const n = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
	return q.map((v) => v / n);
}

export class Playout {
	constructor(delayUs = DEFAULT_DELAY_US) {
		this.delayUs = delayUs;
		this.frames = []; // { t: sender µs (Number), joints: [[w,x,y,z] x4], states: [..], markers }
		this.offset = null;
		this.interpolatedFrames = 0; // display frames that fell strictly between two keyframes
		this.heldFrames = 0;         // display frames past the newest keyframe (held)
	}

	// frame.t in the sender's µs; arrivalUs in the receiver's µs.
	push(frame, arrivalUs) {
		let last = this.frames[this.frames.length - 1];
		if (last && frame.t < last.t - RESET_US) {
			this.frames = [];
			this.offset = null;
			last = undefined;
		}
		if (last && frame.t <= last.t) return; // duplicate or reordered: keep time monotonic
		const transit = arrivalUs - frame.t;
		if (this.offset !== null && last) this.offset += (frame.t - last.t) * DRIFT;
		if (this.offset === null || transit < this.offset) this.offset = transit;
		this.frames.push(frame);
		if (this.frames.length > KEEP) this.frames.shift();
	}

	// The pose to show at receiver time nowUs: { t, f, joints, states, markers, a, b } or null.
	sample(nowUs) {
		const fr = this.frames;
		if (fr.length === 0) return null;
		const t = nowUs - this.offset - this.delayUs;
		const hold = (k, f) => ({ t, f, a: k, b: k, joints: k.joints, states: k.states, markers: k.markers, markerStates: k.markerStates });
		if (t <= fr[0].t) return hold(fr[0], 0);
		const last = fr[fr.length - 1];
		if (t >= last.t) {
			this.heldFrames++;
			return hold(last, 1);
		}
		let hi = fr.length - 1;
		let lo = 0;
		while (hi - lo > 1) {
			const mid = (lo + hi) >> 1;
			if (fr[mid].t <= t) lo = mid;
			else hi = mid;
		}
		const a = fr[lo];
		const b = fr[hi];
		const f = (t - a.t) / (b.t - a.t);
		if (f > 0 && f < 1) this.interpolatedFrames++;
		const near = f < 0.5 ? a : b;
		const joints = a.joints.map((q, k) => slerp(q, b.joints[k], f));
		const markers = a.markers.map((p, k) => p.map((v, i) => v + (b.markers[k][i] - v) * f));
		return { t, f, a, b, joints, states: near.states, markers, markerStates: near.markerStates };
	}
}
