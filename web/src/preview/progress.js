// SPDX-License-Identifier: MIT
//
// Which action of the latest plan the selected agent is in. A plan lists the action under way
// first (primd includes it unless the agent stands, when the first is still to begin). Frames
// carry the current action and its phase but not its index in the plan, and successive steps
// share the name "step", so a new action is recognised by the name changing or the phase
// starting over.

export class PlanProgress {
  constructor() {
    this.clear();
  }

  clear() {
    this.actions = null;
    this.index = 0;
    this._begun = false;
    this._action = null;
    this._phase = 0;
  }

  // actions: of a plan or replanned message; current: the agent's action in the newest frame.
  setPlan(actions, current) {
    this.actions = actions;
    this.index = 0;
    this._begun = current !== 'stand' && current === actions[0];
  }

  observe(action, phase) {
    const changed = this._action !== null && (action !== this._action || phase < this._phase - 0.5);
    this._action = action;
    this._phase = phase;
    if (!this.actions || !changed || action === 'stand') return;
    if (this._begun) this.index = Math.min(this.index + 1, this.actions.length - 1);
    this._begun = true;
  }

  // "k of n" (1-based), or a dash without a plan.
  text() {
    return this.actions ? `${this.index + 1} of ${this.actions.length}` : '–';
  }
}
