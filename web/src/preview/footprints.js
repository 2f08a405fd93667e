// SPDX-License-Identifier: MIT
//
// The planned foot placements of the selected agent, as flat marks on the floor.
//
// APPROXIMATION drawn from the plan alone: the server sends the actions and the hips travel of
// each (step_lengths_m), not where the feet land. The marks are laid along the straight line
// from the agent's root when the plan arrived towards its goal (or along its heading when the
// goal is unknown). Each walking action runs from one left heel strike to the next, so a left
// print goes at the end of each action and a right one halfway through it, 0.1 m to each side
// of the line. The final reach does not move and gets none.

import { CircleGeometry, Color, Matrix4, MeshBasicMaterial, Quaternion, Vector3 } from 'three';
import { replaceInstances } from './instances.js';

const SIDE_M = 0.1;
const LEFT = new Color('#2f6fd0');
const RIGHT = new Color('#2fa0b8');

export class Footprints {
  constructor(scene) {
    this.scene = scene;
    this.geometry = new CircleGeometry(1, 20).rotateX(-Math.PI / 2);
    this.material = new MeshBasicMaterial({ transparent: true, opacity: 0.7, depthWrite: false });
    this.mesh = null;
    this._m = new Matrix4();
    this._q = new Quaternion();
    this._p = new Vector3();
    this._s = new Vector3(0.05, 1, 0.11); // an ellipse, long along the walking direction
    this._up = new Vector3(0, 1, 0);
    this._grow(64);
  }

  _grow(capacity) {
    this.mesh = replaceInstances(this.scene, this.mesh, this.geometry, this.material, capacity);
    this.mesh.setColorAt(0, LEFT); // creates instanceColor before the first draw
    this.mesh.renderOrder = -1;
  }

  // from: [x, z]; dir: [dx, dz] unit; actions, lengths: the plan's arrays.
  show(from, dir, actions, lengths) {
    const prints = [];
    let s = 0;
    actions.forEach((action, i) => {
      if (action === 'reach') return;
      prints.push([s + lengths[i] / 2, -1], [s + lengths[i], 1]);
      s += lengths[i];
    });
    if (prints.length > this.mesh.instanceMatrix.count) this._grow(2 * prints.length);
    const [dx, dz] = dir;
    // Facing +Z, the left is +X: the left of (dx, dz) is (dz, -dx).
    this._q.setFromAxisAngle(this._up, Math.atan2(dx, dz));
    prints.forEach(([along, side], k) => {
      this._p.set(from[0] + dx * along + side * SIDE_M * dz, 0.003, from[1] + dz * along - side * SIDE_M * dx);
      this.mesh.setMatrixAt(k, this._m.compose(this._p, this._q, this._s));
      this.mesh.setColorAt(k, side > 0 ? LEFT : RIGHT);
    });
    this.mesh.count = prints.length;
    this.mesh.instanceMatrix.needsUpdate = true;
    if (this.mesh.instanceColor) this.mesh.instanceColor.needsUpdate = true;
  }

  clear() {
    this.mesh.count = 0;
  }
}
