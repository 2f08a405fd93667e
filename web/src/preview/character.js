// SPDX-License-Identifier: MIT
//
// Draws the bodies of all agents with instanced capsules, one per body segment, and soft round
// shadows under them: a crowd of hundreds costs the same few draw calls as one agent. Each
// capsule hangs off one joint: it runs between two points given in that joint's frame, so it
// follows the joint's world rotation, twist included. Agents far from the camera are drawn by a
// second InstancedMesh of coarser capsules and without the small segments, which keeps the
// vertex count of a big crowd low enough for weak or software renderers; the selected agent is
// always drawn in full detail, in the first slot of the detailed mesh, so that the colours of
// every slot stay fixed.

import {
  CapsuleGeometry, CircleGeometry, Color, InstancedBufferAttribute, Matrix4, MeshBasicMaterial,
  MeshLambertMaterial, Quaternion, Vector3,
} from 'three';
import { replaceInstances } from './instances.js';

const BODY = new Color('#8796ab');
const SELECTED = new Color('#e8843c');
// Left limbs a shade lighter and right ones a shade darker, to read the gait at a glance.
const SHADE = { l: 1.08, r: 0.84, c: 1 };
const DETAIL_M = 10; // agents nearer the camera than this are drawn in full detail

// The body plan: [joint, from, to, radius, width (across, default radius), side, detail]. `to`
// of a joint's child is the child's rest offset; the leaves (head, hands, feet) have no child:
// hands and feet end where the welcome's `end` says (else a typical length on along the forearm
// and the ankle's +Z, the canonical rest pose), the feet with their soles at the ankle's height
// (primd puts the lowest of the ankle and its toe end on the floor); the head sits above the
// neck. detail: drawn only up close.
function bodyPlan(skeleton) {
  const offset = (name) => Array.from(skeleton.offsets.subarray(3 * skeleton.index(name), 3 * skeleton.index(name) + 3));
  const along = (name, length) => {
    const [x, y, z] = offset(name), norm = Math.hypot(x, y, z);
    return [(x / norm) * length, (y / norm) * length, (z / norm) * length];
  };
  const plan = [
    ['hips', [0.075, -0.03, -0.005], [-0.075, -0.03, -0.005], 0.1, 0.1, 'c', true],
    ['hips', [0, 0, -0.01], offset('spine'), 0.1, 0.13, 'c'],
    ['spine', [0, 0, 0], offset('chest'), 0.1, 0.135, 'c'],
    ['chest', [0, 0.03, 0], [0, 0.16, 0], 0.11, 0.16, 'c'],
    ['neck', [0, 0, 0], offset('head'), 0.045, 0.045, 'c'],
    ['head', [0, 0.085, 0.02], [0, 0.115, 0.02], 0.1, 0.09, 'c'],
    ['head', [0, 0.09, 0.1], [0, 0.09, 0.125], 0.018, 0.018, 'c', true], // the nose: which way it faces
  ];
  for (const s of ['l', 'r']) {
    const sign = Math.sign(offset(`${s}_shoulder`)[0]);
    plan.push(
      ['chest', [0.04 * sign, 0.15, 0], offset(`${s}_shoulder`), 0.055, 0.055, s, true],
      [`${s}_shoulder`, [0, 0, 0], offset(`${s}_elbow`), 0.048, 0.048, s],
      [`${s}_elbow`, [0, 0, 0], offset(`${s}_wrist`), 0.04, 0.04, s],
      [`${s}_wrist`, [0, 0, 0], skeleton.end(`${s}_wrist`) ?? along(`${s}_wrist`, 0.12), 0.032, 0.032, s, true],
      [`${s}_hip`, [0, 0, 0], offset(`${s}_knee`), 0.075, 0.075, s],
      [`${s}_knee`, [0, 0, 0], offset(`${s}_ankle`), 0.055, 0.055, s],
      [`${s}_ankle`, [0, 0.025, -0.03], [0, 0.025, (skeleton.end(`${s}_ankle`)?.[2] ?? 0.18) - 0.03], 0.03, 0.045, s],
    );
  }
  const up = new Vector3(0, 1, 0);
  return plan.map(([joint, from, to, radius, width, side, detail = false]) => {
    const a = new Vector3(...from), b = new Vector3(...to);
    const dir = b.clone().sub(a);
    return {
      joint: skeleton.index(joint),
      mid: a.clone().add(b).multiplyScalar(0.5),
      align: new Quaternion().setFromUnitVectors(up, dir.clone().normalize()),
      halfLength: dir.length() / 2 / radius, // in units of the capsule's y scale (its radius)
      scale: new Vector3(width, radius, radius),
      side,
      detail,
    };
  });
}

// A unit sphere split at its equator; the vertex shader pushes the two halves apart by each
// instance's halfLength, which gives round caps at any length (a scaled capsule would squash
// them).
function capsuleMaterial() {
  const material = new MeshLambertMaterial();
  material.onBeforeCompile = (shader) => {
    shader.vertexShader = shader.vertexShader
      .replace('#include <common>', '#include <common>\nattribute float halfLength;')
      .replace('#include <begin_vertex>', '#include <begin_vertex>\ntransformed.y += sign(transformed.y) * halfLength;');
  };
  return material;
}

const _m = new Matrix4(), _q = new Quaternion(), _p = new Vector3(), _v = new Vector3();
const _zero = new Matrix4().makeScale(0, 0, 0), _color = new Color();

// One InstancedMesh drawing `plan` (a list of segments) for up to `capacity` agents; with
// `selectedFirst`, agent slot 0 is painted as the selected one.
class Layer {
  constructor(scene, material, plan, capSegments, radialSegments, selectedFirst) {
    this.scene = scene;
    this.material = material;
    this.plan = plan;
    this.selectedFirst = selectedFirst;
    this.tessellation = [capSegments, radialSegments];
    this.capacity = 0;
    this.mesh = null;
    this.n = 0;
  }

  dispose() {
    if (!this.mesh) return;
    this.scene.remove(this.mesh);
    this.mesh.geometry.dispose();
    this.mesh.dispose();
    this.mesh = null;
  }

  build(capacity) {
    this.dispose();
    const S = this.plan.length;
    const geometry = new CapsuleGeometry(1, 0.002, ...this.tessellation);
    const halfLengths = new Float32Array(capacity * S);
    for (let k = 0; k < halfLengths.length; k++) halfLengths[k] = this.plan[k % S].halfLength;
    geometry.setAttribute('halfLength', new InstancedBufferAttribute(halfLengths, 1));
    this.mesh = replaceInstances(this.scene, null, geometry, this.material, capacity * S);
    for (let k = 0; k < capacity * S; k++)
      this.mesh.setColorAt(k, _color.copy(this.selectedFirst && k < S ? SELECTED : BODY).multiplyScalar(SHADE[this.plan[k % S].side]));
    this.capacity = capacity;
  }

  get full() {
    return this.n === this.capacity;
  }

  // Writes agent i of `world` into the next slot (i < 0: an empty slot); the caller checks
  // that the layer is not full.
  add(world, i) {
    const S = this.plan.length, J = world.skeleton.count, matrices = this.mesh.instanceMatrix.array;
    for (let s = 0; s < S; s++) {
      const at = 16 * (this.n * S + s);
      if (i < 0) {
        _zero.toArray(matrices, at);
        continue;
      }
      const seg = this.plan[s], k = i * J + seg.joint;
      _q.fromArray(world.rotations, 4 * k);
      _p.fromArray(world.positions, 3 * k).add(_v.copy(seg.mid).applyQuaternion(_q));
      _q.multiply(seg.align);
      _m.compose(_p, _q, seg.scale).toArray(matrices, at);
    }
    this.n++;
  }

  // After the adds of one animation frame.
  finish() {
    this.mesh.count = this.n * this.plan.length;
    this.mesh.instanceMatrix.needsUpdate = true;
    this.n = 0;
  }
}

export class Bodies {
  constructor(scene) {
    this.scene = scene;
    this.material = capsuleMaterial();
    this.shadowGeometry = new CircleGeometry(0.32, 16).rotateX(-Math.PI / 2);
    this.shadowMaterial = new MeshBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.18, depthWrite: false });
    this.shadows = null;
    this.layers = null;
  }

  setSkeleton(skeleton) {
    const plan = bodyPlan(skeleton);
    for (const layer of this.layers ?? []) layer.dispose();
    this.layers = [
      new Layer(this.scene, this.material, plan, 4, 12, true),
      new Layer(this.scene, this.material, plan.filter((seg) => !seg.detail), 1, 6, false),
    ];
    this.layers[0].build(8);
    this.layers[1].build(256);
    this._buildShadows(256);
  }

  _buildShadows(capacity) {
    this.shadows = replaceInstances(this.scene, this.shadows, this.shadowGeometry, this.shadowMaterial, capacity);
    this.shadows.renderOrder = -1;
  }

  // Draws `world` (a solved WorldPose) seen from `eye` (a Vector3); selected: the index of the
  // highlighted agent, or -1. Returns how many agents it drew (all of them).
  draw(world, selected, eye) {
    const n = world.count, J = world.skeleton.count, [near, far] = this.layers;
    if (n > far.capacity) far.build(2 * n); // the coarse layer can take everyone
    if (n > this.shadows.instanceMatrix.count) this._buildShadows(2 * n);
    const pos = world.positions, shadows = this.shadows.instanceMatrix.array;
    near.add(world, selected);
    for (let i = 0; i < n; i++) {
      const x = pos[3 * i * J], z = pos[3 * i * J + 2];
      _m.makeTranslation(x, 0.002, z).toArray(shadows, 16 * i);
      if (i === selected) continue;
      const dx = x - eye.x, dy = pos[3 * i * J + 1] - eye.y, dz = z - eye.z;
      (dx * dx + dy * dy + dz * dz < DETAIL_M * DETAIL_M && !near.full ? near : far).add(world, i);
    }
    const drawn = near.n + far.n - (selected < 0 ? 1 : 0);
    near.finish();
    far.finish();
    this.shadows.count = n;
    this.shadows.instanceMatrix.needsUpdate = true;
    return drawn;
  }
}
