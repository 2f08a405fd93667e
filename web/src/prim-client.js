// SPDX-License-Identifier: MIT
//
// prim-client.js: a client of primd's WebSocket protocol v1 (proto/README.md) for browsers
// and Node.js 22+ (any global WebSocket). No dependencies; served by primd as /prim-client.js.
//
//   import { PrimClient } from './prim-client.js';
//   const prim = new PrimClient('ws://localhost:8081/v1/stream', { format: 'binary' });
//   prim.addEventListener('frame', (e) => draw(e.detail));   // a Frame, below
//   const welcome = await prim.connect();                    // hello -> welcome
//   await prim.spawn('alice', [0, 0]);                       // -> spawned
//   const plan = await prim.goal('alice', [0, 0.27, 3]);     // -> plan {seq, actions, step_lengths_m}
//
// Frames arrive as typed arrays whatever the format, so that a renderer reads JSON and binary
// frames alike (class Frame). Requests return promises settled by their reply (matched by `req`)
// or rejected with a PrimError carrying the server's error code. Sends are paced below the
// server's default budget (50 messages a second, bursts of 100) so that a crowd of spawns and
// goals is never answered `rate_limited`. When the connection drops, the client reconnects with
// growing delays and joins the same session again with the secret its welcome gave (a session
// outlives its last viewer by the server's linger time), so its agents are found where they
// walked to.
//
// Events (CustomEvent, the message or value in `detail`):
//   state      'connecting' | 'open' | 'reconnecting' | 'closed', after each change
//   welcome    the welcome message, after every (re)join
//   frame      a Frame
//   plan, replanned, reached, spawned, despawned, stopped, snapshot   the server's message
//   error      a PrimError for an error the server sent that answered no pending request
//   session    {previous, session}: the old session could not be joined (it ended, or the secret
//              was not its) and a new one was made

export const PROTOCOL = 'prim.v1';
export const JOINTS = 17;
export const ACTIONS = ['stand', 'start', 'step', 'adapt', 'reach'];

const BINARY_MAGIC = 0x314d5250; // "PRM1" little-endian
const HEADER_BYTES = 24;
const RECORD_FIXED_BYTES = 292; // u16 + u8 + u8 + f32 phase + f32[3] root + f32[17][4] rot
const GROUND_TAG = 0x31444e47; // "GND1": binary_version 2's section after the records
const GROUND_BYTES = 24; // an agent's: u8 contacts, u8[3], f32 x, z, yaw, vx, vz
const utf8 = new TextDecoder();

export class PrimError extends Error {
  constructor(code, message, req) {
    super(message);
    this.name = 'PrimError';
    this.code = code;
    this.req = req;
  }
}

// One tick of a session: agent i's root is roots[3i..3i+2], its joint j's quaternion
// [x, y, z, w] is rots[68i + 4j .. 68i + 4j + 3], in the welcome's joint order; its contacts
// [l_heel, l_toe, r_heel, r_toe] are contacts[4i..4i+3] (1 on the floor), its ground x, z, yaw,
// vx, vz grounds[5i..5i+4]. hasGround: the frame carried those (a JSON frame, or a binary one
// of binary_version 2); else they are zeros.
export class Frame {
  constructor(seq, t, count) {
    this.seq = seq;
    this.t = t;
    this.count = count;
    this.ids = new Array(count);
    this.actions = new Array(count);
    this.phases = new Float32Array(count);
    this.roots = new Float32Array(count * 3);
    this.rots = new Float32Array(count * JOINTS * 4);
    this.contacts = new Uint8Array(count * 4);
    this.grounds = new Float32Array(count * 5);
    this.hasGround = false;
  }

  indexOf(id) {
    return this.ids.indexOf(id);
  }
}

// Decodes a binary frame (proto/README.md, "Binary frames"); throws on a bad magic or length.
export function decodeBinaryFrame(buffer) {
  const view = new DataView(buffer);
  if (buffer.byteLength < HEADER_BYTES || view.getUint32(0, true) !== BINARY_MAGIC)
    throw new Error('binary frame: bad magic or shorter than its header');
  const count = view.getUint32(16, true);
  const frame = new Frame(view.getUint32(4, true), view.getFloat64(8, true), count);
  let r = HEADER_BYTES;
  for (let i = 0; i < count; i++) {
    if (r + 4 > buffer.byteLength) throw new Error(`binary frame: record ${i} is cut short`);
    const idLength = view.getUint16(r, true);
    const padded = (idLength + 3) & ~3;
    if (idLength < 1 || idLength > 64 || r + RECORD_FIXED_BYTES + padded > buffer.byteLength)
      throw new Error(`binary frame: record ${i} has a bad id length or is cut short`);
    frame.ids[i] = utf8.decode(new Uint8Array(buffer, r + 4, idLength));
    frame.actions[i] = ACTIONS[view.getUint8(r + 2)] ?? 'stand';
    let f = r + 4 + padded;
    frame.phases[i] = view.getFloat32(f, true);
    for (let k = 0; k < 3; k++) frame.roots[3 * i + k] = view.getFloat32(f + 4 + 4 * k, true);
    f += 16;
    // The floats are 4-byte aligned from the message start, so they can be copied as a block.
    frame.rots.set(new Float32Array(buffer, f, JOINTS * 4), i * JOINTS * 4);
    r += RECORD_FIXED_BYTES + padded;
  }
  // binary_version 2: sections after the records, each a tag and a length; unknown ones skipped.
  while (r !== buffer.byteLength) {
    if (r + 8 > buffer.byteLength) throw new Error('binary frame: length does not match its records');
    const tag = view.getUint32(r, true), length = view.getUint32(r + 4, true);
    if (r + 8 + length > buffer.byteLength) throw new Error('binary frame: a section is cut short');
    if (tag === GROUND_TAG && length === GROUND_BYTES * count) {
      for (let i = 0; i < count; i++) {
        const e = r + 8 + GROUND_BYTES * i, bits = view.getUint8(e);
        for (let k = 0; k < 4; k++) frame.contacts[4 * i + k] = (bits >> k) & 1;
        for (let k = 0; k < 5; k++) frame.grounds[5 * i + k] = view.getFloat32(e + 4 + 4 * k, true);
      }
      frame.hasGround = true;
    }
    r += 8 + length;
  }
  return frame;
}

// The same Frame from a JSON `frame` message.
export function frameFromJson(msg) {
  const frame = new Frame(msg.seq, msg.t, msg.agents.length);
  msg.agents.forEach((a, i) => {
    frame.ids[i] = a.id;
    frame.actions[i] = a.action;
    frame.phases[i] = a.phase;
    frame.roots.set(a.root, 3 * i);
    a.rot.forEach((q, j) => frame.rots.set(q, (i * JOINTS + j) * 4));
    if (a.contacts && a.ground) {
      a.contacts.forEach((c, k) => (frame.contacts[4 * i + k] = c ? 1 : 0));
      const g = a.ground;
      frame.grounds.set([g.position[0], g.position[2], g.yaw, g.velocity[0], g.velocity[2]], 5 * i);
      frame.hasGround = true;
    }
  });
  return frame;
}

const REPLIES = new Set(['welcome', 'spawned', 'plan', 'stopped', 'despawned', 'error']);

export class PrimClient extends EventTarget {
  // options: format ('binary' | 'json', default 'binary'), session and secret (join this one:
  // its creator's welcome had the secret, the client's `secret` after connect()), token,
  // rateHz (of a new session), reconnect (default true), messagesPerS (default 40),
  // requestTimeoutMs (default 10000: a request unanswered this long rejects with 'timeout').
  constructor(url, options = {}) {
    super();
    this.url = url;
    this.format = options.format ?? 'binary';
    this.session = options.session ?? null;
    this.secret = options.secret ?? null;
    this.token = options.token ?? null;
    this.rateHz = options.rateHz ?? null;
    this.reconnect = options.reconnect ?? true;
    this.messagesPerS = options.messagesPerS ?? 40;
    this.requestTimeoutMs = options.requestTimeoutMs ?? 10000;
    this.state = 'closed';
    this.welcome = null;
    this.skeleton = null;
    this.framesReceived = 0;
    this.framesLost = 0; // seq gaps: ticks the server dropped for this viewer
    this.lastFrame = null;
    this._ws = null;
    this._nextReq = 1;
    this._pending = new Map(); // req -> {resolve, reject}
    this._inflight = new Set(); // reqs sent on the current connection
    this._queue = []; // messages waiting for the pacing budget
    this._budget = this.messagesPerS;
    this._budgetAt = 0;
    this._pump = null;
    this._retryMs = 250;
    this._retryTimer = null;
    this._closing = false;
    this._refused = false; // the server would not let us join this.session: make a new one
  }

  // Opens the connection and joins (or creates) the session; resolves with the welcome.
  connect() {
    this._closing = false;
    return this._open();
  }

  spawn(id, position, headingRad) {
    const msg = { type: 'spawn', id, position };
    if (headingRad !== undefined) msg.heading_rad = headingRad;
    return this.request(msg);
  }

  goal(id, target) {
    return this.request({ type: 'goal', id, target });
  }

  // The agent finishes the action in play and stands; resolves with stopped.
  stop(id) {
    return this.request({ type: 'stop', id });
  }

  despawn(id) {
    return this.request({ type: 'despawn', id });
  }

  // Says bye and closes for good (no reconnect).
  close() {
    this._closing = true;
    clearTimeout(this._retryTimer);
    if (this._ws && this._ws.readyState === 1) this._ws.send(JSON.stringify({ type: 'bye' }));
    if (this._ws) this._ws.close(1000);
    this._failPending(new PrimError('closed', 'the client closed the connection'));
    this._setState('closed');
  }

  // Sends any client message with a fresh `req`; resolves with the direct reply.
  request(msg) {
    const req = this._nextReq++;
    return new Promise((resolve, reject) => {
      this._pending.set(req, { resolve, reject });
      this._enqueue({ ...msg, req });
    });
  }

  _open() {
    clearTimeout(this._retryTimer);
    this._setState(this.welcome ? 'reconnecting' : 'connecting');
    let ws;
    try {
      ws = new WebSocket(this.url, PROTOCOL);
    } catch (err) {
      this._setState('closed');
      return Promise.reject(new PrimError('bad_url', `cannot connect to ${this.url}: ${err.message}`));
    }
    ws.binaryType = 'arraybuffer';
    this._ws = ws;
    const joined = new Promise((resolve, reject) => {
      ws.onopen = () => {
        const hello = { type: 'hello', format: this.format };
        if (this.format === 'binary') hello.binary_version = 2; // contacts and ground too
        if (this.session && !this._refused) {
          hello.session = this.session;
          if (this.secret) hello.secret = this.secret;
        }
        if (this.token) hello.token = this.token;
        if (this.rateHz) hello.rate_hz = this.rateHz;
        this._hello(hello, resolve, reject);
      };
      ws.onclose = () => {
        reject(new PrimError('closed', `the connection to ${this.url} closed before welcome`));
        this._closed(ws);
      };
    });
    ws.onmessage = (e) => this._message(e.data);
    return joined;
  }

  // hello bypasses the pacing queue: nothing else may be sent before its welcome.
  _hello(hello, resolve, reject, previous = this.session) {
    const req = this._nextReq++;
    this._pending.set(req, {
      resolve: (welcome) => {
        this.welcome = welcome;
        this.session = welcome.session;
        if (welcome.secret) this.secret = welcome.secret; // a new session's; joining keeps ours
        this._refused = false;
        this.skeleton = welcome.skeleton;
        this.lastFrame = null; // the ticks missed while away are not frames lost
        this._retryMs = 250;
        this._setState('open');
        this._emit('welcome', welcome);
        if (previous && previous !== welcome.session)
          this._emit('session', { previous, session: welcome.session });
        this._drain();
        resolve(welcome);
      },
      reject: (err) => {
        // The server closes after unauthorized. For a hello with a session it is the one answer
        // to a session that ended while we were away and to a wrong secret: the next connection
        // makes a new session rather than give up. Without one, the token was wrong, and trying
        // again with the same token cannot help.
        if (err.code === 'unauthorized' && hello.session) this._refused = true;
        else if (err.code === 'unauthorized') this._closing = true;
        reject(err);
      },
    });
    this._send({ ...hello, req });
  }

  // A request the server never answers (dropped as rate_limited, say) fails after a while
  // rather than hanging its caller.
  _send(msg) {
    const waiter = this._pending.get(msg.req);
    if (waiter) {
      this._inflight.add(msg.req);
      waiter.timer = setTimeout(() => {
        this._settle(msg.req);
        waiter.reject(new PrimError('timeout', `no reply to ${msg.type} within ${this.requestTimeoutMs} ms`, msg.req));
      }, this.requestTimeoutMs);
    }
    this._ws.send(JSON.stringify(msg));
  }

  // Forgets a request; returns its waiter, if it was still pending.
  _settle(req) {
    const waiter = this._pending.get(req);
    if (waiter) clearTimeout(waiter.timer);
    this._pending.delete(req);
    this._inflight.delete(req);
    return waiter;
  }

  _closed(ws) {
    if (ws !== this._ws) return;
    this._ws = null;
    // Requests in flight died with the connection; queued ones wait for the next.
    this._failInflight(new PrimError('closed', 'the connection closed before the reply'));
    if (this._closing || !this.reconnect) {
      this._setState('closed');
      return;
    }
    this._setState('reconnecting');
    this._retryTimer = setTimeout(() => this._open().catch(() => {}), this._retryMs);
    this._retryMs = Math.min(this._retryMs * 2, 5000);
  }

  _failPending(err) {
    for (const req of [...this._pending.keys()]) this._settle(req).reject(err);
    this._queue.length = 0;
  }

  // Requests sent on a connection that closed cannot be known to have taken effect: they fail.
  // Queued ones were never sent and go out once the client has joined again.
  _failInflight(err) {
    for (const req of [...this._inflight]) this._settle(req)?.reject(err);
  }

  _message(data) {
    if (typeof data !== 'string') {
      this._frame(decodeBinaryFrame(data));
      return;
    }
    const msg = JSON.parse(data);
    if (msg.type === 'frame') {
      this._frame(frameFromJson(msg));
      return;
    }
    const waiter = REPLIES.has(msg.type) && msg.req !== undefined ? this._settle(msg.req) : null;
    if (waiter) {
      if (msg.type === 'error') waiter.reject(new PrimError(msg.code, msg.message, msg.req));
      else waiter.resolve(msg);
    } else if (msg.type === 'error') {
      this._emit('error', new PrimError(msg.code, msg.message, msg.req));
      return;
    }
    if (msg.type !== 'welcome' && msg.type !== 'error') this._emit(msg.type, msg);
  }

  _frame(frame) {
    if (this.lastFrame && frame.seq > this.lastFrame.seq + 1)
      this.framesLost += frame.seq - this.lastFrame.seq - 1;
    this.framesReceived++;
    this.lastFrame = frame;
    this._emit('frame', frame);
  }

  _enqueue(msg) {
    this._queue.push(msg);
    this._drain();
  }

  // Token bucket: messagesPerS a second, bursts of as many.
  _drain() {
    if (this._pump || this.state !== 'open') return;
    const now = performance.now();
    this._budget = Math.min(
      this.messagesPerS,
      this._budget + ((now - this._budgetAt) / 1000) * this.messagesPerS,
    );
    this._budgetAt = now;
    while (this._queue.length > 0 && this._budget >= 1 && this._ws && this._ws.readyState === 1) {
      this._send(this._queue.shift());
      this._budget -= 1;
    }
    if (this._queue.length > 0) {
      const waitMs = ((1 - this._budget) / this.messagesPerS) * 1000;
      this._pump = setTimeout(() => {
        this._pump = null;
        this._drain();
      }, Math.max(waitMs, 1));
    }
  }

  _setState(state) {
    if (state === this.state) return;
    this.state = state;
    this._emit('state', state);
  }

  _emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}
