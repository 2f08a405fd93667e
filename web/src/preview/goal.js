// SPDX-License-Identifier: MIT
//
// The selected agent's goal: a ball at the target height on a thin stand with a ring on the
// floor, easy to grab (its pick volume is wider than it looks). The other agents' goals, in
// crowd mode, are small dots drawn as one InstancedMesh.

import {
  CylinderGeometry, Group, Matrix4, Mesh, MeshBasicMaterial, MeshStandardMaterial, RingGeometry,
  SphereGeometry,
} from 'three';
import { replaceInstances } from './instances.js';

const COLOR = '#d8343c';

export class GoalMarker {
  constructor(scene) {
    const material = new MeshStandardMaterial({ color: COLOR, roughness: 0.4 });
    this.ball = new Mesh(new SphereGeometry(0.07, 24, 16), material);
    this.stand = new Mesh(new CylinderGeometry(0.012, 0.012, 1, 8).translate(0, 0.5, 0), material);
    const ring = new Mesh(new RingGeometry(0.16, 0.22, 40).rotateX(-Math.PI / 2),
      new MeshBasicMaterial({ color: COLOR, transparent: true, opacity: 0.55, depthWrite: false }));
    ring.position.y = 0.004;
    // Invisible but raycast: three does not check material.visible when picking.
    this.pick = new Mesh(new CylinderGeometry(0.28, 0.28, 1, 12).translate(0, 0.5, 0),
      new MeshBasicMaterial({ visible: false }));
    this.group = new Group();
    this.group.add(this.ball, this.stand, ring, this.pick);
    this.group.visible = false;
    scene.add(this.group);
  }

  // target: [x, y, z] or null to hide it.
  show(target) {
    this.group.visible = target !== null;
    if (!target) return;
    const [x, y, z] = target;
    this.group.position.set(x, 0, z);
    this.ball.position.y = y;
    this.stand.scale.y = Math.max(y, 0.001);
    this.pick.scale.y = y + 0.15;
  }

  hit(raycaster) {
    return this.group.visible && raycaster.intersectObject(this.pick, false).length > 0;
  }
}

export class GoalDots {
  constructor(scene) {
    this.scene = scene;
    this.geometry = new SphereGeometry(0.05, 8, 6);
    this.material = new MeshBasicMaterial({ color: COLOR, transparent: true, opacity: 0.6 });
    this.mesh = null;
    this._m = new Matrix4();
    this._grow(256);
  }

  _grow(capacity) {
    this.mesh = replaceInstances(this.scene, this.mesh, this.geometry, this.material, capacity);
  }

  // targets: an array of [x, y, z].
  show(targets) {
    if (targets.length > this.mesh.instanceMatrix.count) this._grow(2 * targets.length);
    targets.forEach(([x, y, z], k) => this.mesh.setMatrixAt(k, this._m.makeTranslation(x, y, z)));
    this.mesh.count = targets.length;
    this.mesh.instanceMatrix.needsUpdate = true;
  }
}
