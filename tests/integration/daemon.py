# SPDX-License-Identifier: MIT
"""What the tests against a real primd share: a primd of a test's own on free loopback ports,
and the WebSocket client's few moves (connect, send, wait for a message, the close code)."""
import asyncio
import json
import os
import signal
import subprocess
import time
import urllib.error
import urllib.request

import websockets

from checks import check, free_port


class Daemon:
    """primd ARGS on free ports of bind, its output in OUT_DIR/NAME.log; unless wait is False,
    up (answering /healthz at host) before the constructor returns. As a with statement's
    context, stopped at the block's end with the check that it drains: exit 0 on SIGTERM."""

    def __init__(self, primd, out_dir, name, *args, bind="127.0.0.1", host="127.0.0.1",
                 wait=True):
        self.http = free_port()
        self.ws = free_port()
        self.host = host
        self.name = name
        os.makedirs(out_dir, exist_ok=True)
        self.log_path = os.path.join(out_dir, name + ".log")
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen(
            [primd, "--bind", bind, "--http-port", str(self.http), "--ws-port", str(self.ws),
             *args],
            stdout=self.log, stderr=subprocess.STDOUT)
        if not wait:
            return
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

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        rc = self.stop()
        check(rc == 0, f"{self.name}: primd drains and exits 0 on SIGTERM, got {rc}")
        return False

    def netloc(self, port):
        return f"[{self.host}]:{port}" if ":" in self.host else f"{self.host}:{port}"

    def url(self):
        return f"ws://{self.netloc(self.ws)}/v1/stream"

    def get(self, path, headers=None, timeout=5):
        """(status, Content-Type, body) of GET path on the HTTP port."""
        req = urllib.request.Request(f"http://{self.netloc(self.http)}{path}",
                                     headers=headers or {})
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.headers.get("Content-Type", ""), r.read().decode()

    def text(self):
        self.log.flush()
        return open(self.log_path).read()

    def stop(self):
        """SIGTERM, then the exit status (None: it had to be killed)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                return self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                return None
        return self.proc.returncode


async def connect(d, source="127.0.0.1", **kw):
    """A WebSocket connection to d's stream from the loopback address source."""
    return await websockets.connect(d.url(), subprotocols=["prim.v1"], max_size=2 ** 24,
                                    local_addr=(source, 0), **kw)


async def send(ws, msg):
    await ws.send(json.dumps(msg) if isinstance(msg, dict) else msg)


async def until(ws, pred, timeout=10.0):
    """The next message for which pred holds (frames included); others are dropped. Raises
    TimeoutError when none comes within timeout."""
    end = time.time() + timeout
    while True:
        left = end - time.time()
        if left <= 0:
            raise TimeoutError("no such message")
        raw = await asyncio.wait_for(ws.recv(), left)
        m = raw if isinstance(raw, bytes) else json.loads(raw)
        if pred(m):
            return m


async def reply(ws, msg, timeout=10.0):
    """Sends msg and returns the first answer that is not a frame (nor the snapshot a viewer
    joining a session is sent, which may come after the replies of its first commands)."""
    await send(ws, msg)
    return await until(ws, lambda m: isinstance(m, dict) and
                       m.get("type") not in ("frame", "snapshot"), timeout)


async def closed(ws, timeout=5.0):
    """The close code once ws closes (reading what is queued before it), or None."""
    try:
        while True:
            await asyncio.wait_for(ws.recv(), timeout)
    except (websockets.ConnectionClosed, asyncio.TimeoutError):
        pass
    return ws.close_code
