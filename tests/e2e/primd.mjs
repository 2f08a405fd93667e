// SPDX-License-Identifier: MIT
//
// A real primd for the end-to-end tests: loopback, ephemeral ports, the shipped model, its log
// kept in the test's output folder. stop() sends SIGTERM and expects the drain to exit 0.
import { spawn } from 'node:child_process';
import { createWriteStream, mkdirSync } from 'node:fs';
import net from 'node:net';

export function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// options: primd (path), model, webRoot (optional), out (folder for primd.log), args (more flags)
export async function startPrimd({ primd, model, webRoot, out, args = [] }) {
  mkdirSync(out, { recursive: true });
  const http = await freePort();
  const ws = await freePort();
  const flags = ['--bind', '127.0.0.1', '--http-port', `${http}`, '--ws-port', `${ws}`,
    '--model', model, ...(webRoot ? ['--web-root', webRoot] : []), ...args];
  const proc = spawn(primd, flags, { stdio: ['ignore', 'ignore', 'pipe'] });
  const log = createWriteStream(`${out}/primd.log`);
  proc.stderr.pipe(log);
  const exited = new Promise((resolve) => proc.on('exit', (code, signal) => resolve({ code, signal })));

  const base = `http://127.0.0.1:${http}`;
  for (let i = 0; ; i++) {
    try {
      if ((await fetch(`${base}/healthz`)).ok) break;
    } catch {
      // not listening yet
    }
    if (proc.exitCode !== null || i === 200)
      throw new Error(`primd did not come up on ${base} (see ${out}/primd.log)`);
    await sleep(50);
  }

  return {
    http,
    ws,
    base,
    stream: `ws://127.0.0.1:${ws}/v1/stream`,
    async stop() {
      proc.kill('SIGTERM');
      const { code, signal } = await exited;
      if (code !== 0) throw new Error(`primd exited with ${code ?? signal} after SIGTERM`);
    },
    kill() {
      proc.kill('SIGKILL');
    },
  };
}

// A check that counts: prints each result, and the process fails if any failed.
let failures = 0;
export function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
export function failed() {
  return failures;
}
