// SPDX-License-Identifier: MIT
//
// The mouse (or touch) on the canvas. A press that moves less than CLICK_PX before its release
// is a click: on the floor it sets the goal (or picks an agent, when pickAgent finds one). A
// press on the goal drags it over the floor, sending it at most every DRAG_SEND_MS and once
// more on release, so the agent replans as it goes. Every other drag is the orbit controls'.
// The listeners capture on the window, ahead of the controls' own on the canvas.

import { Vector3 } from 'three';

const CLICK_PX = 5;
const DRAG_SEND_MS = 200;

export class Pointer {
  // handlers: floorClick(x, z); pickAgent(clientX, clientY) -> true when it took the click;
  // moveGoal(x, z): the marker follows the pointer; sendGoal(x, z): the goal goes out.
  constructor(view, goal, handlers) {
    this.view = view;
    this.goal = goal;
    this.handlers = handlers;
    this._press = null; // {id, x, y} of a press that may become a click
    this._drag = null; // {id, sentAt, timer, x, z} while the goal is dragged
    this._point = new Vector3();
    const canvas = view.canvas;
    window.addEventListener('pointerdown', (e) => this._down(e), true);
    window.addEventListener('pointerup', (e) => this._up(e), true);
    canvas.addEventListener('pointermove', (e) => this._move(e));
    canvas.addEventListener('pointercancel', (e) => this._up(e));
  }

  _down(e) {
    if (e.target !== this.view.canvas || !e.isPrimary || e.button !== 0) return;
    if (this.goal.hit(this.view.ray(e.clientX, e.clientY))) {
      e.stopPropagation(); // not an orbit
      this.view.controls.enabled = false;
      this.view.canvas.setPointerCapture(e.pointerId);
      this._drag = { id: e.pointerId, sentAt: 0, timer: 0, x: 0, z: 0 };
      return;
    }
    this._press = { id: e.pointerId, x: e.clientX, y: e.clientY };
  }

  _move(e) {
    const drag = this._drag;
    if (!drag || e.pointerId !== drag.id) return;
    const p = this.view.floorPoint(e.clientX, e.clientY, this._point);
    if (!p) return;
    drag.x = p.x;
    drag.z = p.z;
    this.handlers.moveGoal(p.x, p.z);
    const wait = drag.sentAt + DRAG_SEND_MS - performance.now();
    if (wait <= 0) this._send();
    else if (!drag.timer) drag.timer = setTimeout(() => this._send(), wait);
  }

  _send() {
    const drag = this._drag;
    clearTimeout(drag.timer);
    drag.timer = 0;
    drag.sentAt = performance.now();
    this.handlers.sendGoal(drag.x, drag.z);
  }

  _up(e) {
    const drag = this._drag;
    if (drag && e.pointerId === drag.id) {
      if (drag.sentAt > 0) this._send(); // moved: once more where it was let go
      this._drag = null;
      this.view.controls.enabled = true;
      return;
    }
    const press = this._press;
    if (!press || e.pointerId !== press.id || e.type !== 'pointerup') return;
    this._press = null;
    if (Math.hypot(e.clientX - press.x, e.clientY - press.y) >= CLICK_PX) return;
    if (this.handlers.pickAgent(e.clientX, e.clientY)) return;
    const p = this.view.floorPoint(e.clientX, e.clientY, this._point);
    if (p) this.handlers.floorClick(p.x, p.z);
  }
}
