// SPDX-License-Identifier: MIT
//
// Forward kinematics of the welcome's skeleton for many agents at once, in flat typed arrays:
// a joint's world position is its parent's plus the parent's world rotation applied to the
// joint's rest offset; its world rotation is the parent's times its local one (the hips' is
// already world). Parents come before children, so one pass in joint order suffices.

export class Skeleton {
  constructor(joints) {
    this.count = joints.length;
    this.names = joints.map((j) => j.name);
    this.parents = Int32Array.from(joints, (j) => (j.parent === null ? -1 : this.index(j.parent)));
    this.offsets = Float32Array.from(joints.flatMap((j) => j.offset));
    this.ends = joints.map((j) => j.end ?? null); // the leaves' bone ends, in their rest frame
  }

  index(name) {
    return this.names.indexOf(name);
  }

  end(name) {
    return this.ends[this.index(name)];
  }
}

// Rotates (x, y, z) by the unit quaternion q[o..o+3] and adds it to out[p..p+2] + base.
function rotateAdd(q, o, x, y, z, base, b, out, p) {
  const qx = q[o], qy = q[o + 1], qz = q[o + 2], qw = q[o + 3];
  // v + 2w (q x v) + 2 q x (q x v)
  const tx = 2 * (qy * z - qz * y), ty = 2 * (qz * x - qx * z), tz = 2 * (qx * y - qy * x);
  out[p] = base[b] + x + qw * tx + (qy * tz - qz * ty);
  out[p + 1] = base[b + 1] + y + qw * ty + (qz * tx - qx * tz);
  out[p + 2] = base[b + 2] + z + qw * tz + (qx * ty - qy * tx);
}

// out[p..p+3] = a[i..i+3] * b[j..j+3]
function multiply(a, i, b, j, out, p) {
  const ax = a[i], ay = a[i + 1], az = a[i + 2], aw = a[i + 3];
  const bx = b[j], by = b[j + 1], bz = b[j + 2], bw = b[j + 3];
  out[p] = aw * bx + ax * bw + ay * bz - az * by;
  out[p + 1] = aw * by - ax * bz + ay * bw + az * bx;
  out[p + 2] = aw * bz + ax * by - ay * bx + az * bw;
  out[p + 3] = aw * bw - ax * bx - ay * by - az * bz;
}

// World positions (agent i, joint j at 3 (i J + j)) and rotations (at 4 (i J + j)) of a pose
// {count, roots, rots}; the buffers grow as needed and are reused from frame to frame.
export class WorldPose {
  constructor(skeleton) {
    this.skeleton = skeleton;
    this.count = 0;
    this.positions = new Float32Array(0);
    this.rotations = new Float32Array(0);
  }

  solve(pose) {
    const { count: J, parents, offsets } = this.skeleton;
    const n = pose.count;
    if (this.positions.length < n * J * 3) {
      const capacity = Math.max(n, 2 * (this.positions.length / (J * 3)));
      this.positions = new Float32Array(capacity * J * 3);
      this.rotations = new Float32Array(capacity * J * 4);
    }
    const pos = this.positions, rot = this.rotations, local = pose.rots;
    for (let i = 0; i < n; i++) {
      for (let j = 0; j < J; j++) {
        const k = i * J + j, parent = parents[j];
        if (parent < 0) {
          for (let c = 0; c < 3; c++) pos[3 * k + c] = pose.roots[3 * i + c];
          for (let c = 0; c < 4; c++) rot[4 * k + c] = local[4 * k + c];
          continue;
        }
        const pk = i * J + parent;
        rotateAdd(rot, 4 * pk, offsets[3 * j], offsets[3 * j + 1], offsets[3 * j + 2], pos, 3 * pk, pos, 3 * k);
        multiply(rot, 4 * pk, local, 4 * k, rot, 4 * k);
      }
    }
    this.count = n;
  }
}
