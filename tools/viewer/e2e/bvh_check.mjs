// A `mocapi replay --bvh` file read by an independent parser, three.js's BVHLoader, and
// posed frame by frame with three's AnimationMixer: every arm bone's direction (from its
// joint to its child joint, in world space) must match the poses CSV's bone direction
// (q_upper r and q_upper q_fore r, r the take's rest direction, in BVH axes) within 2 deg;
// the frame count and frame time must match the take.
// Usage: node bvh_check.mjs BVH POSES_CSV MOCAPI_CONF
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

const require = createRequire(process.env.MOCAPI_NODE_MODULES ? path.join(process.env.MOCAPI_NODE_MODULES, 'x.js') : import.meta.url);
const threeDir = path.dirname(path.dirname(require.resolve('three'))); // .../three/build/three.cjs
const THREE = await import(path.join(threeDir, 'build/three.module.js'));
const { BVHLoader } = await import(path.join(threeDir, 'examples/jsm/loaders/BVHLoader.js'));

const [bvhPath, csvPath, confPath] = process.argv.slice(2);
const fail = (m) => {
	console.error('bvh_check: FAIL: ' + m);
	process.exit(1);
};

let left = '+x';
let rest = [0, -1, 0];
let section = '';
for (let line of readFileSync(confPath, 'utf8').split('\n')) {
	line = line.replace(/[#;].*/, '').trim();
	if (line.startsWith('[')) section = line;
	else if (section === '[body]' && line.includes('=')) {
		const [k, v] = line.split('=').map((s) => s.trim());
		if (k === 'left') left = v;
		if (k === 'rest') rest = v.split(',').map(Number);
	}
}
const toBvh = (v) => (left === '+x' ? v : [-v[0], v[1], -v[2]]);

const result = new BVHLoader().parse(readFileSync(bvhPath, 'utf8'));
const { skeleton, clip } = result;
const lines = readFileSync(csvPath, 'utf8').trim().split('\n');
const head = lines[0].split(',');
const rows = lines.slice(1).map((l) => l.split(','));
const col = (n) => head.indexOf(n);

const frames = Number(readFileSync(bvhPath, 'utf8').match(/Frames:\s*(\d+)/)[1]);
const frameTime = Number(readFileSync(bvhPath, 'utf8').match(/Frame Time:\s*([\d.]+)/)[1]);
if (frames !== rows.length) fail(`${frames} BVH frames for ${rows.length} poses`);
const t = rows.map((r) => Number(r[col('t_us')]));
const wantFt = (t[t.length - 1] - t[0]) / 1e6 / (rows.length - 1);
if (Math.abs(frameTime - wantFt) > 1e-6) fail(`frame time ${frameTime} for the take's ${wantFt}`);
const trackTimes = clip.tracks[0].times;
if (trackTimes.length !== rows.length) fail(`the clip has ${trackTimes.length} keys`);

const root = skeleton.bones[0];
const group = new THREE.Group();
group.add(root);
const mixer = new THREE.AnimationMixer(group);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true; // the last key at the clip's end, not wrapped to the first
action.play();
const bone = (n) => skeleton.bones.find((b) => b.name === n) || fail('no bone ' + n);
const world = (b) => new THREE.Vector3().setFromMatrixPosition(b.matrixWorld);
const quat = (r, j) => new THREE.Quaternion(...['x', 'y', 'z', 'w'].map((c) => Number(r[col(`${j}_${c}`)])));
const restV = new THREE.Vector3(...rest).normalize();
let worst = 0;
for (let k = 0; k < rows.length; ++k) {
	mixer.setTime(trackTimes[k]);
	group.updateMatrixWorld(true);
	for (const [side, s] of [['Left', 'l'], ['Right', 'r']]) {
		const qu = quat(rows[k], s + '_upper');
		const qf = quat(rows[k], s + '_fore');
		const wantU = new THREE.Vector3(...toBvh(restV.clone().applyQuaternion(qu).toArray()));
		const wantF = new THREE.Vector3(...toBvh(restV.clone().applyQuaternion(qu.clone().multiply(qf)).toArray()));
		const u = world(bone(side + 'LowerArm')).sub(world(bone(side + 'UpperArm')));
		const f = world(bone(side + 'Hand')).sub(world(bone(side + 'LowerArm')));
		for (const [what, g, w] of [['upper', u, wantU], ['fore', f, wantF]]) {
			const a = (g.angleTo(w) * 180) / Math.PI;
			worst = Math.max(worst, a);
			if (!(a <= 2)) fail(`frame ${k} ${s}_${what}: ${a.toFixed(3)} deg`);
		}
	}
}
console.log(`bvh_check: ${rows.length} frames at ${frameTime} s, ${skeleton.bones.length} bones; worst bone direction error ${worst.toFixed(4)} deg`);
console.log('bvh_check: OK');
