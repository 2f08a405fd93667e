// SPDX-License-Identifier: MIT
//
// When frames arrive, against the session clock they carry (t, seconds). The browser's and the
// server's clocks share no epoch, so the offset between them is estimated as the smallest
// (arrival - t) seen: the quickest frame. A frame's latency is then how much later than that
// quickest one it came (network, server and page jitter), not the absolute one-way delay.

const WINDOW = 512; // arrivals remembered: more than a second at 240 Hz

export class FrameTiming {
  constructor() {
    this._arrivals = new Float64Array(WINDOW);
    this._delays = new Float64Array(WINDOW);
    this.reset();
  }

  // A new session clock (after a welcome): forget the old offset.
  reset() {
    this.offset = Infinity;
    this._n = 0;
  }

  add(t, arrivalS) {
    const delay = arrivalS - t;
    if (delay < this.offset) this.offset = delay;
    const k = this._n++ % WINDOW;
    this._arrivals[k] = arrivalS;
    this._delays[k] = delay;
  }

  // Frames received in the last second, and their mean latency (ms) above the quickest frame.
  stats(nowS) {
    let frames = 0, sum = 0;
    for (let m = 1; m <= Math.min(this._n, WINDOW); m++) {
      const k = (this._n - m) % WINDOW;
      if (nowS - this._arrivals[k] > 1) break;
      frames++;
      sum += this._delays[k] - this.offset;
    }
    return { fps: frames, latencyMs: frames > 0 ? (1000 * sum) / frames : null };
  }
}
