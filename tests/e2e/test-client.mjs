// SPDX-License-Identifier: MIT
//
// web/src/prim-client.js against a real primd:
//   node --experimental-websocket test-client.mjs PRIMD SOURCE_ROOT OUTDIR
// A JSON viewer and a binary viewer of one session see the same frames as the same typed arrays,
// contacts and ground included; the joining viewer's snapshot; spawn, goal, plan and stop, the
// events with their frame's seq; errors reject with the server's code; a burst of requests larger than the
// server's rate budget is paced, not refused; a dropped connection (cut by a TCP proxy between
// client and daemon) rejoins the same session and finds its agent.
import net from 'node:net';
import { check, failed, startPrimd } from './primd.mjs';

const [primd, root, out] = process.argv.slice(2);
const { PrimClient, PrimError, JOINTS } = await import(`${root}/web/src/prim-client.js`);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// Resolves with the next event of that type whose detail passes the test.
function next(client, type, test = () => true, timeoutMs = 5000) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no ${type} within ${timeoutMs} ms`)), timeoutMs);
    const on = (e) => {
      if (!test(e.detail)) return;
      clearTimeout(timer);
      client.removeEventListener(type, on);
      resolve(e.detail);
    };
    client.addEventListener(type, on);
  });
}

async function rejection(promise) {
  try {
    await promise;
    return null;
  } catch (err) {
    return err;
  }
}

// A TCP relay to the daemon's stream port whose connections the test can cut.
function relay(port) {
  const sockets = new Set();
  const server = net.createServer((inbound) => {
    const outbound = net.connect(port, '127.0.0.1');
    for (const s of [inbound, outbound]) {
      sockets.add(s);
      s.on('error', () => {});
      s.on('close', () => sockets.delete(s));
    }
    inbound.pipe(outbound);
    outbound.pipe(inbound);
  });
  return new Promise((resolve) => {
    server.listen(0, '127.0.0.1', () =>
      resolve({
        port: server.address().port,
        cut: () => sockets.forEach((s) => s.destroy()),
        close: () => server.close(),
      }),
    );
  });
}

const d = await startPrimd({ primd, model: `${root}/models/default.json`, out });
try {
  // Two viewers, two formats, one session.
  const a = new PrimClient(d.stream, { format: 'json' });
  const welcome = await a.connect();
  check(a.state === 'open' && welcome.skeleton.joints.length === JOINTS, 'json viewer: welcome with 17 joints');
  check(/^[0-9a-f]{32}$/.test(a.secret ?? ''), `the creator keeps the new session's secret: ${a.secret}`);
  const b = new PrimClient(d.stream, { format: 'binary', session: a.session, secret: a.secret });
  const snapshot = next(b, 'snapshot');
  await b.connect();
  check(b.session === a.session && b.welcome.format === 'binary' && b.welcome.binary_version === 2,
    'binary viewer joins the same session, binary_version 2');
  const snap = await snapshot;
  check(Array.isArray(snap.agents) && snap.agents.length === 0 && Number.isInteger(snap.seq),
    `the joining viewer gets the session's snapshot: ${JSON.stringify(snap)}`);

  // Without the session's secret a client cannot join it: it is refused, and makes its own.
  const intruder = new PrimClient(d.stream, { session: a.session, secret: '0'.repeat(32) });
  const made = next(intruder, 'session', () => true, 5000);
  const refusal = await rejection(intruder.connect());
  const moved = await made;
  check(refusal?.code === 'unauthorized' && moved.previous === a.session && intruder.session !== a.session
    && intruder.state === 'open', `a wrong secret: ${refusal?.code}, then a session of its own`);
  intruder.close();

  const spawned = await a.spawn('w1', [0, 0]);
  check(spawned.id === 'w1', 'spawn resolves with spawned');
  const replanned = next(b, 'replanned', (m) => m.id === 'w1');
  const plan = await a.goal('w1', [0, 0.27, 3]);
  check(plan.actions.at(-1) === 'reach' && plan.actions.length === plan.step_lengths_m.length,
    `goal resolves with the plan: ${plan.actions.join(' ')}`);
  const theirs = await replanned;
  check(theirs.actions.join() === plan.actions.join() && Number.isInteger(plan.seq) && theirs.seq === plan.seq,
    `the other viewer gets it as replanned, with the plan's seq ${plan.seq}`);

  // Frames of both formats, kept by seq, over a second and a half of walking.
  const seen = { json: new Map(), binary: new Map() };
  a.addEventListener('frame', (e) => seen.json.set(e.detail.seq, e.detail));
  b.addEventListener('frame', (e) => seen.binary.set(e.detail.seq, e.detail));
  const lostBefore = a.framesLost;
  await sleep(1500);
  let compared = 0, equal = 0;
  for (const [seq, fj] of seen.json) {
    const fb = seen.binary.get(seq);
    if (!fb || fj.count === 0) continue;
    compared++;
    const same = fj.ids.join() === fb.ids.join() && fj.actions.join() === fb.actions.join()
      && fj.roots.every((v, i) => v === fb.roots[i]) && fj.rots.every((v, i) => v === fb.rots[i])
      && fj.phases.every((v, i) => v === fb.phases[i]) && fj.t === fb.t
      && fj.hasGround && fb.hasGround && fj.contacts.every((v, i) => v === fb.contacts[i])
      && fj.grounds.every((v, i) => v === fb.grounds[i]);
    if (same) equal++;
  }
  check(compared >= 60 && equal === compared, `json and binary frames are equal as typed arrays, contacts and ground too (${equal} of ${compared})`);
  const seqs = [...seen.json.keys()];
  // In order always; a tick or two may be lost to the machine's load (primd-test holds the
  // daemon to no gaps; this checks the client counts them).
  const inOrder = seqs.every((s, i) => i === 0 || s > seqs[i - 1]);
  const gaps = seqs.at(-1) - seqs[0] + 1 - seqs.length;
  check(inOrder && gaps <= seqs.length / 50 && a.framesLost - lostBefore === gaps,
    `a keeping-up viewer's frames come in order, ${gaps} lost of ${seqs.length + gaps}, as framesLost counts`);
  const frame = a.lastFrame;
  const i = frame.indexOf('w1');
  check(i >= 0 && frame.roots[3 * i + 2] > 0.2 && frame.actions[i] !== 'stand',
    `the agent walks: z = ${frame.roots[3 * i + 2].toFixed(2)} m, ${frame.actions[i]}`);
  let unit = true;
  for (let j = 0; j < JOINTS; j++) {
    const q = frame.rots.subarray((i * JOINTS + j) * 4, (i * JOINTS + j) * 4 + 4);
    unit &&= Math.abs(Math.hypot(...q) - 1) < 1e-5;
  }
  check(unit, 'every rotation is a unit quaternion');
  const speed = Math.max(...[...seen.binary.values()].filter((f) => f.count > 0)
    .map((f) => Math.hypot(f.grounds[5 * f.indexOf('w1') + 3], f.grounds[5 * f.indexOf('w1') + 4])));
  check(speed > 0.3, `the ground moves while the agent walks: up to ${speed.toFixed(2)} m/s`);

  // stop: the reply to its sender, the event to the other viewer, with the same seq.
  const theirStop = next(b, 'stopped', (m) => m.id === 'w1');
  const stopped = await a.stop('w1');
  check(stopped.type === 'stopped' && Number.isInteger(stopped.seq) && (await theirStop).seq === stopped.seq,
    `stop resolves with stopped at seq ${stopped.seq}, and the other viewer hears it`);
  const standing = await next(a, 'frame', (f) => f.actions[f.indexOf('w1')] === 'stand', 3000);
  check(standing.contacts.subarray(4 * standing.indexOf('w1'), 4 * standing.indexOf('w1') + 4).some((c) => c === 1),
    `stopped, it stands from seq ${standing.seq}`);

  // Errors reject with the server's code; the connection goes on.
  let err = await rejection(a.goal('nobody', [0, 0.27, 1]));
  check(err instanceof PrimError && err.code === 'unknown_agent', `unknown agent: ${err?.code}`);
  err = await rejection(a.goal('w1', [0, 5, 1]));
  check(err instanceof PrimError && err.code === 'unreachable', `a target 5 m high: ${err?.code}`);
  err = await rejection(a.spawn('w1', [1, 1]));
  check(err instanceof PrimError && err.code === 'duplicate_id', `a second w1: ${err?.code}`);

  // 150 spawns at once: beyond the server's burst of 100, paced so that none is refused.
  const t0 = performance.now();
  const results = await Promise.allSettled(
    Array.from({ length: 150 }, (_, k) => a.spawn(`c${k}`, [2 + (k % 15), 2 + Math.floor(k / 15)])),
  );
  const refused = results.filter((r) => r.status === 'rejected').map((r) => r.reason.code);
  check(refused.length === 0, `150 spawns at once are paced, none refused (${refused.slice(0, 3).join(' ')}), ${((performance.now() - t0) / 1000).toFixed(1)} s`);

  // A dropped connection rejoins its session and finds its agent.
  const r = await relay(d.ws);
  const c = new PrimClient(`ws://127.0.0.1:${r.port}/v1/stream`, { format: 'binary' });
  await c.connect();
  await c.spawn('walker', [-3, 0]);
  const session = c.session;
  const states = [];
  c.addEventListener('state', (e) => states.push(e.detail));
  r.cut();
  await next(c, 'welcome', () => true, 5000);
  const after = await next(c, 'frame', (f) => f.indexOf('walker') >= 0, 2000);
  check(states.join() === 'reconnecting,open' && c.session === session && after.indexOf('walker') >= 0,
    `after a cut: ${states.join(' -> ')}, same session, its agent still there`);
  // Requests queued while away go out once joined again.
  r.cut();
  await next(c, 'state', (st) => st === 'reconnecting');
  const queued = c.goal('walker', [-3, 0.27, 2]);
  const replan = await rejection(queued);
  check(replan === null, `a goal sent while reconnecting is delivered after the rejoin${replan ? `: ${replan.code}` : ''}`);
  c.close();
  r.close();

  a.close();
  b.close();
  check(a.state === 'closed', 'close() ends the client');
} finally {
  await d.stop();
}
process.exit(failed() ? 1 : 0);
