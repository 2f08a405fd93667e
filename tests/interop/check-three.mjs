// SPDX-License-Identifier: MIT
//
// check-three.mjs - does a BVH file written by prim load in three.js and show the source
// take's motion?
//
//   node check-three.mjs OUT.bvh OUT.json
//
// OUT.bvh and OUT.json come from export-expected. The file is parsed with three's own
// BVHLoader, its AnimationClip is played frame by frame on the loaded skeleton with an
// AnimationMixer, and the world positions of the 17 bones are compared with the source
// take's (OUT.json "source"). BVHLoader keeps every OFFSET as the bone's rest position and
// animates `position` as OFFSET + channels for every joint (channels are zero where a joint
// has none), so prim's root (OFFSET 0, absolute position channels) lands where it should.
// prim writes metres, +Y up, +Z forward, which is three's world frame: no conversion.
//
// What must hold (the same as blender-bvh-check.py):
//   - 17 joints with the contract names and parents, one End Site on each leaf;
//   - the frame count and the frame rate of the take;
//   - knees and ankles relative to the hips within 2 cm of the source, every frame;
//   - head and wrists relative to the hips within 6 cm;
//   - root travel (hips displacement from frame 0) within 1 cm;
//   - every joint within 1 mm of prim's own forward kinematics of the clip (OUT.json "clip"):
//     the reader and prim agree on what the file means.
// Prints the worst figure of each group; exits 1 when a check fails, 2 on bad usage.

import { readFileSync } from 'node:fs';
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

const LIMITS = { legs: 0.02, ends: 0.06, root: 0.01, reader: 0.001 };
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

function main(argv) {
  if (argv.length !== 2) {
    console.error('usage: node check-three.mjs OUT.bvh OUT.json');
    return 2;
  }
  const [bvhPath, jsonPath] = argv;
  const expected = JSON.parse(readFileSync(jsonPath, 'utf8'));
  const failures = [];

  // BVHLoader reports malformed input with console.error/warn and carries on: any such
  // message is a complaint about prim's file.
  const complaints = [];
  const origError = console.error, origWarn = console.warn;
  console.error = (...a) => complaints.push(a.join(' '));
  console.warn = (...a) => complaints.push(a.join(' '));
  let result;
  try {
    result = new BVHLoader().parse(readFileSync(bvhPath, 'utf8'));
  } catch (e) {
    complaints.push(`threw ${e && e.stack ? e.stack : e}`);
  } finally {
    console.error = origError;
    console.warn = origWarn;
  }
  for (const c of complaints) fail(failures, `BVHLoader: ${c}`);
  if (!result) return 1;

  // Skeleton: the 17 contract joints (End Sites come out as bones named ENDSITE).
  const bones = result.skeleton.bones;
  const named = bones.filter((b) => b.name !== 'ENDSITE');
  const ends = bones.filter((b) => b.name === 'ENDSITE');
  const names = named.map((b) => b.name);
  if (JSON.stringify(names) !== JSON.stringify(expected.joints))
    fail(failures, `joints ${JSON.stringify(names)}, expected ${JSON.stringify(expected.joints)}`);
  const byName = new Map(named.map((b) => [b.name, b]));
  expected.joints.forEach((name, j) => {
    const bone = byName.get(name);
    if (!bone) return;
    const p = expected.parents[j];
    const want = p < 0 ? null : expected.joints[p];
    const got = bone.parent && bone.parent.isBone ? bone.parent.name : null;
    if (got !== want) fail(failures, `${name}: parent ${got}, expected ${want}`);
  });
  const leaves = named.filter((b) => !named.some((c) => c.parent === b)).map((b) => b.name);
  const endParents = ends.map((e) => e.parent && e.parent.name).sort();
  if (JSON.stringify(endParents) !== JSON.stringify([...leaves].sort()))
    fail(failures, `End Sites under ${endParents.join(', ')}, expected one on each of ${leaves.join(', ')}`);
  if (failures.length) return 1;

  // Frames and rate, as the clip's tracks hold them.
  const clip = result.clip;
  const frames = expected.frames;
  for (const track of clip.tracks) {
    if (track.times.length !== frames) {
      fail(failures, `track ${track.name}: ${track.times.length} keyframes, expected ${frames}`);
      return 1;
    }
  }
  const dt = frames > 1 ? clip.tracks[0].times[1] - clip.tracks[0].times[0] : 1 / expected.fps;
  if (Math.abs(dt * expected.fps - 1) > 1e-5)
    fail(failures, `frame time ${dt} s (${1 / dt} Hz), expected ${1 / expected.fps} s (${expected.fps} Hz)`);
  const wantDuration = (frames - 1) / expected.fps;
  if (Math.abs(clip.duration - wantDuration) > 1e-4)
    fail(failures, `clip duration ${clip.duration} s, expected ${wantDuration} s`);
  const times = clip.tracks[0].times;

  // Play it: one action, once, held at the end, stepped to each frame's time.
  const root = bones[0];
  const mixer = new AnimationMixer(root);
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
  };
  const note = (group, e, joint, frame) => {
    if (e > worst[group].e) worst[group] = { e, joint, frame };
  };
  const v = new Vector3();
  const J = expected.joints.length;
  const hips = expected.joints.indexOf('hips');
  let got0 = null;
  for (let f = 0; f < frames; f++) {
    mixer.setTime(times[f]);
    root.updateMatrixWorld(true);
    const got = expected.joints.map((name) => {
      byName.get(name).getWorldPosition(v);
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
  }

  const mm = (x) => (1000 * x).toFixed(3);
  const line = (label, group, limit) => {
    const w = worst[group];
    const verdict = limit === undefined ? 'info' : w.e <= limit ? 'ok' : 'FAIL';
    const lim = limit === undefined ? '' : ` (limit ${mm(limit)} mm)`;
    console.log(`three.js ${label}: ${mm(w.e)} mm at ${w.joint}, frame ${w.frame}${lim} ${verdict}`);
    if (verdict === 'FAIL') failures.push(label);
  };
  console.log(`three.js ${bvhPath}: ${J} joints, ${frames} frames at ${(1 / dt).toFixed(3)} Hz`);
  line('knees/ankles vs source, relative to hips', 'legs', LIMITS.legs);
  line('head/wrists vs source, relative to hips', 'ends', LIMITS.ends);
  line('root travel vs source', 'root', LIMITS.root);
  line('other joints vs source, relative to hips', 'other');
  line('all joints vs prim FK of the clip', 'reader', LIMITS.reader);
  return failures.length ? 1 : 0;
}

process.exitCode = main(process.argv.slice(2));
