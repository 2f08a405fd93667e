#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""What a primd costs while nobody watches: its CPU and its wakes, per thread.

Usage: idle-primd.py PRIMD [--seconds S] [--lingering N] [--port-base P]

Starts PRIMD on 127.0.0.1 (HTTP on P, WebSocket on P + 1; default 18690), waits for
/healthz, then makes N sessions of one walking agent each and leaves them (they linger:
primd's --linger is set to outlast the run), and measures for S seconds (default 10) from
/proc: CPU time (user + system) and voluntary context switches, which are its wakes, of each
thread. Prints a JSON report; exits 1 if primd does not come up.
"""
import argparse
import asyncio
import json
import os
import subprocess
import sys
import time
import urllib.request

import websockets

TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


def threads(pid):
    """{tid: (name, cpu_s, wakes)} of the process's threads now."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        base = f"/proc/{pid}/task/{tid}"
        try:
            with open(f"{base}/stat") as f:
                stat = f.read()
            with open(f"{base}/status") as f:
                status = f.read()
        except FileNotFoundError:  # the thread ended meanwhile
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        cpu = (int(fields[11]) + int(fields[12])) * TICK_S  # utime, stime
        wakes = next(int(line.split()[1]) for line in status.splitlines()
                     if line.startswith("voluntary_ctxt_switches"))
        out[tid] = (name, cpu, wakes)
    return out


async def linger(url, n):
    for k in range(n):
        async with websockets.connect(url, subprotocols=["prim.v1"]) as ws:
            await ws.send(json.dumps({"type": "hello", "format": "binary"}))
            json.loads(await ws.recv())  # welcome
            await ws.send(json.dumps({"type": "spawn", "id": "a", "position": [0, 0]}))
            await ws.send(json.dumps({"type": "goal", "id": "a", "target": [0, 1.0, 6]}))
            while True:  # until the goal's plan: the agent walks
                m = await ws.recv()
                if isinstance(m, str) and json.loads(m).get("type") in ("plan", "error"):
                    break


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("primd")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--lingering", type=int, default=0)
    ap.add_argument("--port-base", type=int, default=18690)
    a = ap.parse_args()
    http, ws_port = a.port_base, a.port_base + 1
    proc = subprocess.Popen([a.primd, "--http-port", str(http), "--ws-port", str(ws_port),
                             "--linger", str(int(a.seconds) + 60),
                             "--max-sessions-per-ip", str(max(64, a.lingering))],
                            stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{http}/healthz", timeout=1)
                break
            except OSError:
                time.sleep(0.1)
        else:
            print("idle-primd: primd did not answer /healthz", file=sys.stderr)
            return 1
        asyncio.run(linger(f"ws://127.0.0.1:{ws_port}/v1/stream", a.lingering))
        time.sleep(1.0)  # the last viewer's leaving settles
        before = threads(proc.pid)
        time.sleep(a.seconds)
        after = threads(proc.pid)
    finally:
        proc.terminate()
        proc.wait()
    per_thread = []
    for tid, (name, cpu, wakes) in sorted(after.items(), key=lambda kv: int(kv[0])):
        _, cpu0, wakes0 = before.get(tid, (name, 0.0, 0))
        per_thread.append({"tid": int(tid), "name": name,
                           "cpu_ms_per_s": round(1000 * (cpu - cpu0) / a.seconds, 2),
                           "wakes_per_s": round((wakes - wakes0) / a.seconds, 1)})
    print(json.dumps({
        "seconds": a.seconds, "lingering_sessions": a.lingering,
        "cpu_ms_per_s": round(sum(t["cpu_ms_per_s"] for t in per_thread), 2),
        "wakes_per_s": round(sum(t["wakes_per_s"] for t in per_thread), 1),
        "clock_tick_ms": round(1000 * TICK_S, 1),
        "threads": per_thread}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
