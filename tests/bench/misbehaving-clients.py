#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Clients that misbehave, for measuring what they cost the others (run beside primload).

Usage: misbehaving-clients.py [--url URL] [--seconds S] [--stalled N] [--flooders N]
                              [--garbage N] [--agents M] [--rate R] [--source ADDR]

Three kinds, each on connections of its own, for S seconds:
  stalled   makes a session of M walking agents, then stops reading: its frames pile up in
            primd, which drops them and closes it past its lag limit (seen at the end, when
            it reads what is left).
  flooders  join a session of one agent and send it goals at R a second, reading the
            replies (most of them rate_limited).
  garbage   send R messages a second that are wrong (not JSON, binary, wrong types,
            unknown types and agents, numbers out of range, 200 kB): each should get an
            error, the big one a close with 1009, after which it comes back.
They connect from --source (default 127.0.0.2, another loopback address than primload's):
primd counts connections and sessions per address, as it would for clients elsewhere.
Prints a JSON report: what each kind sent, the error codes and close codes it got back.
Exit 1 when a kind got nothing of what primd should have said (the abuse did not reach it).
"""
import argparse
import asyncio
import collections
import json
import os
import random
import socket
import sys
import time

import websockets

WRONG = [
    "not json",
    "[1, 2]",
    '{"type": "dance"}',
    '{"no": "type"}',
    '{"type": "spawn", "id": 7, "position": [0, 0]}',
    '{"type": "spawn", "id": "bad id!", "position": [0, 0]}',
    '{"type": "spawn", "id": "x", "position": [1e6, 0]}',
    '{"type": "spawn", "id": "x", "position": [1e999, 0]}',
    '{"type": "goal", "id": "nobody", "target": [0, 1, 1]}',
    '{"type": "goal", "id": "c", "target": [0, 5.0, 2]}',
]


class Tally:
    def __init__(self):
        self.sent = 0
        self.connections = 0
        self.errors = collections.Counter()
        self.closes = collections.Counter()

    def report(self):
        return {"sent": self.sent, "connections": self.connections,
                "errors": dict(self.errors), "closes": {str(k): v for k, v in self.closes.items()}}


SOURCE = "127.0.0.2"  # --source


async def connect(url, tally, **kw):
    ws = await websockets.connect(url, subprotocols=["prim.v1"], max_size=2 ** 24,
                                  local_addr=(SOURCE, 0), **kw)
    tally.connections += 1
    return ws


async def read_all(ws, tally):
    """Reads until the connection closes, counting the errors; returns the close code."""
    try:
        async for raw in ws:
            if isinstance(raw, str) and '"error"' in raw:
                tally.errors[json.loads(raw).get("code", "?")] += 1
    except websockets.ConnectionClosed:
        pass
    tally.closes[ws.close_code] += 1
    return ws.close_code


async def hello(ws, tally):
    """True once welcomed; False, the error counted, when primd refuses (too_many_sessions)."""
    await ws.send(json.dumps({"type": "hello"}))
    while True:
        m = json.loads(await ws.recv())
        if m.get("type") == "welcome":
            return True
        if m.get("type") == "error":
            tally.errors[m.get("code", "?")] += 1
            await ws.close()
            return False


async def stalled(url, agents, end, tally):
    ws = await connect(url, tally, max_queue=1, read_limit=2 ** 10)
    ws.transport.get_extra_info("socket").setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    if not await hello(ws, tally):
        return
    for i in range(agents):  # at 40 messages a second, within primd's default budget
        await ws.send(json.dumps({"type": "spawn", "id": f"s{i}", "position": [i % 10, i // 10]}))
        await ws.send(json.dumps({"type": "goal", "id": f"s{i}", "target": [i % 10, 0.3, 60]}))
        tally.sent += 2
        await asyncio.sleep(0.05)
    # Reads nothing more until the end; then what is left, to see whether primd closed it.
    await asyncio.sleep(max(0.0, end - time.time()))
    try:
        await asyncio.wait_for(read_all(ws, tally), 20.0)
    except asyncio.TimeoutError:
        tally.closes["still open"] += 1
    ws.transport.abort()


def goals():
    while True:
        yield json.dumps({"type": "goal", "id": "c", "target": [random.uniform(-5, 5), 0.3, 4]})


def wrong_messages():
    n = 0
    while True:
        n += 1
        if n % 200 == 0:
            yield json.dumps({"type": "bye", "pad": "x" * 200000})
        elif n % 3 == 0:
            yield os.urandom(random.randint(1, 300))
        else:
            yield random.choice(WRONG)


async def paced(url, rate, end, tally, messages):
    """Joins a session of one agent and sends the next of messages at rate a second, reading
    the answers, until the end; comes back when primd closes it."""
    while time.time() < end:
        ws = await connect(url, tally)
        if not await hello(ws, tally):
            await asyncio.sleep(0.5)
            continue
        await ws.send(json.dumps({"type": "spawn", "id": "c", "position": [0, 0]}))
        reader = asyncio.ensure_future(read_all(ws, tally))
        try:
            while time.time() < end and not reader.done():
                await ws.send(next(messages))
                tally.sent += 1
                await asyncio.sleep(1.0 / rate)
        except websockets.ConnectionClosed:
            pass
        await ws.close()
        await reader


async def main():
    global SOURCE
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--url", default="ws://127.0.0.1:8081/v1/stream")
    p.add_argument("--seconds", type=float, default=30)
    p.add_argument("--stalled", type=int, default=2)
    p.add_argument("--flooders", type=int, default=2)
    p.add_argument("--garbage", type=int, default=2)
    p.add_argument("--agents", type=int, default=20, help="each stalled client's")
    p.add_argument("--rate", type=float, default=500, help="messages a second, each flooder "
                   "and garbage client")
    p.add_argument("--source", default=SOURCE, help="local address to connect from")
    a = p.parse_args()
    SOURCE = a.source
    end = time.time() + a.seconds
    kinds = {"stalled": Tally(), "flooders": Tally(), "garbage": Tally()}
    jobs = [stalled(a.url, a.agents, end, kinds["stalled"]) for _ in range(a.stalled)]
    jobs += [paced(a.url, a.rate, end, kinds["flooders"], goals()) for _ in range(a.flooders)]
    jobs += [paced(a.url, a.rate, end, kinds["garbage"], wrong_messages())
             for _ in range(a.garbage)]
    await asyncio.gather(*jobs)
    report = {k: t.report() for k, t in kinds.items()}
    print(json.dumps(report, indent=2))
    # What primd should have said: closed the stalled ones, answered the others with errors.
    answered = {"stalled": sum(n for c, n in kinds["stalled"].closes.items() if c != "still open"),
                "flooders": kinds["flooders"].errors["rate_limited"],
                "garbage": sum(kinds["garbage"].errors.values())}
    missing = [k for k, n in (("stalled", a.stalled), ("flooders", a.flooders),
                              ("garbage", a.garbage)) if n > 0 and answered[k] == 0]
    if missing:
        print("misbehaving-clients: primd said nothing to", ", ".join(missing), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(asyncio.run(main()))
