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
import { LIMITS as SHARED_LIMITS, Worst, checkKeys, checkParents, checkRate, fail, load, mm } from './truth.mjs';

const LIMITS = { ...SHARED_LIMITS, bind: 1e-5, skin: 1e-4 };

function loadGlb(path) {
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

  const gltf = await load('GLTFLoader', 'failed:', failures, () => loadGlb(glbPath));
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
  checkParents(expected, (_, j) => bones[j], failures);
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
  if (!checkKeys(clip, frames, failures)) return 1;
  const times = clip.tracks[0].times;
  const dt = frames > 1 ? (times[frames - 1] - times[0]) / (frames - 1) : 1 / expected.fps;
  checkRate(clip, dt, expected, failures);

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

  const worst = new Worst(expected, ['skin']);
  for (let f = 0; f < frames; f++) {
    mixer.setTime(times[f]);
    gltf.scene.updateMatrixWorld(true);
    const got = bones.map((b) => {
      b.getWorldPosition(v);
      return [v.x, v.y, v.z];
    });
    worst.compare(f, got);
    // The skin: a sample of frames (every vertex of each), the first and the last included.
    if (f % 10 === 0 || f === frames - 1) {
      for (let i = 0; i < position.count; i++) {
        mesh.getVertexPosition(i, v);
        const j = skinIndex.getX(i);
        worst.note('skin', Math.abs(v.distanceTo(new Vector3(...got[j])) - restDistance[i]), expected.joints[j], f);
      }
    }
  }

  console.log(`three.js ${glbPath}: SkinnedMesh "${mesh.name}" with ${bones.length} bones, ` +
    `${position.count} vertices; clip "${clip.name}" ${clip.tracks.length} tracks, ${frames} keyframes ` +
    `at ${(1 / dt).toFixed(3)} Hz, duration ${clip.duration.toFixed(6)} s`);
  const bindVerdict = bind <= LIMITS.bind ? 'ok' : 'FAIL';
  console.log(`three.js bind pose: skinned vs unskinned vertices ${mm(bind)} mm (limit ${mm(LIMITS.bind)} mm) ${bindVerdict}`);
  if (bindVerdict === 'FAIL') failures.push('bind pose');
  worst.line('skinned vertices keep their distance to their bone', 'skin', LIMITS.skin, failures);
  worst.report(failures);
  return failures.length ? 1 : 0;
}

process.exitCode = await main(process.argv.slice(2));
