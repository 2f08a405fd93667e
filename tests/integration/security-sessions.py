#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A real primd on 127.0.0.1 with ephemeral ports, against clients that would take what is not
theirs: the sessions' part of primd being safe on a network.

Usage: security-sessions.py PRIMD SOURCE_ROOT OUT_DIR

Checks that `req` is counted in characters, not bytes or escapes.
Clients that need another address bind to 127.0.0.2, 127.0.0.3, ... (all of 127/8 is loopback).
"""
import asyncio
import json
import os
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request

import websockets

from checks import check, failures, free_port

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")


class Daemon:
    def __init__(self, name, *extra):
        self.http = free_port()
        self.ws = free_port()
        os.makedirs(OUT, exist_ok=True)
        self.log_path = os.path.join(OUT, name + ".log")
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen(
            [PRIMD, "--model", MODEL, "--bind", "127.0.0.1", "--http-port", str(self.http),
             "--ws-port", str(self.ws), *extra],
            stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                self.get("/healthz")
                return
            except (OSError, urllib.error.URLError):
                if self.proc.poll() is not None:
                    break
                time.sleep(0.1)
        raise RuntimeError(f"primd did not come up; log {self.log_path}:\n" + self.text())

    def get(self, path, headers=None):
        req = urllib.request.Request(f"http://127.0.0.1:{self.http}{path}", headers=headers or {})
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, r.read().decode()

    def text(self):
        self.log.flush()
        return open(self.log_path).read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                return self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                return None
        return self.proc.returncode


async def connect(d, source="127.0.0.1", **kw):
    """A connection from the loopback address source."""
    return await websockets.connect(f"ws://127.0.0.1:{d.ws}/v1/stream", subprotocols=["prim.v1"],
                                    max_size=2 ** 24, local_addr=(source, 0), **kw)


async def send(ws, msg):
    await ws.send(json.dumps(msg) if isinstance(msg, dict) else msg)


async def reply(ws, msg, timeout=10.0):
    """Sends msg and returns the first answer that is not a frame."""
    await send(ws, msg)
    end = time.time() + timeout
    while True:
        m = json.loads(await asyncio.wait_for(ws.recv(), max(0.01, end - time.time())))
        if m.get("type") != "frame":
            return m


async def test_req_characters():
    """req is 1 to 64 characters (code points), whatever their UTF-8 bytes or JSON escapes."""
    d = Daemon("req")
    try:
        c = await connect(d)
        await reply(c, {"type": "hello"})
        fits = {"64 two-byte characters": "é" * 64, "64 four-byte characters": "\U0001F642" * 64,
                "64 characters escaped as \\u0001": "\x01" * 64,
                "64 quotes": '"' * 64, "64 ASCII": "r" * 64}
        for what, req in fits.items():
            r = await reply(c, {"type": "despawn", "id": "nobody", "req": req})
            check(r.get("code") == "unknown_agent" and r.get("req") == req,
                  f"req of {what} is echoed: {str(r)[:120]}")
        for what, req in {"65 ASCII": "r" * 65, "65 two-byte characters": "é" * 65,
                          "empty": ""}.items():
            r = await reply(c, {"type": "despawn", "id": "nobody", "req": req})
            check(r.get("code") == "bad_message" and "req" not in r,
                  f"req of {what} is bad_message: {str(r)[:120]}")
        await c.close()
        print("req: 64 characters fit whatever their bytes; 65 do not")
    finally:
        check(d.stop() == 0, "req daemon drains")


async def main():
    await test_req_characters()


asyncio.run(main())
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
