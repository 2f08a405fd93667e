// SPDX-License-Identifier: MIT
//
// truth.mjs - what check-three.mjs and check-three-gltf.mjs both check once three.js has
// loaded prim's file: no complaint from the loader, the contract joints' parents, a keyframe
// a frame at the take's rate, and each frame's joint positions against the truth in
// OUT.json ("source", the take; "clip", prim's own forward kinematics).
//
// One definition of the limits, of the comparison and of the report keeps the BVH and the
// glTF check saying the same thing about the same motion.

export const LIMITS = { legs: 0.02, ends: 0.06, root: 0.01, reader: 0.001 };
const LEGS = ['l_knee', 'l_ankle', 'r_knee', 'r_ankle'];
const ENDS = ['head', 'l_wrist', 'r_wrist'];

export function fail(failures, text) {
  failures.push(text);
  console.log(`FAIL: ${text}`);
}

function dist(a, b) {
  return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

function sub(a, b) {
  return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
}

// Runs the loader (sync or async): three's loaders report what they do not understand with
// console.error/warn and carry on, so any such message, or a throw (said as `thrown` and
// the error), is a failure of `loader`, prim's file. Returns what the loader returned, or
// undefined when it threw.
export async function load(loader, thrown, failures, run) {
  const complaints = [];
  const origError = console.error, origWarn = console.warn;
  console.error = (...a) => complaints.push(a.join(' '));
  console.warn = (...a) => complaints.push(a.join(' '));
  let result;
  try {
    result = await run();
  } catch (e) {
    complaints.push(`${thrown} ${e && e.stack ? e.stack : e}`);
  } finally {
    console.error = origError;
    console.warn = origWarn;
  }
  for (const c of complaints) fail(failures, `${loader}: ${c}`);
  return result;
}

// The parent of every contract joint; boneOf(name, j) is its bone, or undefined when it is
// missing (reported elsewhere).
export function checkParents(expected, boneOf, failures) {
  expected.joints.forEach((name, j) => {
    const bone = boneOf(name, j);
    if (!bone) return;
    const p = expected.parents[j];
    const want = p < 0 ? null : expected.joints[p];
    const got = bone.parent && bone.parent.isBone ? bone.parent.name : null;
    if (got !== want) fail(failures, `${name}: parent ${got}, expected ${want}`);
  });
}

// One keyframe a frame on every track; false after reporting the first that has another count.
export function checkKeys(clip, frames, failures) {
  for (const track of clip.tracks) {
    if (track.times.length !== frames) {
      fail(failures, `track ${track.name}: ${track.times.length} keyframes, expected ${frames}`);
      return false;
    }
  }
  return true;
}

// The clip's frame time dt (s) and duration against the take's rate.
export function checkRate(clip, dt, expected, failures) {
  const frames = expected.frames;
  if (Math.abs(dt * expected.fps - 1) > 1e-5)
    fail(failures, `frame time ${dt} s (${1 / dt} Hz), expected ${1 / expected.fps} s (${expected.fps} Hz)`);
  const wantDuration = (frames - 1) / expected.fps;
  if (Math.abs(clip.duration - wantDuration) > 1e-4)
    fail(failures, `clip duration ${clip.duration} s, expected ${wantDuration} s`);
}

// The worst error of each group (legs, ends, root, reader, other and any of `more`) over the
// frames given to note() and compare().
export class Worst {
  constructor(expected, more = []) {
    this.expected = expected;
    this.hips = expected.joints.indexOf('hips');
    this.got0 = null;
    this.groups = {
      legs: { e: 0, joint: '', frame: 0 },
      ends: { e: 0, joint: '', frame: 0 },
      root: { e: 0, joint: 'hips', frame: 0 },
      reader: { e: 0, joint: '', frame: 0 },
      other: { e: 0, joint: '', frame: 0 },
    };
    for (const g of more) this.groups[g] = { e: 0, joint: '', frame: 0 };
  }

  note(group, e, joint, frame) {
    if (e > this.groups[group].e) this.groups[group] = { e, joint, frame };
  }

  // got: frame f's joint positions (m, in the file's axes), in contract order.
  compare(f, got) {
    const expected = this.expected, hips = this.hips;
    if (f === 0) this.got0 = got[hips];
    const src = expected.source[f], fk = expected.clip[f];
    for (let j = 0; j < expected.joints.length; j++) {
      const name = expected.joints[j];
      this.note('reader', dist(got[j], fk[j]), name, f);
      if (j === hips) continue;
      const e = dist(sub(got[j], got[hips]), sub(src[j], src[hips]));
      this.note(LEGS.includes(name) ? 'legs' : ENDS.includes(name) ? 'ends' : 'other', e, name, f);
    }
    this.note('root', dist(sub(got[hips], this.got0), sub(src[hips], expected.source[0][hips])), 'hips', f);
  }

  // Prints one group's worst figure against its limit (none: information only); over the
  // limit is a failure.
  line(label, group, limit, failures) {
    const w = this.groups[group];
    const verdict = limit === undefined ? 'info' : w.e <= limit ? 'ok' : 'FAIL';
    const lim = limit === undefined ? '' : ` (limit ${mm(limit)} mm)`;
    console.log(`three.js ${label}: ${mm(w.e)} mm at ${w.joint}, frame ${w.frame}${lim} ${verdict}`);
    if (verdict === 'FAIL') failures.push(label);
  }

  report(failures) {
    this.line('knees/ankles vs source, relative to hips', 'legs', LIMITS.legs, failures);
    this.line('head/wrists vs source, relative to hips', 'ends', LIMITS.ends, failures);
    this.line('root travel vs source', 'root', LIMITS.root, failures);
    this.line('other joints vs source, relative to hips', 'other', undefined, failures);
    this.line('all joints vs prim FK of the clip', 'reader', LIMITS.reader, failures);
  }
}

export const mm = (x) => (1000 * x).toFixed(3);
