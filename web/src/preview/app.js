// SPDX-License-Identifier: MIT
//
// The page's state and its wiring: the client's messages in, the pose drawn every animation
// frame, the mouse's goals out, crowd mode, the panel, and the hooks of the end-to-end tests.

import { PrimClient } from '../prim-client.js';
import { Bodies } from './character.js';
import { DEFAULT_CROWD, discoverStream, fetchReachHeight } from './config.js';
import { Crowd } from './crowd.js';
import { Footprints } from './footprints.js';
import { GoalDots, GoalMarker } from './goal.js';
import { Pointer } from './pointer.js';
import { PoseBlender } from './pose.js';
import { PlanProgress } from './progress.js';
import { Skeleton, WorldPose } from './skeleton.js';
import { FrameTiming } from './timing.js';

const MAIN_ID = 'a1';
const FIRST_GOAL_AHEAD_M = 3;
const FIRST_GOAL_DELAY_MS = 1000;
const PICK_PX = 24; // how near (on screen) to an agent's hips a click selects it, crowd mode
const SLOW_FRAME_S = 0.1; // a frame slower than this to draw may yield to the stream
const CROWD_VIEW_M = 22; // camera distance in crowd mode
const SINGLE_VIEW_M = 6;

function errorText(err) {
  return err.code ? `${err.code}: ${err.message}` : String(err.message ?? err);
}

export class Preview {
  // view: a View (scene.js); options: readOptions() of config.js; panel: a Panel.
  constructor(view, options, panel) {
    this.view = view;
    this.options = options;
    this.panel = panel;
    this.state = 'connecting';
    this.ready = false;
    this.client = null;
    this.crowd = null;
    this.selectedId = MAIN_ID;
    this.framesRendered = 0;
    this.renderedAgents = 0;
    this.poseMs = 0;
    this.reachHeight = null;
    this.spawnedIn = null; // the session a1 was spawned in
    this.userSteered = false; // the user set a goal: no automatic first one any more
    this.goals = new Map(); // id -> [x, y, z]: the agent's goal, kept after the reach
    this.walking = new Map(); // id -> [x, y, z]: goals not yet reached
    this.message = '';
    this.prev = null; // the newest frame, and the one before
    this.cur = null;
    this.skeleton = null;
    this.world = null;

    this.timing = new FrameTiming();
    this.progress = new PlanProgress();
    this.blender = new PoseBlender();
    this.bodies = new Bodies(view.scene);
    this.goalMarker = new GoalMarker(view.scene);
    this.goalDots = new GoalDots(view.scene);
    this.footprints = new Footprints(view.scene);
    this._lastRenderS = performance.now() / 1000;
    this._rendered = false;
    this._resumeS = 0;
    this._lostBefore = 0;

    new Pointer(view, this.goalMarker, {
      floorClick: (x, z) => this.steer(x, z),
      pickAgent: (x, y) => this.pickAgent(x, y),
      moveGoal: (x, z) => this.goalMarker.show([x, this.reachHeight, z]),
      sendGoal: (x, z) => this.steer(x, z),
    });
    panel.onButton('crowd', () => this.setCrowd(options.crowd || DEFAULT_CROWD).catch((err) => this.say(errorText(err))));
    panel.onButton('single', () => this.setCrowd(0).catch((err) => this.say(errorText(err))));
    setInterval(() => this.updatePanel(), 250);
    this._draw = () => this.draw(); // one closure for every animation frame
    requestAnimationFrame(this._draw);
  }

  // The global of the end-to-end tests (window.primPreview): live values, read when asked.
  hooks() {
    const app = this;
    return {
      get state() { return app.state; },
      get ready() { return app.ready; },
      get client() { return app.client; },
      get selectedId() { return app.selectedId; },
      get agentCount() { return app.cur?.count ?? 0; },
      get renderedAgents() { return app.renderedAgents; },
      get framesRendered() { return app.framesRendered; },
      get poseMs() { return app.poseMs; },
      get lastGoal() { return app.goals.get(app.selectedId) ?? null; },
      root: (id) => app.root(id),
      worldToScreen: ([x, y, z]) => app.view.worldToScreen(x, y, z),
      setCrowd: (n) => app.setCrowd(n),
    };
  }

  say(text) {
    this.message = text;
  }

  root(id) {
    const frame = this.cur;
    const i = frame ? frame.indexOf(id) : -1;
    return i < 0 ? null : Array.from(frame.roots.subarray(3 * i, 3 * i + 3));
  }

  // ---- The connection --------------------------------------------------------------------

  async connect() {
    const { options } = this;
    const [stream, reachHeight] = await Promise.all([discoverStream(options), fetchReachHeight(options.token)]);
    this.reachHeight = reachHeight;
    if (stream.tokenRequired && !options.token) this.say('this primd requires a token: add ?token=… to the address');
    const client = new PrimClient(stream.url, {
      format: options.format,
      session: options.session,
      secret: options.secret,
      token: options.token,
    });
    this.client = client;
    this.crowd = new Crowd({
      client,
      sendGoal: (id, target) => this.sendGoal(id, target),
      height: reachHeight,
      isSelected: (id) => id === this.selectedId,
    });
    client.addEventListener('state', (e) => {
      this.state = e.detail;
    });
    client.addEventListener('welcome', (e) => this.welcomed(e.detail));
    client.addEventListener('frame', (e) => this.received(e.detail));
    client.addEventListener('replanned', (e) => this.showPlan(e.detail, this.goals.get(e.detail.id) ?? null));
    client.addEventListener('reached', (e) => this.reached(e.detail.id));
    client.addEventListener('despawned', (e) => {
      this.walking.delete(e.detail.id);
      this.goals.delete(e.detail.id);
      this.showGoalDots();
    });
    client.addEventListener('error', (e) => this.say(errorText(e.detail)));
    try {
      await client.connect();
    } catch (err) {
      // The client goes on trying (state "reconnecting"); say why the first attempt failed.
      this.say(errorText(err));
    }
  }

  welcomed(welcome) {
    this.skeleton = new Skeleton(welcome.skeleton.joints);
    this.world = new WorldPose(this.skeleton);
    this.bodies.setSkeleton(this.skeleton);
    this.timing.reset(); // t may have started over
    this.prev = this.cur = null;
    if (welcome.session !== this.spawnedIn) this.spawnMain(welcome.session);
  }

  // Spawns a1 in a session it is not in yet (the first, or a new one after the old one ended).
  async spawnMain(session) {
    this.ready = false;
    this.crowd.reset(); // a new session has none of the old agents
    this.walking.clear();
    this.select(MAIN_ID);
    this.showGoalDots();
    let fresh = true;
    try {
      await this.client.spawn(MAIN_ID, [0, 0]);
    } catch (err) {
      if (err.code !== 'duplicate_id') {
        this.say(`spawn failed: ${errorText(err)}`);
        return;
      }
      fresh = false; // a joined session already has it
    }
    const first = this.spawnedIn === null;
    this.spawnedIn = session;
    this.ready = true;
    if (fresh && !this.userSteered)
      setTimeout(() => {
        if (!this.userSteered && this.spawnedIn === session)
          this.sendGoal(MAIN_ID, [0, this.reachHeight, FIRST_GOAL_AHEAD_M]).catch(() => {});
      }, FIRST_GOAL_DELAY_MS);
    if (first && this.options.crowd > 0) this.setCrowd(this.options.crowd).catch((err) => this.say(errorText(err)));
  }

  received(frame) {
    this.timing.add(frame.t, performance.now() / 1000);
    this.prev = this.cur;
    this.cur = frame;
    const i = frame.indexOf(this.selectedId);
    if (i >= 0) this.progress.observe(frame.actions[i], frame.phases[i]);
  }

  reached(id) {
    this.walking.delete(id);
    this.showGoalDots();
    if (id === this.selectedId) {
      this.progress.clear();
      this.footprints.clear();
    }
    this.crowd.reached(id);
  }

  // ---- Goals and plans -------------------------------------------------------------------

  // Resolves with the plan; a refused goal is said in the panel (for the selected agent), the
  // previous one is kept, and the promise rejects.
  sendGoal(id, target) {
    const previous = this.goals.get(id);
    this.goals.set(id, target);
    this.walking.set(id, target);
    if (id === this.selectedId) this.goalMarker.show(target);
    this.showGoalDots();
    return this.client.goal(id, target).then(
      (plan) => this.showPlan(plan, target),
      (err) => {
        if (this.goals.get(id) === target) {
          if (previous) this.goals.set(id, previous);
          else this.goals.delete(id);
          this.walking.delete(id);
          if (id === this.selectedId) this.goalMarker.show(previous ?? null);
          this.showGoalDots();
        }
        if (id === this.selectedId) this.say(`goal refused: ${errorText(err)}`);
        throw err;
      },
    );
  }

  // A goal from the mouse, on the floor point (x, z), at the model's typical reach height.
  steer(x, z) {
    if (!this.ready) return;
    this.userSteered = true;
    this.say('');
    this.sendGoal(this.selectedId, [x, this.reachHeight, z]).catch(() => {}); // said in the panel
  }

  // Footprints and progress for the selected agent's plan; target: where it goes, or null.
  showPlan(plan, target) {
    const frame = this.cur;
    const i = plan.id === this.selectedId && frame ? frame.indexOf(plan.id) : -1;
    if (i < 0) return;
    this.progress.setPlan(plan.actions, frame.actions[i]);
    const x = frame.roots[3 * i], z = frame.roots[3 * i + 2];
    let dx, dz;
    if (target && Math.hypot(target[0] - x, target[2] - z) > 1e-3) {
      dx = target[0] - x;
      dz = target[2] - z;
    } else {
      // The goal is not known here (another viewer's): along the hips' heading (their +Z).
      const r = frame.rots, q = 68 * i;
      dx = 2 * (r[q] * r[q + 2] + r[q + 3] * r[q + 1]);
      dz = 1 - 2 * (r[q] * r[q] + r[q + 1] * r[q + 1]);
    }
    const norm = Math.hypot(dx, dz);
    this.footprints.show([x, z], [dx / norm, dz / norm], plan.actions, plan.step_lengths_m);
  }

  select(id) {
    const previous = this.selectedId;
    if (id === previous) return;
    this.selectedId = id;
    this.progress.clear();
    this.footprints.clear();
    this.goalMarker.show(this.goals.get(id) ?? null);
    this.showGoalDots();
    // A crowd member let go while it stood gets back to wandering.
    if (this.crowd.has(previous) && !this.walking.has(previous)) this.crowd.reached(previous);
  }

  // Small dots at the goals of the agents walking, but the selected one's (it has the marker).
  showGoalDots() {
    const targets = [];
    for (const [id, target] of this.walking) if (id !== this.selectedId) targets.push(target);
    this.goalDots.show(targets);
  }

  // In crowd mode, the agent whose hips are nearest the click on screen, within PICK_PX.
  pickAgent(clientX, clientY) {
    const frame = this.cur;
    if (!frame || !this.crowd || this.crowd.ids.size === 0) return false;
    let best = null, bestPx = PICK_PX;
    for (let i = 0; i < frame.count; i++) {
      const [sx, sy] = this.view.worldToScreen(frame.roots[3 * i], frame.roots[3 * i + 1], frame.roots[3 * i + 2]);
      const px = Math.hypot(sx - clientX, sy - clientY);
      if (px < bestPx) {
        bestPx = px;
        best = frame.ids[i];
      }
    }
    if (best === null) return false;
    this.select(best);
    return true;
  }

  // ---- Crowd mode ------------------------------------------------------------------------

  // n agents around a1 (n = 0: back to a1 alone); resolves once every spawn was answered.
  setCrowd(n) {
    if (!this.crowd) return Promise.reject(new Error('not connected yet'));
    const { view } = this;
    if (n > 0) view.zoomTo(Math.max(view.camera.position.distanceTo(view.controls.target), CROWD_VIEW_M));
    else if (this.crowd.has(this.selectedId)) this.select(MAIN_ID);
    const center = this.root(MAIN_ID) ?? [0, 0, 0];
    return this.crowd.set(n, [center[0], center[2]]).then(() => {
      if (n <= 0) view.zoomTo(SINGLE_VIEW_M);
    });
  }

  // ---- Drawing ---------------------------------------------------------------------------

  draw() {
    requestAnimationFrame(this._draw);
    const nowS = performance.now() / 1000;
    // A slow GPU (a software renderer, say) holds the page's thread after each frame drawn
    // until it is done. When that makes the stream lose frames, pause as long as that frame
    // took before drawing the next, so that the stream (and the paced requests) get their turn.
    if (this._rendered) {
      const cost = nowS - this._lastRenderS, lost = this.client?.framesLost ?? 0;
      this._resumeS = cost > SLOW_FRAME_S && lost > this._lostBefore ? nowS + cost : 0;
      this._lostBefore = lost;
    }
    this._rendered = false;
    if (nowS < this._resumeS) return;
    const dt = Math.min(nowS - this._lastRenderS, 0.1);
    this._lastRenderS = nowS;
    this._rendered = true;

    const { prev, cur, world, view } = this;
    let drawn = 0;
    if (cur && world) {
      const start = performance.now();
      // Shown a tick behind the quickest arrival, so that the newer frame is usually in hand.
      const tick = 1 / this.client.welcome.rate_hz;
      const alpha = prev && cur.t > prev.t ? (nowS - this.timing.offset - tick - prev.t) / (cur.t - prev.t) : 1;
      world.solve(this.blender.blend(prev, cur, alpha));
      const selected = cur.indexOf(this.selectedId);
      drawn = this.bodies.draw(world, selected, view.camera.position);
      if (selected >= 0) {
        const r = 3 * selected * this.skeleton.count;
        view.follow(world.positions[r], world.positions[r + 2], dt);
      }
      // The page's own share of a frame (blending, kinematics, instance matrices), apart from
      // what the GPU takes to draw them; a running mean over about 30 frames.
      this.poseMs += (performance.now() - start - this.poseMs) / 30;
    }
    view.render();
    this.renderedAgents = drawn;
    this.framesRendered++;
  }

  updatePanel() {
    const { client, cur: frame } = this;
    const { fps, latencyMs } = this.timing.stats(performance.now() / 1000);
    const i = frame ? frame.indexOf(this.selectedId) : -1;
    this.panel.set({
      state: this.state,
      session: client?.session ?? '–',
      fps: frame ? `${fps} /s received` : '–',
      dropped: String(client?.framesLost ?? 0),
      latency: latencyMs === null ? '–' : `${latencyMs.toFixed(1)} ms`,
      agents: String(frame?.count ?? 0),
      selected: this.selectedId,
      action: i >= 0 ? frame.actions[i] : '–',
      phase: i >= 0 ? frame.phases[i].toFixed(2) : '–',
      step: this.progress.text(),
      crowd: this.crowd?.status || 'off',
      message: this.message,
    });
  }
}
