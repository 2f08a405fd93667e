// SPDX-License-Identifier: MIT
//
// check-three-gltf.mjs - does a glTF binary written by prim load in three.js as a skinned
// character and show the motion prim meant?
//
//   node check-three-gltf.mjs OUT.glb OUT.json
//
// OUT.glb and OUT.json come from run-check.py (export-expected --glb, or prim synth with
// the same walk's BVH as the truth). The file is parsed with three's own GLTFLoader, its
// one AnimationClip is played frame by frame on the loaded scene with an AnimationMixer,
// and the world positions of the skeleton's bones are compared with OUT.json. glTF and the
// clip share three's world frame (metres, +Y up, +Z forward): no conversion.
//
// What must hold:
//   - one SkinnedMesh whose Skeleton has the 17 contract bones with their parents;
//   - one clip, every track with one keyframe a frame, spaced 1 / fps, lasting
//     (frames - 1) / fps;
//   - the inverse bind matrices undo the rest pose: before the animation plays, every
//     skinned vertex is where the mesh has it (within 0.01 mm), and while it plays, every
//     vertex keeps its rest distance from its bone (within 0.1 mm);
//   - every joint within 1 mm of prim's own forward kinematics of the clip (OUT.json "clip");
//   - against the source (OUT.json "source"), as check-three.mjs: knees and ankles within
//     2 cm, head and wrists 6 cm, root travel 1 cm.
// Prints the worst figure of each group; exits 1 when a check fails, 2 on bad usage.

import { readFileSync } from 'node:fs';
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const LIMITS = { legs: 0.02, ends: 0.06, root: 0.01, reader: 0.001, bind: 1e-5, skin: 1e-4 };
const LEGS = ['l_knee', 'l_ankle', 'r_knee', 'r_ankle'];
const ENDS = ['head', 'l_wrist', 'r_wrist'];

function fail(failures, text) {
  failures.push(text);
  console.log(`FAIL: ${text}`);
}

function dist(a, b) {
  return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

function sub(a, b) {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}

function load(path) {
  const buf = readFileSync(path);
  const data = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(data, '', resolve, reject));
}

async function main(argv) {
  if (argv.length !== 2) {
    console.error('usage: node check-three-gltf.mjs OUT.glb OUT.json');
    return 2;
  }
  const [glbPath, jsonPath] = argv;
  const expected = JSON.parse(readFileSync(jsonPath, 'utf8'));
  const failures = [];

  // GLTFLoader reports what it does not understand with console.warn and carries on: any
  // such message is a complaint about prim's file.
  const complaints = [];
  const origError = console.error, origWarn = console.warn;
  console.error = (...a) => complaints.push(a.join(' '));
  console.warn = (...a) => complaints.push(a.join(' '));
  let gltf;
  try {
    gltf = await load(glbPath);
  } catch (e) {
    complaints.push(`failed: ${e && e.stack ? e.stack : e}`);
  } finally {
    console.error = origError;
    console.warn = origWarn;
  }
  for (const c of complaints) fail(failures, `GLTFLoader: ${c}`);
  if (!gltf) return 1;

  // Skeleton: one skinned mesh, its bones the 17 contract joints with their parents.
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
  if (meshes.length !== 1) {
    fail(failures, `${meshes.length} skinned meshes, expected 1`);
    return 1;
  }
  const mesh = meshes[0];
  const bones = mesh.skeleton.bones;
  const names = bones.map((b) => b.name);
  if (JSON.stringify(names) !== JSON.stringify(expected.joints)) {
    fail(failures, `bones ${JSON.stringify(names)}, expected ${JSON.stringify(expected.joints)}`);
    return 1;
  }
  expected.joints.forEach((name, j) => {
    const p = expected.parents[j];
    const want = p < 0 ? null : expected.joints[p];
    const got = bones[j].parent && bones[j].parent.isBone ? bones[j].parent.name : null;
    if (got !== want) fail(failures, `${name}: parent ${got}, expected ${want}`);
  });
  if (failures.length) return 1;

  // The clip: one, a keyframe a frame at the take's rate.
  if (gltf.animations.length !== 1) {
    fail(failures, `${gltf.animations.length} animations, expected 1`);
    return 1;
  }
  const clip = gltf.animations[0];
  const frames = expected.frames;
  if (clip.tracks.length !== 1 + bones.length)
    fail(failures, `${clip.tracks.length} tracks, expected ${1 + bones.length} (hips position, every rotation)`);
  for (const track of clip.tracks) {
    if (track.times.length !== frames) {
      fail(failures, `track ${track.name}: ${track.times.length} keyframes, expected ${frames}`);
      return 1;
    }
  }
  const times = clip.tracks[0].times;
  const dt = frames > 1 ? (times[frames - 1] - times[0]) / (frames - 1) : 1 / expected.fps;
  if (Math.abs(dt * expected.fps - 1) > 1e-5)
    fail(failures, `frame time ${dt} s (${1 / dt} Hz), expected ${1 / expected.fps} s (${expected.fps} Hz)`);
  const wantDuration = (frames - 1) / expected.fps;
  if (Math.abs(clip.duration - wantDuration) > 1e-4)
    fail(failures, `clip duration ${clip.duration} s, expected ${wantDuration} s`);

  // The bind pose, before anything plays: skinning must leave the mesh as it is.
  gltf.scene.updateMatrixWorld(true);
  const v = new Vector3(), w = new Vector3();
  const position = mesh.geometry.attributes.position, skinIndex = mesh.geometry.attributes.skinIndex;
  const restBone = bones.map((b) => b.getWorldPosition(new Vector3()));
  const restDistance = [];
  let bind = 0;
  for (let i = 0; i < position.count; i++) {
    mesh.getVertexPosition(i, v);
    w.fromBufferAttribute(position, i).applyMatrix4(mesh.matrixWorld);
    bind = Math.max(bind, v.distanceTo(w));
    restDistance.push(w.distanceTo(restBone[skinIndex.getX(i)]));
  }

  const mixer = new AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();

  const worst = {
    legs: { e: 0, joint: '', frame: 0 },
    ends: { e: 0, joint: '', frame: 0 },
    root: { e: 0, joint: 'hips', frame: 0 },
    reader: { e: 0, joint: '', frame: 0 },
    other: { e: 0, joint: '', frame: 0 },
    skin: { e: 0, joint: '', frame: 0 },
  };
  const note = (group, e, joint, frame) => {
    if (e > worst[group].e) worst[group] = { e, joint, frame };
  };
  const J = expected.joints.length;
  const hips = expected.joints.indexOf('hips');
  let got0 = null;
  for (let f = 0; f < frames; f++) {
    mixer.setTime(times[f]);
    gltf.scene.updateMatrixWorld(true);
    const got = bones.map((b) => {
      b.getWorldPosition(v);
      return [v.x, v.y, v.z];
    });
    if (f === 0) got0 = got[hips];
    const src = expected.source[f], fk = expected.clip[f];
    for (let j = 0; j < J; j++) {
      const name = expected.joints[j];
      note('reader', dist(got[j], fk[j]), name, f);
      if (j === hips) continue;
      const e = dist(sub(got[j], got[hips]), sub(src[j], src[hips]));
      note(LEGS.includes(name) ? 'legs' : ENDS.includes(name) ? 'ends' : 'other', e, name, f);
    }
    note('root', dist(sub(got[hips], got0), sub(src[hips], expected.source[0][hips])), 'hips', f);
    // The skin: a sample of frames (every vertex of each), the first and the last included.
    if (f % 10 === 0 || f === frames - 1) {
      for (let i = 0; i < position.count; i++) {
        mesh.getVertexPosition(i, v);
        const j = skinIndex.getX(i);
        note('skin', Math.abs(v.distanceTo(new Vector3(...got[j])) - restDistance[i]), expected.joints[j], f);
      }
    }
  }

  const mm = (x) => (1000 * x).toFixed(3);
  const line = (label, group, limit) => {
    const g = worst[group];
    const verdict = limit === undefined ? 'info' : g.e <= limit ? 'ok' : 'FAIL';
    const lim = limit === undefined ? '' : ` (limit ${mm(limit)} mm)`;
    console.log(`three.js ${label}: ${mm(g.e)} mm at ${g.joint}, frame ${g.frame}${lim} ${verdict}`);
    if (verdict === 'FAIL') failures.push(label);
  };
  console.log(`three.js ${glbPath}: SkinnedMesh "${mesh.name}" with ${bones.length} bones, ` +
    `${position.count} vertices; clip "${clip.name}" ${clip.tracks.length} tracks, ${frames} keyframes ` +
    `at ${(1 / dt).toFixed(3)} Hz, duration ${clip.duration.toFixed(6)} s`);
  const bindVerdict = bind <= LIMITS.bind ? 'ok' : 'FAIL';
  console.log(`three.js bind pose: skinned vs unskinned vertices ${mm(bind)} mm (limit ${mm(LIMITS.bind)} mm) ${bindVerdict}`);
  if (bindVerdict === 'FAIL') failures.push('bind pose');
  line('skinned vertices keep their distance to their bone', 'skin', LIMITS.skin);
  line('knees/ankles vs source, relative to hips', 'legs', LIMITS.legs);
  line('head/wrists vs source, relative to hips', 'ends', LIMITS.ends);
  line('root travel vs source', 'root', LIMITS.root);
  line('other joints vs source, relative to hips', 'other');
  line('all joints vs prim FK of the clip', 'reader', LIMITS.reader);
  return failures.length ? 1 : 0;
}

process.exitCode = await main(process.argv.slice(2));
