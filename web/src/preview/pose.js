// SPDX-License-Identifier: MIT
//
// The pose drawn in one animation frame: the newest two frames blended by time, so that motion
// stays even when the display's refresh and the session's tick rate beat against each other.
// Agents are matched by position in the frame (the server keeps their order); an agent whose
// slot changed between the two frames is drawn as in the newer one.

import { JOINTS } from '../prim-client.js';

export class PoseBlender {
  constructor() {
    this.count = 0;
    this.ids = [];
    this.roots = new Float32Array(0);
    this.rots = new Float32Array(0);
  }

  // alpha: 0 = prev, 1 = cur. Without a usable prev the pose is cur itself (no copy).
  blend(prev, cur, alpha) {
    this.count = cur.count;
    this.ids = cur.ids;
    if (!prev || alpha >= 1 || prev.count === 0) {
      this.roots = cur.roots;
      this.rots = cur.rots;
      return this;
    }
    if (!this._roots || this._roots.length < cur.roots.length) {
      this._roots = new Float32Array(cur.roots.length * 2);
      this._rots = new Float32Array(cur.rots.length * 2);
    }
    const roots = this._roots, rots = this._rots, a = Math.max(alpha, 0), b = 1 - a;
    for (let i = 0; i < cur.count; i++) {
      const same = i < prev.count && prev.ids[i] === cur.ids[i];
      for (let c = 3 * i; c < 3 * i + 3; c++)
        roots[c] = same ? b * prev.roots[c] + a * cur.roots[c] : cur.roots[c];
      for (let q = 4 * JOINTS * i; q < 4 * JOINTS * (i + 1); q += 4) {
        if (!same) {
          for (let c = 0; c < 4; c++) rots[q + c] = cur.rots[q + c];
          continue;
        }
        // Normalised lerp along the shorter arc: close enough to slerp a tick apart.
        const p = prev.rots, n = cur.rots;
        const s = p[q] * n[q] + p[q + 1] * n[q + 1] + p[q + 2] * n[q + 2] + p[q + 3] * n[q + 3] < 0 ? -b : b;
        const x = s * p[q] + a * n[q], y = s * p[q + 1] + a * n[q + 1];
        const z = s * p[q + 2] + a * n[q + 2], w = s * p[q + 3] + a * n[q + 3];
        const inv = 1 / Math.sqrt(x * x + y * y + z * z + w * w);
        rots[q] = x * inv;
        rots[q + 1] = y * inv;
        rots[q + 2] = z * inv;
        rots[q + 3] = w * inv;
      }
    }
    this.roots = roots;
    this.rots = rots;
    return this;
  }
}
