// SPDX-License-Identifier: MIT
//
// Crowd mode: agents c1..cN on rings around a centre (1.6 m apart, the nearest ring 2 m out),
// each sent to random goals within GOAL_RADIUS_M of that centre, again and again, with a short
// pause after each reach. The client paces requests (40 a second), so a big crowd takes a few
// seconds to appear; `status` says how far it is.

const SPACING_M = 1.6;
const FIRST_RING_M = 2;
const GOAL_RADIUS_M = 10;

function ringPositions(n, [cx, cz]) {
  const out = [];
  for (let ring = 0; out.length < n; ring++) {
    const radius = FIRST_RING_M + ring * SPACING_M;
    const slots = Math.floor((2 * Math.PI * radius) / SPACING_M);
    for (let k = 0; k < slots && out.length < n; k++) {
      const a = ((k + (ring % 2) / 2) / slots) * 2 * Math.PI;
      out.push([cx + radius * Math.sin(a), cz + radius * Math.cos(a)]);
    }
  }
  return out;
}

export class Crowd {
  // sendGoal(id, target): sends a goal, resolves or rejects with its reply. height: of goals.
  // isSelected(id): the user steers that one; it gets no random goals.
  constructor({ client, sendGoal, height, isSelected }) {
    this.client = client;
    this.sendGoal = sendGoal;
    this.height = height;
    this.isSelected = isSelected;
    this.ids = new Set();
    this.center = [0, 0];
    this.status = '';
    this._timers = new Map();
    this._work = Promise.resolve();
  }

  // Replaces the crowd by one of n agents around `center` (n = 0: none); requests run one
  // change after another. Resolves when every spawn (and despawn) has been answered.
  set(n, center) {
    this._work = this._work.then(() => this._apply(n, center));
    return this._work;
  }

  // The session was lost with its agents: forget them.
  reset() {
    for (const timer of this._timers.values()) clearTimeout(timer);
    this._timers.clear();
    this.ids.clear();
    this.status = '';
  }

  has(id) {
    return this.ids.has(id);
  }

  // An agent reached its goal: a crowd member gets a new one after a pause of 0.5 to 2.5 s.
  reached(id) {
    if (!this.ids.has(id) || this.isSelected(id)) return;
    clearTimeout(this._timers.get(id));
    this._timers.set(id, setTimeout(() => {
      this._timers.delete(id);
      if (this.ids.has(id) && !this.isSelected(id)) this._wander(id);
    }, 500 + Math.random() * 2000));
  }

  _wander(id) {
    const r = GOAL_RADIUS_M * Math.sqrt(Math.random()), a = Math.random() * 2 * Math.PI;
    const target = [this.center[0] + r * Math.sin(a), this.height, this.center[1] + r * Math.cos(a)];
    // A goal lost to a reconnect or a despawn is of no consequence for a wanderer.
    this.sendGoal(id, target).catch(() => {});
  }

  async _apply(n, center) {
    if (this.ids.size > 0) {
      const ids = [...this.ids];
      this.reset();
      let done = 0;
      this.status = `despawning 0/${ids.length}`;
      await Promise.allSettled(ids.map((id) => this.client.despawn(id).finally(() => {
        this.status = `despawning ${++done}/${ids.length}`;
      })));
      this.status = '';
    }
    if (n <= 0) return;
    this.center = center;
    let done = 0, failed = 0;
    this.status = `spawning 0/${n}`;
    const spawns = ringPositions(n, center).map(([x, z], k) => {
      const id = `c${k + 1}`;
      this.ids.add(id);
      const spawned = this.client.spawn(id, [x, z], (Math.random() * 2 - 1) * Math.PI)
        .catch((err) => {
          // Already there (a joined session may have it): it is one of ours all the same.
          if (err.code === 'duplicate_id') return;
          this.ids.delete(id);
          failed++;
        })
        .finally(() => {
          this.status = `spawning ${++done}/${n}` + (failed ? ` (${failed} failed)` : '');
        });
      // Queued right behind its spawn, so the crowd starts walking while it grows.
      this._wander(id);
      return spawned;
    });
    await Promise.all(spawns);
    this.status = failed ? `${n - failed} agents, ${failed} failed to spawn` : `${n} agents`;
  }
}
