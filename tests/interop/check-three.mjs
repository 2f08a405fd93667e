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
import { Worst, checkKeys, checkParents, checkRate, fail, load } from './truth.mjs';

async function main(argv) {
  if (argv.length !== 2) {
    console.error('usage: node check-three.mjs OUT.bvh OUT.json');
    return 2;
  }
  const [bvhPath, jsonPath] = argv;
  const expected = JSON.parse(readFileSync(jsonPath, 'utf8'));
  const failures = [];

  const result = await load('BVHLoader', 'threw', failures,
    () => new BVHLoader().parse(readFileSync(bvhPath, 'utf8')));
  if (!result) return 1;

  // Skeleton: the 17 contract joints (End Sites come out as bones named ENDSITE).
  const bones = result.skeleton.bones;
  const named = bones.filter((b) => b.name !== 'ENDSITE');
  const ends = bones.filter((b) => b.name === 'ENDSITE');
  const names = named.map((b) => b.name);
  if (JSON.stringify(names) !== JSON.stringify(expected.joints))
    fail(failures, `joints ${JSON.stringify(names)}, expected ${JSON.stringify(expected.joints)}`);
  const byName = new Map(named.map((b) => [b.name, b]));
  checkParents(expected, (name) => byName.get(name), failures);
  const leaves = named.filter((b) => !named.some((c) => c.parent === b)).map((b) => b.name);
  const endParents = ends.map((e) => e.parent && e.parent.name).sort();
  if (JSON.stringify(endParents) !== JSON.stringify([...leaves].sort()))
    fail(failures, `End Sites under ${endParents.join(', ')}, expected one on each of ${leaves.join(', ')}`);
  if (failures.length) return 1;

  // Frames and rate, as the clip's tracks hold them.
  const clip = result.clip;
  const frames = expected.frames;
  if (!checkKeys(clip, frames, failures)) return 1;
  const dt = frames > 1 ? clip.tracks[0].times[1] - clip.tracks[0].times[0] : 1 / expected.fps;
  checkRate(clip, dt, expected, failures);
  const times = clip.tracks[0].times;

  // Play it: one action, once, held at the end, stepped to each frame's time.
  const root = bones[0];
  const mixer = new AnimationMixer(root);
  const action = mixer.clipAction(clip);
  action.setLoop(LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();

  const worst = new Worst(expected);
  const v = new Vector3();
  for (let f = 0; f < frames; f++) {
    mixer.setTime(times[f]);
    root.updateMatrixWorld(true);
    const got = expected.joints.map((name) => {
      byName.get(name).getWorldPosition(v);
      return [v.x, v.y, v.z];
    });
    worst.compare(f, got);
  }

  console.log(`three.js ${bvhPath}: ${expected.joints.length} joints, ${frames} frames at ${(1 / dt).toFixed(3)} Hz`);
  worst.report(failures);
  return failures.length ? 1 : 0;
}

process.exitCode = await main(process.argv.slice(2));
