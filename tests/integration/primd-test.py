#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A real primd on 127.0.0.1 with ephemeral ports, and real WebSocket clients.

Usage: primd-test.py PRIMD SOURCE_ROOT OUT_DIR

Checks the handshake and skeleton; spawn, goal, plan and reached; frames in order without
gaps for a client that keeps up; JSON and binary frames with the same content; two viewers
of one session; what an engine reads (spawn headings, contacts and ground in JSON and
binary_version 2, events' seq and one per change, t0_unix_s, the snapshot, stop); every error path a client can reach (bad JSON, wrong types, unknown type,
bad ids, out-of-range numbers, unknown agent, an unreachable goal, a message before hello,
a second hello, an unknown session, a wrong token, flooding, a message too big); that a
client which stops reading costs a reading one nothing; the HTTP endpoints; a reload with
a bad model file (the old one stays) and with a good one; and the drain on SIGTERM.
"""
import asyncio
import collections
import json
import math
import os
import shutil
import signal
import socket
import struct
import sys
import time
import urllib.error

import websockets

from checks import check, failures
from daemon import Daemon, closed, connect, reply, send, until

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")


def start_primd(name, *extra):
    return Daemon(PRIMD, OUT, name, "--linger", "2", *extra)


def decode_binary(b):
    magic, seq, t, n, _ = struct.unpack_from("<IIdII", b, 0)
    assert magic == 0x314D5250, hex(magic)
    off, agents = 24, []
    names = ["stand", "start", "step", "adapt", "reach"]
    for _ in range(n):
        id_len, action, _ = struct.unpack_from("<HBB", b, off)
        off += 4
        ident = b[off:off + id_len].decode()
        off += (id_len + 3) & ~3
        vals = struct.unpack_from("<" + "f" * (1 + 3 + 68), b, off)
        off += 4 * (1 + 3 + 68)
        agents.append({"id": ident, "action": names[action], "phase": vals[0],
                       "root": list(vals[1:4]),
                       "rot": [list(vals[4 + 4 * j:8 + 4 * j]) for j in range(17)]})
    assert off == len(b), (off, len(b))
    return {"type": "frame", "seq": seq, "t": t, "agents": agents}


async def test_walk(d):
    a = await connect(d)
    w = await reply(a, {"type": "hello", "req": 1})
    check(w.get("type") == "welcome" and w.get("req") == 1, f"welcome: {w}")
    joints = w.get("skeleton", {}).get("joints", [])
    check(len(joints) == 17 and joints[0]["name"] == "hips" and joints[0]["parent"] is None
          and joints[16]["name"] == "r_ankle", "welcome: the 17 contract joints")
    check(w.get("rate_hz") == 60 and w.get("coords") == "gltf", "welcome: rate and coords")
    leaves = [j["name"] for j in joints if "end" in j]
    check(leaves == ["head", "l_wrist", "r_wrist", "l_ankle", "r_ankle"]
          and all(math.hypot(*j["end"]) > 0.05 for j in joints if "end" in j),
          f"welcome: the leaves' bone ends: {leaves}")
    session = w["session"]
    r = await reply(a, {"type": "spawn", "id": "ann", "position": [0, 0], "req": "s1"})
    check(r.get("type") == "spawned" and r.get("id") == "ann" and r.get("req") == "s1"
          and isinstance(r.get("seq"), int), f"spawned: {r}")
    r = await reply(a, {"type": "goal", "id": "ann", "target": [0, 0.27, 2.0], "req": "g1"})
    check(r.get("type") == "plan" and r.get("actions", [None])[-1] == "reach"
          and len(r.get("step_lengths_m", [])) == len(r.get("actions", [])),
          f"plan: {r}")

    # A second viewer of the same session, in binary.
    b = await connect(d)
    wb = await reply(b, {"type": "hello", "session": session, "secret": w["secret"],
                         "format": "binary"})
    check(wb.get("session") == session and wb.get("format") == "binary", f"join: {wb}")

    # Frames in order without gaps, and the reach, for a client that keeps up.
    seqs, reached, frames_a, start = [], False, {}, time.time()
    while time.time() - start < 15 and not reached:
        m = json.loads(await asyncio.wait_for(a.recv(), 5))
        if m["type"] == "frame":
            seqs.append(m["seq"])
            if len(frames_a) < 200:
                frames_a[m["seq"]] = m
        elif m["type"] == "reached":
            reached = m.get("id") == "ann"
    check(reached, "reached within 15 s of a 2 m goal")
    gaps = sum(1 for x, y in zip(seqs, seqs[1:]) if y != x + 1)
    check(len(seqs) > 100 and gaps == 0, f"{len(seqs)} frames in order, {gaps} gaps")
    fps = (len(seqs) - 1) / (time.time() - start) if len(seqs) > 1 else 0
    print(f"walk: {len(seqs)} frames, {gaps} gaps, {fps:.1f} frames/s, reached={reached}")

    # The binary viewer's frames equal the JSON ones of the same seq.
    compared = worst = 0.0
    for _ in range(400):
        raw = await asyncio.wait_for(b.recv(), 5)
        if not isinstance(raw, bytes):
            continue
        f = decode_binary(raw)
        g = frames_a.get(f["seq"])
        if g is None:
            continue
        for x, y in zip(f["agents"], g["agents"]):
            check(x["id"] == y["id"] and x["action"] == y["action"], "binary: ids and actions")
            for p, q in zip(x["root"] + sum(x["rot"], []), y["root"] + sum(y["rot"], [])):
                worst = max(worst, abs(p - q))
        compared += 1
        if compared >= 20:
            break
    check(compared >= 20 and worst < 1e-4, f"binary = JSON: {compared} frames, worst {worst:.2e}")
    print(f"binary vs JSON: {int(compared)} frames compared, largest difference {worst:.2e}")

    r = await reply(a, {"type": "despawn", "id": "ann"})
    check(r.get("type") == "despawned" and r.get("id") == "ann" and isinstance(r.get("seq"), int),
          f"despawned: {r}")
    await send(a, {"type": "bye"})
    code = await closed(a)
    check(code == 1000, f"bye closes with 1000, got {code}")
    await b.close()


def hips_yaw(q):
    """The way a hips quaternion [x, y, z, w] faces on the floor, rad about +Y from +Z."""
    x, y, z, w = q
    return math.atan2(2 * (x * z + w * y), 1 - 2 * (x * x + y * y))


def angle_between(a, b):
    return abs(math.remainder(a - b, math.tau))


def decode_sections(b):
    """A binary_version 2 frame's ground section, by agent: (contacts, ground)."""
    frame = decode_binary(b[:records_end(b)])
    off, out = records_end(b), []
    while off < len(b):
        tag, length = struct.unpack_from("<II", b, off)
        if tag == 0x31444E47:
            for i in range(len(frame["agents"])):
                e = off + 8 + 24 * i
                bits = b[e]
                x, z, yaw, vx, vz = struct.unpack_from("<5f", b, e + 4)
                out.append(([bool(bits >> k & 1) for k in range(4)],
                            {"position": [x, 0, z], "yaw": yaw, "velocity": [vx, 0, vz]}))
        off += 8 + length
    assert off == len(b), (off, len(b))
    return frame, out


def records_end(b):
    n, off = struct.unpack_from("<I", b, 16)[0], 24
    for _ in range(n):
        off += 292 + ((struct.unpack_from("<H", b, off)[0] + 3) & ~3)
    return off


def remaining(plan):
    return list(zip(plan["actions"], plan["step_lengths_m"]))


async def test_engine_stream(d):
    """What a game engine reads from the stream: spawn headings; contacts and ground in JSON
    and binary_version 2 frames; events with the seq of their frame, one per change; t0_unix_s;
    the snapshot a joining viewer gets; stop."""
    a = await connect(d)
    w = await reply(a, {"type": "hello"})
    t0 = w.get("t0_unix_s")
    check(isinstance(t0, float) and abs(t0 - time.time()) < 5, f"welcome: t0_unix_s {t0}")
    r0 = await reply(a, {"type": "spawn", "id": "z", "position": [0, 0], "heading_rad": 0})
    r1 = await reply(a, {"type": "spawn", "id": "x", "position": [3, 0],
                         "heading_rad": math.pi / 2})
    check(r0.get("seq") is not None and r1.get("seq") >= r0.get("seq"), f"spawned seq: {r0} {r1}")
    # The first frame with them: seq of spawned; the hips face +Z and +X.
    f = await until(a, lambda m: m.get("type") == "frame" and len(m["agents"]) == 2)
    check(f["seq"] == r1["seq"], f"the first frame with both is spawned's seq: {f['seq']} {r1}")
    late = time.time() - (t0 + f["t"])
    check(-0.05 < late < 0.5, f"t0_unix_s + t is when the frame came: {late:.3f} s late")
    by = {g["id"]: g for g in f["agents"]}
    for ident, want in (("z", 0.0), ("x", math.pi / 2)):
        yaw = hips_yaw(by[ident]["rot"][0])
        check(angle_between(yaw, want) < math.radians(3) and
              angle_between(by[ident]["ground"]["yaw"], want) < math.radians(3),
              f"spawned with heading {want:.3f}: the hips face {yaw:.4f}, ground yaw "
              f"{by[ident]['ground']['yaw']}")
        check(by[ident]["contacts"] == [True] * 4 and
              by[ident]["ground"]["position"] == [by[ident]["root"][0], 0, by[ident]["root"][2]],
              f"standing: contacts {by[ident]['contacts']}, ground {by[ident]['ground']}")
    print(f"headings: z faces {math.degrees(hips_yaw(by['z']['rot'][0])):.3f} deg, x faces "
          f"{math.degrees(hips_yaw(by['x']['rot'][0])):.3f} deg")

    # A second viewer, binary_version 2, and a third joining after the goal (the snapshot).
    b = await connect(d)
    wb = await reply(b, {"type": "hello", "session": w["session"], "secret": w["secret"],
                         "format": "binary", "binary_version": 2})
    check(wb.get("binary_version") == 2, f"binary_version 2 welcome: {wb}")
    snap = await asyncio.wait_for(b.recv(), 5)
    snap = json.loads(snap) if isinstance(snap, str) else {"binary": len(snap)}
    check(snap.get("type") == "snapshot" and {s["id"] for s in snap.get("agents", [])} == {"z", "x"}
          and all(s["goal"] is None and s["actions"] == [] for s in snap["agents"]),
          f"a joining viewer's first message is the snapshot: {snap}")
    heard_b = []  # what B receives, read all along so that it never falls behind

    async def listen_b():
        async for raw in b:
            heard_b.append(raw)
    listening = asyncio.ensure_future(listen_b())
    plan = await reply(a, {"type": "goal", "id": "z", "target": [0, 0.9, 4.0], "req": "g"})
    check(plan.get("type") == "plan" and isinstance(plan.get("seq"), int), f"plan: {plan}")
    c = await connect(d)
    await reply(c, {"type": "hello", "session": w["session"], "secret": w["secret"]})
    snap = json.loads(await asyncio.wait_for(c.recv(), 5))
    mine = {s["id"]: s for s in snap.get("agents", [])}
    check(snap.get("type") == "snapshot" and mine.get("z", {}).get("goal") == [0, 0.9, 4.0]
          and mine["z"]["actions"][-1] == "reach" and mine["x"]["goal"] is None,
          f"the snapshot has the goal and the plan: {snap}")
    await c.close()

    # A's stream: the walk starts in plan's seq; each replanned is a change; reached's seq is the
    # first frame standing; contacts true and the ground moving on the way.
    plans_a, frames, reached, events_b = [remaining(plan)], {}, None, []
    end = time.time() + 20
    while time.time() < end and (reached is None or max(frames) < reached["seq"]):
        m = json.loads(await asyncio.wait_for(a.recv(), 5))
        if m["type"] == "frame":
            frames[m["seq"]] = {g["id"]: g for g in m["agents"]}
        elif m["type"] == "replanned":
            now = remaining(m)
            check(all(now != p[k:] for p in plans_a[-1:] for k in range(len(p) + 1)),
                  f"replanned to what was left of the plan before: {m}")
            plans_a.append(now)
        elif m["type"] == "reached":
            reached = m
    check(reached is not None and isinstance(reached.get("seq"), int), f"reached: {reached}")
    z = {s: fr["z"] for s, fr in frames.items()}
    first_walking = min((s for s, g in z.items() if g["action"] != "stand"), default=None)
    check(first_walking == plan["seq"], f"the walk starts in plan's seq {plan['seq']}: "
          f"the first frame not standing is {first_walking}")
    standing = min((s for s, g in z.items() if s > plan["seq"] + 60 and g["action"] == "stand"),
                   default=None)
    check(reached and standing == reached["seq"],
          f"reached's seq is the first frame standing: {standing} vs {reached}")
    walking = [g for s, g in z.items() if plan["seq"] <= s < reached["seq"]]
    fast = max(math.hypot(g["ground"]["velocity"][0], g["ground"]["velocity"][2]) for g in walking)
    one_foot = sum(1 for g in walking if (any(g["contacts"][:2]) != any(g["contacts"][2:])))
    check(all(any(g["contacts"]) for g in walking) and one_foot > 30 and fast > 0.5,
          f"walking: a foot on the floor always, one alone in {one_foot} frames, "
          f"ground speed up to {fast:.2f} m/s")
    print(f"walk: plan at seq {plan['seq']}, {len(plans_a) - 1} replanned, reached at seq "
          f"{reached['seq']}; one foot alone in {one_foot} of {len(walking)} frames, ground speed "
          f"up to {fast:.2f} m/s")

    # B: one replanned a change, the binary sections equal A's JSON.
    await asyncio.sleep(0.2)
    compared = 0
    for raw in list(heard_b):
        if isinstance(raw, str):
            events_b.append(json.loads(raw))
            continue
        frame, sections = decode_sections(raw)
        g = frames.get(frame["seq"])
        if g is None:
            continue
        for agent, (contacts, ground) in zip(frame["agents"], sections):
            want = g[agent["id"]]
            diff = max(abs(p - q) for p, q in zip(
                ground["position"] + [ground["yaw"]] + ground["velocity"],
                want["ground"]["position"] + [want["ground"]["yaw"]] + want["ground"]["velocity"]))
            check(contacts == want["contacts"] and diff < 1e-6,
                  f"binary sections = JSON at seq {frame['seq']}: {contacts} {ground} vs {want}")
        compared += 1
    check(compared > 20, f"binary_version 2 frames compared with JSON: {compared}")
    kinds = collections.Counter(e["type"] for e in events_b)
    check(kinds["replanned"] == len(plans_a) and kinds["reached"] == 1 and kinds["plan"] == 0,
          f"the other viewer: one replanned for the goal and each change, one reached: {kinds}")

    # Stop: on the way, the agent ends its cycle and stands there; no reached.
    plan = await reply(a, {"type": "goal", "id": "x", "target": [9.0, 0.9, 0.0]})
    await until(a, lambda m: m.get("type") == "frame" and m["seq"] > plan["seq"] + 90)
    stopped = await reply(a, {"type": "stop", "id": "x", "req": 5})
    check(stopped.get("type") == "stopped" and stopped.get("req") == 5 and
          isinstance(stopped.get("seq"), int), f"stopped: {stopped}")
    stood, last, end, events = None, None, time.time() + 4, []
    while time.time() < end:
        m = json.loads(await asyncio.wait_for(a.recv(), 5))
        if m["type"] != "frame":
            events.append(m)
            continue
        x = next(g for g in m["agents"] if g["id"] == "x")
        if stood is None and x["action"] == "stand":
            stood = (m["seq"], x["root"])
        last = x
    check(stood is not None and stood[0] - stopped["seq"] < 100 and
          math.dist(stood[1], last["root"]) < 0.1 and not any(e.get("id") == "x" for e in events),
          f"stopped: standing from seq {stood and stood[0]} (stop at {stopped['seq']}), moved "
          f"{stood and math.dist(stood[1], last['root']):.3f} m after; events {events}")
    r = await reply(a, {"type": "stop", "id": "nobody"})
    check(r.get("code") == "unknown_agent", f"stop for nobody: {r}")
    other = [json.loads(m) for m in heard_b if isinstance(m, str) and '"stopped"' in m]
    check(len(other) == 1 and "req" not in other[0] and other[0].get("seq") == stopped["seq"],
          f"stopped, to B: {other}")
    print(f"stop: at seq {stopped['seq']}, standing from seq {stood and stood[0]}")
    listening.cancel()
    for ws in (a, b):
        await ws.close()


async def test_rejoin(d):
    """A viewer back in a session after a while with none (it lingers) gets its frames at
    once and at the session's rate: no release is scheduled for a session nobody watches."""
    a = await connect(d)
    made = await reply(a, {"type": "hello"})
    session = made["session"]
    await send(a, {"type": "bye"})
    await closed(a)
    await asyncio.sleep(0.5)
    c = await connect(d)
    w = await reply(c, {"type": "hello", "session": session, "secret": made["secret"]})
    check(w.get("session") == session, f"back in the lingering session: {w}")
    welcomed, arrivals = time.time(), []
    while time.time() - welcomed < 1.0:
        m = json.loads(await asyncio.wait_for(c.recv(), 5))
        if m["type"] == "frame":
            arrivals.append(time.time())
    first = arrivals[0] - welcomed if arrivals else math.inf
    longest = max((y - x for x, y in zip(arrivals, arrivals[1:])), default=math.inf)
    check(first < 0.25 and len(arrivals) >= 40 and longest < 0.15,
          f"back in the session: first frame after {first:.3f} s, {len(arrivals)} in 1 s, "
          f"longest interval {longest:.3f} s")
    print(f"rejoin: first frame after {1e3 * first:.0f} ms, {len(arrivals)} frames in 1 s, "
          f"longest interval {1e3 * longest:.0f} ms")
    await c.close()


async def test_errors(d):
    c = await connect(d)
    r = await reply(c, {"type": "spawn", "id": "x", "position": [0, 0]})
    check(r.get("code") == "not_joined", f"before hello: {r}")
    await reply(c, {"type": "hello"})
    cases = [
        ("not json", "bad_json"),
        ("[1, 2]", "bad_json"),
        ({"type": "dance"}, "unknown_type"),
        ({"no": "type"}, "bad_message"),
        ({"type": "spawn", "position": [0, 0]}, "bad_message"),
        ({"type": "spawn", "id": 7, "position": [0, 0]}, "bad_message"),
        ({"type": "spawn", "id": "bad id!", "position": [0, 0]}, "bad_id"),
        ({"type": "spawn", "id": "x" * 65, "position": [0, 0]}, "bad_id"),
        ({"type": "spawn", "id": "x", "position": [0]}, "bad_message"),
        ({"type": "spawn", "id": "x", "position": ["a", 0]}, "bad_message"),
        ({"type": "spawn", "id": "x", "position": [1e6, 0]}, "out_of_range"),
        ('{"type": "spawn", "id": "x", "position": [1e999, 0]}', "bad_json"),
        ({"type": "goal", "id": "nobody", "target": [0, 1, 1]}, "unknown_agent"),
        ({"type": "hello"}, "already_joined"),
        ({"type": "hello", "rate_hz": 1000}, "already_joined"),
    ]
    for i, (msg, code) in enumerate(cases):
        if isinstance(msg, dict):
            msg = dict(msg, req=i)
        r = await reply(c, msg)
        check(r.get("type") == "error" and r.get("code") == code and r.get("message"),
              f"error case {i} ({str(msg)[:50]}): expected {code}, got {r}")
        if isinstance(msg, dict):
            check(r.get("req") == i, f"error case {i}: req echoed")
    await reply(c, {"type": "spawn", "id": "x", "position": [0, 0]})
    r = await reply(c, {"type": "spawn", "id": "x", "position": [1, 1]})
    check(r.get("code") == "duplicate_id", f"duplicate spawn: {r}")
    r = await reply(c, {"type": "goal", "id": "x", "target": [0, 5.0, 2]})
    check(r.get("code") == "unreachable", f"goal 5 m up: {r}")
    r = await reply(c, {"type": "goal", "id": "x", "target": [0, 0.3, 500]})
    check(r.get("code") == "unreachable", f"goal 500 m away: {r}")
    # The connection still works after every error.
    r = await reply(c, {"type": "goal", "id": "x", "target": [0, 0.3, 2]})
    check(r.get("type") == "plan", f"after the errors, a goal: {r}")

    # Other connections: an unknown session; hello with a bad rate; a flood; a huge message.
    e = await connect(d)
    r = await reply(e, {"type": "hello", "session": "nowhere", "secret": "0" * 32})
    check(r.get("code") == "unauthorized", f"unknown session: {r}")
    code = await closed(e)
    check(code == 1008, f"an unknown session closes with 1008, got {code}")
    e = await connect(d)
    r = await reply(e, {"type": "hello", "rate_hz": 1000})
    check(r.get("code") == "out_of_range", f"rate 1000: {r}")
    await reply(e, {"type": "hello"})
    # A flood, text and binary: each message is answered or dropped, and only once; binary
    # messages spend the budget too; the connection is left unread for a while, not woken
    # for every message.
    dropped_name, pauses_name = 'primd_errors_total{code="rate_limited"}', "primd_read_pauses_total"
    dropped_before, pauses_before = metric(d, dropped_name), metric(d, pauses_name) or 0
    for i in range(300):
        await send(e, {"type": "despawn", "id": "nobody"})
        await e.send(b"\x00 not text")
    answered = collections.Counter()
    quiet_until = time.time() + 2.0
    while time.time() < quiet_until:
        try:
            m = json.loads(await asyncio.wait_for(e.recv(), 1.0))
        except asyncio.TimeoutError:
            continue
        if m.get("type") == "error":
            answered[m["code"]] += 1
            quiet_until = time.time() + 1.0
    dropped = metric(d, dropped_name) - dropped_before
    limited = answered["rate_limited"]
    check(limited > 0, f"a flood of 600 messages is rate limited: {dict(answered)}")
    check(answered["unknown_agent"] + answered["bad_json"] + dropped == 600,
          f"600 flooding messages each answered or dropped once: {dict(answered)}, {dropped} dropped")
    check(answered["bad_json"] < 300, f"binary messages spend the budget: {dict(answered)}")
    check((metric(d, pauses_name) or 0) > pauses_before, "a flooding connection is left unread")
    await e.close()
    big = await connect(d)
    await reply(big, {"type": "hello"})
    await send(big, json.dumps({"type": "bye", "pad": "x" * 200000}))
    code = await closed(big)
    check(code == 1009, f"a 200 kB message closes with 1009, got {code}")
    await c.close()
    print(f"errors: {len(cases) + 7} cases; a flood of 600: {dict(answered)}, {dropped:.0f} dropped")


def metric(d, name):
    for line in d.get("/metrics")[2].splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    return None


async def test_slow_viewer():
    """A viewer that stops reading costs a reading one nothing, and is dropped."""
    d = start_primd("slow", "--model", MODEL, "--max-dropped-frames", "60")
    try:
        fast = await connect(d)
        w = await reply(fast, {"type": "hello"})
        for i in range(20):
            await send(fast, {"type": "spawn", "id": f"a{i}", "position": [i, 0]})
            await send(fast, {"type": "goal", "id": f"a{i}", "target": [i, 0.3, 50]})
        slow = await connect(d, max_queue=1, read_limit=2 ** 10)
        await send(slow, {"type": "hello", "session": w["session"], "secret": w["secret"]})
        seqs, start = [], time.time()
        while time.time() - start < 4:
            m = json.loads(await asyncio.wait_for(fast.recv(), 5))
            if m.get("type") == "frame":
                seqs.append(m["seq"])
        gaps = sum(1 for x, y in zip(seqs, seqs[1:]) if y != x + 1)
        # A viewer that blocked the others would cost most frames; a tick the machine's load
        # makes the server skip costs one, so up to 2 % of them are the load's, not the viewer's.
        check(len(seqs) > 216 and gaps <= 0.02 * len(seqs),
              f"with a non-reading viewer: {len(seqs)} frames in 4 s, {gaps} gaps")
        print(f"slow viewer: the reading one got {len(seqs)} frames in 4 s, {gaps} gaps")
        # 60 frames lost in a row: too_slow, and its socket is dropped although it never reads
        # the close (2 s of grace), leaving one viewer.
        end = time.time() + 10
        while time.time() < end and not (metric(d, 'primd_errors_total{code="too_slow"}') == 1
                                         and metric(d, "primd_viewers") == 1):
            await asyncio.sleep(0.2)
        check(metric(d, 'primd_errors_total{code="too_slow"}') == 1,
              "a viewer that stops reading is closed as too_slow")
        check(metric(d, "primd_viewers") == 1,
              f"the non-reading viewer is dropped: {metric(d, 'primd_viewers')} viewers left")
        await fast.close()
        slow.transport.abort()
    finally:
        d.stop()


async def test_http(d):
    watcher = await connect(d)
    session = (await reply(watcher, {"type": "hello"}))["session"]
    status, ctype, body = d.get("/healthz")
    h = json.loads(body)
    check(status == 200 and h.get("status") == "ok", f"/healthz: {body}")
    status, ctype, body = d.get("/metrics")
    check(status == 200 and "primd_sessions" in body and "primd_frames_sent_total" in body
          and "primd_tick_lag_seconds_bucket" in body, "/metrics names its metrics")
    values = dict(line.rsplit(" ", 1) for line in body.splitlines() if not line.startswith("#"))
    released = int(values.get("primd_frame_release_lag_seconds_count", "0"))
    check(released > 0 and
          int(values.get('primd_frame_release_lag_seconds_bucket{le="+Inf"}', "-1")) == released,
          f"/metrics: frames released on their due time, counted ({released})")
    status, ctype, body = d.get("/v1/model")
    m = json.loads(body)
    check(len(m.get("skeleton", {}).get("joints", [])) == 17 and m.get("comfort_m", 0) > 0,
          "/v1/model: skeleton and comfort")
    check(len(m.get("provenance", {}).get("takes", [])) > 0, "/v1/model: the provenance's takes")
    status, ctype, body = d.get("/v1/model/report")
    with open(MODEL) as f:
        stored = json.load(f)["report"]
    check(status == 200 and json.loads(body) == stored, "/v1/model/report: the model's report")
    status, ctype, body = d.get("/v1/server")
    s = json.loads(body)
    check(s.get("ws_port") == d.ws and s.get("ws_path") == "/v1/stream"
          and s.get("subprotocol") == "prim.v1" and s.get("token_required") is False,
          f"/v1/server: where the stream is: {body}")
    status, ctype, body = d.get("/v1/sessions")
    listed = json.loads(body).get("sessions", [])
    check(listed and all("id" not in s and "secret" not in s for s in listed)
          and session not in body, f"/v1/sessions lists no ids without a token: {body}")
    try:
        d.get("/no/such/thing")
        check(False, "a missing path is 404")
    except urllib.error.HTTPError as e:
        check(e.code == 404, f"a missing path: {e.code}")
    await watcher.close()


async def test_token():
    with start_primd("token", "--model", MODEL, "--token", "s3cret") as d:
        c = await connect(d)
        r = await reply(c, {"type": "hello", "token": "wrong"})
        check(r.get("code") == "unauthorized", f"a wrong token: {r}")
        code = await closed(c)
        check(code == 1008, f"a wrong token closes with 1008, got {code}")
        await asyncio.sleep(1.2)  # the address is refused for 1 s after a wrong token
        c = await connect(d)
        r = await reply(c, {"type": "hello", "token": "s3cret"})
        check(r.get("type") == "welcome", f"the right token: {r}")
        await c.close()


async def test_limits():
    with start_primd("limits", "--model", MODEL, "--max-connections-per-ip", "3", "--origin",
                "http://ok.example", "--max-agents", "3", "--max-sessions-per-ip", "2") as d:
        kept = [await connect(d, origin="http://ok.example") for _ in range(3)]
        try:
            extra = await connect(d, origin="http://ok.example")
            r = await asyncio.wait_for(extra.recv(), 5)
            check(False, f"a 4th connection from one address is refused, got {r}")
        except (websockets.ConnectionClosed, websockets.InvalidHandshake, OSError):
            pass
        for c in kept:
            await c.close()
        await asyncio.sleep(0.3)
        try:
            await connect(d, origin="http://evil.example")
            check(False, "a connection from an Origin not on the list is refused")
        except websockets.InvalidHandshake:
            pass
        c = await connect(d, origin="http://ok.example")
        welcome = await reply(c, {"type": "hello"})
        check(welcome.get("type") == "welcome",
              f"an allowed Origin after the others closed: {welcome}")

        # The server's agents, whatever their sessions: 3 at most.
        for i in range(3):
            r = await reply(c, {"type": "spawn", "id": f"a{i}", "position": [i, 0]})
            check(r.get("type") == "spawned", f"agent {i + 1} of the server's 3: {r}")
        r = await reply(c, {"type": "spawn", "id": "a3", "position": [3, 0]})
        check(r.get("code") == "too_many_agents", f"a 4th agent in the session: {r}")
        other = await connect(d, origin="http://ok.example")
        await reply(other, {"type": "hello"})
        r = await reply(other, {"type": "spawn", "id": "b", "position": [0, 5]})
        check(r.get("code") == "too_many_agents" and "server" in r.get("message", ""),
              f"a 4th agent in another session: {r}")
        await reply(c, {"type": "despawn", "id": "a0"})
        r = await reply(other, {"type": "spawn", "id": "b", "position": [0, 5]})
        check(r.get("type") == "spawned", f"once one is despawned, another session's: {r}")

        # The sessions one address made, lingering ones too: 2 at most; rejoining is not new.
        third = await connect(d, origin="http://ok.example")
        r = await reply(third, {"type": "hello"})
        check(r.get("code") == "too_many_sessions" and "address" in r.get("message", ""),
              f"a 3rd session from one address: {r}")
        r = await reply(third, {"type": "hello", "session": welcome["session"],
                                "secret": welcome["secret"]})
        check(r.get("type") == "welcome", f"joining one of its sessions instead: {r}")
        await third.close()
        await other.close()
        await asyncio.sleep(2.5)  # --linger 2: other's session is gone, c's still watched
        again = await connect(d, origin="http://ok.example")
        r = await reply(again, {"type": "hello"})
        check(r.get("type") == "welcome", f"a session once a lingering one closed: {r}")
        await again.close()
        await c.close()


def raw_upgrade(port):
    """A WebSocket handshake by hand, for a client that then neither reads nor answers."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    s.sendall(b"GET /v1/stream HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
              b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
              b"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: prim.v1\r\n\r\n")
    head = b""
    while b"\r\n\r\n" not in head:
        head += s.recv(4096)
    return s, head.split(b"\r\n\r\n", 1)


async def test_silence():
    with start_primd("silence", "--model", MODEL, "--ping-after", "1", "--hangup-after", "2") as d:
        # A client that answers pings (websockets does) but sends nothing of its own stays.
        alive = await connect(d, ping_interval=None)
        await reply(alive, {"type": "hello"})
        # It reads its frames (websockets answers pings only while it reads).
        reading = asyncio.ensure_future(until(alive, lambda m: False, timeout=5.0))
        # One that answers nothing is pinged after 1 s and dropped at 2 s.
        s, (head, rest) = raw_upgrade(d.ws)
        check(head.startswith(b"HTTP/1.1 101"), f"raw handshake: {head[:40]}")
        start, pinged, gone = time.time(), None, None
        data = rest
        while gone is None and time.time() - start < 8:
            if pinged is None and len(data) >= 1 and data[0] == 0x89:
                pinged = time.time() - start
            chunk = await asyncio.get_running_loop().run_in_executor(None, s.recv, 4096)
            if not chunk:
                gone = time.time() - start
            data += chunk
        s.close()
        print(f"silence: a silent client pinged after {pinged} s, dropped after {gone} s", flush=True)
        check(pinged is not None and 0.5 < pinged < 2.0, f"a silent client is pinged after 1 s ({pinged})")
        check(gone is not None and 1.5 < gone < 4.0, f"and dropped at 2 s ({gone})")
        try:
            await reading
        except TimeoutError:
            pass
        r = await reply(alive, {"type": "spawn", "id": "still", "position": [0, 0]})
        check(r.get("type") == "spawned", f"a client that answers pings is kept past the hangup time: {r}")
        await alive.close()


async def test_reload_and_drain():
    model = os.path.join(OUT, "reload-model.json")
    shutil.copy(MODEL, model)
    d = start_primd("reload", "--model", model)
    try:
        c = await connect(d)
        await reply(c, {"type": "hello"})
        with open(model, "w") as f:
            f.write('{"format": "prim-model", "version": 1, "samp')  # truncated
        d.proc.send_signal(signal.SIGHUP)
        time.sleep(1.0)
        check("keeping" in d.text(), "a bad model on SIGHUP is reported and the old one kept")
        r = await reply(c, {"type": "spawn", "id": "k", "position": [0, 0]})
        check(r.get("type") == "spawned", f"after a bad reload the session goes on: {r}")
        shutil.copy(MODEL, model)
        d.proc.send_signal(signal.SIGHUP)
        end = time.time() + 20
        while "reloaded" not in d.text() and time.time() < end:
            time.sleep(0.1)
        check("reloaded" in d.text(), "a good model on SIGHUP is taken")
        n = await connect(d)
        r = await reply(n, {"type": "hello"})
        check(r.get("type") == "welcome", "a new session after the reload")
        d.proc.send_signal(signal.SIGTERM)
        end, said = time.time() + 5, None
        while time.time() < end and said is None:
            try:
                d.get("/healthz")  # still "ok": the signal is on its way
                time.sleep(0.02)
            except urllib.error.HTTPError as e:
                said = (e.code, e.read().decode())
            except OSError:
                said = "gone"  # the drain was quicker than the look
        check(said == "gone" or (said and said[0] == 503 and "draining" in said[1]),
              f"/healthz while draining: {said}")
        code = await closed(c)
        check(code == 1001, f"drain closes viewers with 1001, got {code}")
        rc = d.proc.wait(timeout=10)
        check(rc == 0, f"SIGTERM exits 0, got {rc}")
    finally:
        d.stop()


async def main():
    with start_primd("primd", "--model", MODEL) as d:
        await test_walk(d)
        await test_engine_stream(d)
        await test_rejoin(d)
        await test_errors(d)
        await test_http(d)
    await test_slow_viewer()
    await test_token()
    await test_limits()
    await test_silence()
    await test_reload_and_drain()


asyncio.run(main())
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
