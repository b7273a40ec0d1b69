// SPDX-License-Identifier: GPL-3.0-or-later
// Loads a .glb with three.js's GLTFLoader under node (no DOM, no GPU) and prints a JSON summary:
//   {"file", "three", "meshes", "skinned_meshes", "triangles", "skins", "joints" (bones of the first
//    skin), "joint_names", "clips": [{name, duration, tracks}]}
// With --sample CLIP T0 T1 it also plays CLIP on the CPU and adds "sample": for the first skinned mesh,
// the vertex that moves most between T0 and T1, with its rest position and its skinned world
// positions at T0 and T1 (three's own applyBoneTransform, i.e. what its shader computes).
// Usage: node three_load.mjs FILE.glb [--sample CLIP T0 T1]
// Exit code: 0 loaded, 1 GLTFLoader failed, 2 usage or unreadable file.
import fs from 'node:fs';

// GLTFLoader decodes embedded images through self.URL / createImageBitmap, which node lacks; the
// texture then fails on its own ("Couldn't load texture") while geometry, skins and clips load.
// That expected failure is filtered from stderr; every other message passes.
globalThis.self ??= globalThis;
const consoleError = console.error;
console.error = (...a) => { if (!a.some((x) => String(x).includes("Couldn't load texture"))) consoleError(...a); };
const THREE = await import('three');
const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');

const fail = (msg, code = 1) => {
  console.error(`three_load.mjs: ${msg}`);
  process.exit(code);
};
const args = process.argv.slice(2);
const file = args[0];
if (!file) fail('usage: node three_load.mjs FILE.glb [--sample CLIP T0 T1]', 2);
let sampleSpec = null;
const s = args.indexOf('--sample');
if (s >= 0) {
  if (args.length < s + 4) fail('--sample wants CLIP T0 T1', 2);
  sampleSpec = { clip: args[s + 1], t0: Number(args[s + 2]), t1: Number(args[s + 3]) };
  if (!Number.isFinite(sampleSpec.t0) || !Number.isFinite(sampleSpec.t1)) fail('--sample times must be numbers', 2);
}

let buf;
try {
  buf = fs.readFileSync(file);
} catch (e) {
  fail(`${file}: ${e.message}`, 2);
}
process.on('unhandledRejection', (e) => fail(`${file}: ${e && e.message || e}`));

const gltf = await new Promise((resolve, reject) => {
  const ab = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
  try {
    new GLTFLoader().parse(ab, '', resolve, reject);
  } catch (e) {
    reject(e);
  }
}).catch((e) => fail(`${file}: GLTFLoader: ${e && e.message || e}`));

const meshes = [], skinned = [];
let triangles = 0;
gltf.scene.traverse((o) => {
  if (!o.isMesh) return;
  meshes.push(o);
  if (o.isSkinnedMesh) skinned.push(o);
  const g = o.geometry;
  triangles += (g.index ? g.index.count : g.attributes.position.count) / 3;
});
const skeletons = [...new Set(skinned.map((m) => m.skeleton))];
const first = skeletons[0];

const out = {
  file,
  three: THREE.REVISION,
  meshes: meshes.length,
  skinned_meshes: skinned.length,
  triangles,
  skins: skeletons.length,
  joints: first ? first.bones.length : 0,
  joint_names: first ? first.bones.map((b) => b.name) : [],
  clips: gltf.animations.map((a) => ({ name: a.name, duration: a.duration, tracks: a.tracks.length })),
};

if (sampleSpec) {
  const clip = gltf.animations.find((a) => a.name === sampleSpec.clip);
  if (!clip) fail(`${file}: no clip named '${sampleSpec.clip}'`);
  if (!skinned.length) fail(`${file}: no skinned mesh to sample`);
  const mesh = skinned[0];
  const mixer = new THREE.AnimationMixer(gltf.scene);
  // Played once and held at the end, so that t = duration is the last pose (as chimera clamps)
  // rather than wrapping to the first.
  const action = mixer.clipAction(clip).setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  const pos = mesh.geometry.attributes.position;
  const posed = (t) => {
    action.reset();  // un-pause after an earlier sample reached the end
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    const all = new Float64Array(pos.count * 3), v = new THREE.Vector3();
    for (let i = 0; i < pos.count; ++i) {
      v.fromBufferAttribute(pos, i);
      mesh.applyBoneTransform(i, v);
      v.applyMatrix4(mesh.matrixWorld);
      all.set([v.x, v.y, v.z], 3 * i);
    }
    return all;
  };
  const a = posed(sampleSpec.t0), b = posed(sampleSpec.t1);
  let best = 0, bestMove = -1;
  for (let i = 0; i < pos.count; ++i) {
    const d = Math.hypot(a[3 * i] - b[3 * i], a[3 * i + 1] - b[3 * i + 1], a[3 * i + 2] - b[3 * i + 2]);
    if (d > bestMove) { bestMove = d; best = i; }
  }
  const rest = new THREE.Vector3().fromBufferAttribute(pos, best).applyMatrix4(mesh.matrixWorld);
  out.sample = {
    clip: clip.name, vertex: best, moved: bestMove, rest: rest.toArray(),
    t0: sampleSpec.t0, at_t0: Array.from(a.subarray(3 * best, 3 * best + 3)),
    t1: sampleSpec.t1, at_t1: Array.from(b.subarray(3 * best, 3 * best + 3)),
  };
}
console.log(JSON.stringify(out, null, 1));
