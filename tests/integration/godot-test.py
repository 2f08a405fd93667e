#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The Godot client of clients/godot, run headless by Debian's godot3-server against a real primd.

Usage: godot-test.py PRIMD SOURCE_ROOT OUT_DIR

Makes a session as a JSON viewer, then runs a copy of the client's project with the scene of
tests/integration/godot/ (frame_dump.gd), which joins that session with the client, spawns two
agents, sends them goals, stops one, and writes, for every frame it got, each bone's global
transform as the engine computed it; it exits 0 only once the stop was answered and, the agents
despawned, their Skeletons are gone. This viewer's JSON frames of the same seqs, through forward
kinematics of their own (proto/engines.md, "Composition") and the Godot row of engines.md's
table, must give the same bones: positions within 1 mm and rotations within 0.05 degrees,
standing and walking; the time, action, phase, contacts and ground the client decoded from its
binary frames must be the JSON frames'. Skips (exit 77) where godot3-server is not installed.
"""
import asyncio
import json
import math
import os
import shutil
import sys

from checks import check, failures
from daemon import Daemon, connect, reply
from rotations import mmul, mvec, qmat, qmul

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")
AGENTS = 2
FRAMES = 360  # 1 s standing, 5 s walking at 60 Hz
POSITION_TOL_M = 1e-3
ROTATION_TOL_DEG = 0.05

GODOT = shutil.which("godot3-server")
if GODOT is None:
    print("godot3-server is not installed (apt-get install godot3-server; tools/dev.sh does): "
          "skipped")
    sys.exit(77)

# ---- The stream's forward kinematics, and Godot's axes -----------------------------------


def fk(parents, offsets, root, rot):
    """World rotation matrices and positions: G_j = G_p q_j, P_j = P_p + G_p t_j."""
    g, p = [], []
    for j, par in enumerate(parents):
        if par < 0:
            g.append(qmat(rot[j]))
            p.append(list(root))
        else:
            g.append(mmul(g[par], qmat(rot[j])))
            p.append([a + b for a, b in zip(p[par], mvec(g[par], offsets[j]))])
    return g, p


GODOT_A = [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]  # engines.md: a half turn about +Y


def to_godot_point(v):
    return mvec(GODOT_A, v)


def to_godot_rotation(m):
    return mmul(mmul(GODOT_A, m), GODOT_A)  # A R A^T, A its own transpose


def transform(numbers):
    """A dumped Godot Transform (basis columns x, y, z, then origin) as (rows, origin)."""
    cols = [numbers[0:3], numbers[3:6], numbers[6:9]]
    return [[cols[c][r] for c in range(3)] for r in range(3)], numbers[9:12]


def compose(a, b):
    (ab, ao), (bb, bo) = a, b
    return mmul(ab, bb), [x + y for x, y in zip(ao, mvec(ab, bo))]


def angle_deg(a, b):
    """The angle of the rotation between two rotation matrices, well conditioned when small:
    |A - B|_F = 2 sqrt(2) sin(angle / 2)."""
    f = math.sqrt(sum((a[i][k] - b[i][k]) ** 2 for i in range(3) for k in range(3)))
    return math.degrees(2 * math.asin(min(1.0, f / (2 * math.sqrt(2)))))


# ---- Running the project --------------------------------------------------------------------


def project_copy():
    """clients/godot with this test's scene as res://test/, in OUT (Godot writes nothing into
    the source tree then)."""
    project = os.path.join(OUT, "project")
    shutil.rmtree(project, ignore_errors=True)
    shutil.copytree(os.path.join(ROOT, "clients", "godot"), project)
    shutil.copytree(os.path.join(ROOT, "tests", "integration", "godot"),
                    os.path.join(project, "test"))
    return project


async def run(d):
    ws = await connect(d)
    welcome = await reply(ws, {"type": "hello", "req": 1, "format": "json"})
    dump_path = os.path.join(OUT, "godot-frames.jsonl")
    if os.path.exists(dump_path):
        os.remove(dump_path)
    home = os.path.join(OUT, "home")  # Godot's user:// and settings, not the user's own
    os.makedirs(home, exist_ok=True)
    # LANG: Godot knows no locale "C" and says so.
    env = dict(os.environ, HOME=home, XDG_DATA_HOME=home, XDG_CONFIG_HOME=home,
               XDG_CACHE_HOME=home, LANG="en_US.UTF-8")
    log = open(os.path.join(OUT, "godot3-server.log"), "w")
    godot = await asyncio.create_subprocess_exec(
        GODOT, "--path", project_copy(), "res://test/frame_dump.tscn", "--",
        f"--url={d.url()}", f"--session={welcome['session']}", f"--secret={welcome['secret']}",
        f"--agents={AGENTS}", f"--frames={FRAMES}", f"--out={dump_path}", "--timeout=60",
        stdout=log, stderr=asyncio.subprocess.STDOUT, env=env)
    done = asyncio.create_task(godot.wait())
    frames = {}
    deadline = asyncio.get_running_loop().time() + 90
    while not done.done() and asyncio.get_running_loop().time() < deadline:
        try:
            m = json.loads(await asyncio.wait_for(ws.recv(), 0.5))
        except asyncio.TimeoutError:
            continue
        if m["type"] == "frame":
            frames[m["seq"]] = m
    if not done.done():
        godot.kill()
        await done
        check(False, "godot3-server did not finish within 90 s")
    await ws.close()
    log.close()
    check(godot.returncode == 0, f"godot3-server exits 0, got {godot.returncode}; log "
          f"{log.name}:\n" + open(log.name).read())
    dumped = []
    if os.path.exists(dump_path):
        with open(dump_path) as f:
            dumped = [json.loads(line) for line in f]
    return welcome["skeleton"]["joints"], frames, dumped


# ---- The comparison ------------------------------------------------------------------------


def compare(joints, frames, dumped):
    names = [j["name"] for j in joints]
    idx = {n: i for i, n in enumerate(names)}
    parents = [-1 if j["parent"] is None else idx[j["parent"]] for j in joints]
    offsets = [j["offset"] for j in joints]
    check(len(dumped) == FRAMES, f"frames Godot wrote: {len(dumped)} of {FRAMES}")
    compared = walking = bones = 0
    worst_p = worst_r = worst_ground = 0.0
    for line in dumped:
        m = frames.get(line["seq"])
        if m is None:
            continue
        streamed = {a["id"]: a for a in m["agents"]}
        check(abs(line["t"] - m["t"]) < 1e-9, f"seq {line['seq']}: t {line['t']}, JSON {m['t']}")
        compared += 1
        walking += any(a["action"] != "stand" for a in line["agents"])
        for a in line["agents"]:
            s = streamed[a["id"]]
            if not check(a["names"] == names and a["parents"] == parents,
                         f"seq {line['seq']} {a['id']}: Godot's bones are welcome's"):
                continue
            check(a["action"] == s["action"] and a["contacts"] == s["contacts"]
                  and abs(a["phase"] - s["phase"]) < 1e-6,
                  f"seq {line['seq']} {a['id']}: action, phase and contacts as the JSON frame's")
            g = s["ground"]
            want = (to_godot_point(g["position"])[0:3:2] + [g["yaw"]]
                    + to_godot_point(g["velocity"])[0:3:2])
            worst_ground = max(worst_ground, max(abs(x - y) for x, y in zip(a["ground"], want)))
            G, P = fk(parents, offsets, s["root"], s["rot"])
            skeleton = transform(a["skeleton"])
            for j, numbers in enumerate(a["bones"]):
                basis, origin = compose(skeleton, transform(numbers))
                worst_p = max(worst_p, math.dist(origin, to_godot_point(P[j])))
                worst_r = max(worst_r, angle_deg(basis, to_godot_rotation(G[j])))
                bones += 1
    print(f"compared {compared} frames ({walking} walking), {bones} bones: positions within "
          f"{worst_p * 1000:.4f} mm, rotations within {worst_r:.5f} degrees, ground within "
          f"{worst_ground:.2e}")
    check(compared >= 0.9 * FRAMES, f"frames both viewers got: {compared} of {len(dumped)}")
    check(walking > 200, f"walking frames compared: {walking}")
    check(worst_p < POSITION_TOL_M, f"bone positions within 1 mm: {worst_p * 1000:.4f} mm")
    check(worst_r < ROTATION_TOL_DEG, f"bone rotations within {ROTATION_TOL_DEG} degrees: "
          f"{worst_r:.5f}")
    check(worst_ground < 1e-6, f"ground as the JSON frame's, in Godot's axes: {worst_ground}")


async def main():
    with Daemon(PRIMD, OUT, "primd", "--model", MODEL, "--linger", "2") as d:
        joints, frames, dumped = await run(d)
    compare(joints, frames, dumped)


asyncio.run(main())
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
