#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The retargeting contract of proto/engines.md, checked against a real primd's stream.

Usage: engines-test.py PRIMD SOURCE_ROOT OUT_DIR

Checks the rest pose the welcome's skeleton gives (arms along +-X, legs down, feet along +Z,
the character's left at +X) and the stance of a standing agent's feet; then converts streamed
frames of two walking agents into the conventions of Unity, Unreal (world and mesh space) and
Godot (a turned basis and a turned root), runs forward kinematics the way each engine composes
transforms, and compares the joint positions and bone ends with the stream's own forward
kinematics under the point mapping engines.md states (1e-6 m; Unreal 1e-4 cm); and retargets
the frames onto a rig of other bone lengths, other bone frames and an A-pose bind pose by the
bind-pose step of engines.md, whose bones must then point as the stream's (1e-6).
"""
import asyncio
import json
import math
import os
import random
import sys
import time

from checks import check, failures
from daemon import Daemon, connect, reply
from rotations import mmul, mT, mvec, qmat, qmul

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")

# ---- Quaternions [x, y, z, w] and 3x3 matrices, written out (no numpy in the suite) -------


def qinv(q):
    n = sum(c * c for c in q)
    return [-q[0] / n, -q[1] / n, -q[2] / n, q[3] / n]


def qrot(q, v):
    """v rotated by q, as q v q^-1 (Hamilton products)."""
    r = qmul(qmul(q, [v[0], v[1], v[2], 0.0]), qinv(q))
    return r[:3]


def qaxis(axis, angle):
    n = math.sqrt(sum(c * c for c in axis))
    s = math.sin(angle / 2) / n
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)]


def qarc(u, v):
    """The shortest-arc rotation that turns direction u onto direction v."""
    u, v = unit(u), unit(v)
    c = cross(u, v)
    d = dot(u, v)
    if d < -1 + 1e-12:
        raise ValueError("opposite directions: the arc is not unique")
    q = [c[0], c[1], c[2], 1.0 + d]
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def scale(s, v):
    return [s * x for x in v]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(v):
    return math.sqrt(dot(v, v))


def unit(v):
    n = norm(v)
    return [x / n for x in v]


def dist(a, b):
    return norm(sub(a, b))


# ---- The stream's own forward kinematics (engines.md, "Composition") ---------------------


def fk(parents, offsets, root, rot, ends):
    """World rotations, joint positions and bone ends: G_j = G_p q_j, P_j = P_p + G_p t_j,
    the root's rotation its world one and its position the root; a leaf's end E_j = P_j + G_j e_j."""
    g, p, e = [], [], {}
    for j, par in enumerate(parents):
        if par < 0:
            g.append(rot[j])
            p.append(list(root))
        else:
            g.append(qmul(g[par], rot[j]))
            p.append(add(p[par], qrot(g[par], offsets[j])))
        if j in ends:
            e[j] = add(p[j], qrot(g[j], ends[j]))
    return g, p, e


# ---- The engines: their conventions and the way each composes transforms ------------------

# glTF (the stream) -> engine: a point maps to S * A x, a rotation matrix R to A R A^T, and
# the quaternion as engines.md says. A is orthogonal; det -1 turns right-handed into left.
UNITY_A = [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]
UNREAL_A = [[0, 0, 1], [-1, 0, 0], [0, 1, 0]]       # world: X forward, Y right, Z up
UNREAL_MESH_A = [[1, 0, 0], [0, 0, 1], [0, 1, 0]]   # mesh space: faces +Y, left is +X, Z up
GODOT_A = [[-1, 0, 0], [0, 1, 0], [0, 0, -1]]       # a half turn about +Y: faces -Z


def unity_q(q):
    x, y, z, w = q
    return [x, -y, -z, w]


def unreal_q(q):
    x, y, z, w = q
    return [-z, x, -y, w]


def unreal_mesh_q(q):
    x, y, z, w = q
    return [-x, -z, -y, w]


def godot_q(q):
    x, y, z, w = q
    return [-x, y, -z, w]


def unity_fk(parents, lpos, lrot, ends):
    """Unity's Transform: rotation = parent.rotation * localRotation, position =
    parent.position + parent.rotation * localPosition (Quaternion * Vector3)."""
    return fk(parents, lpos, lpos[0], lrot, ends)[1:]


def unreal_fk(parents, lpos, lrot, ends):
    """Unreal's FTransform, whose A * B applies A first: component-space = local * parent."""

    def compose(a, b):  # a then b
        return (qmul(b[0], a[0]), add(b[1], qrot(b[0], a[1])))

    cs, ends_out = [], {}
    for j, par in enumerate(parents):
        local = (lrot[j], lpos[j])
        cs.append(local if par < 0 else compose(local, cs[par]))
        if j in ends:
            ends_out[j] = compose(([0, 0, 0, 1], ends[j]), cs[j])[1]
    return [t for _, t in cs], ends_out


def godot_fk(parents, lpos, lrot, ends):
    """Godot's Transform (basis matrix and origin): global = parent_global * local, the
    basis of a quaternion as Basis(Quat) has it."""
    glob, ends_out = [], {}
    for j, par in enumerate(parents):
        basis, origin = qmat(lrot[j]), lpos[j]
        if par >= 0:
            pb, po = glob[par]
            basis, origin = mmul(pb, basis), add(po, mvec(pb, origin))
        glob.append((basis, origin))
        if j in ends:
            ends_out[j] = add(origin, mvec(basis, ends[j]))
    return [o for _, o in glob], ends_out


# ---- Collecting frames --------------------------------------------------------------------


async def collect(d):
    ws = await connect(d)
    w = await reply(ws, {"type": "hello", "req": 1})
    joints = w["skeleton"]["joints"]
    stand, walk = [], []
    await reply(ws, {"type": "spawn", "id": "a", "position": [0, 0], "req": 2})
    await reply(ws, {"type": "spawn", "id": "b", "position": [2, -1], "heading_rad": 2.2,
                     "req": 3})
    # Standing frames first, then a walk to a goal for each.
    end = time.time() + 1.0
    while time.time() < end:
        m = json.loads(await asyncio.wait_for(ws.recv(), 5))
        if m["type"] == "frame" and len(m["agents"]) == 2:
            stand.append(m)
    await reply(ws, {"type": "goal", "id": "a", "target": [1.0, 0.27, 3.0], "req": 4})
    await reply(ws, {"type": "goal", "id": "b", "target": [-1.5, 0.9, 1.0], "req": 5})
    end = time.time() + 5.0
    while time.time() < end:
        m = json.loads(await asyncio.wait_for(ws.recv(), 5))
        if m["type"] == "frame" and len(m["agents"]) == 2:
            walk.append(m)
    await ws.close()
    return joints, stand, walk


# ---- The checks -----------------------------------------------------------------------------


def check_rest_pose(joints):
    """The canonical rest pose (identity rotations, root at the origin) as engines.md states it."""
    idx = {j["name"]: i for i, j in enumerate(joints)}
    parents = [-1 if j["parent"] is None else idx[j["parent"]] for j in joints]
    offsets = [j["offset"] for j in joints]
    ends = {i: j["end"] for i, j in enumerate(joints) if "end" in j}
    ident = [[0, 0, 0, 1]] * len(joints)
    _, p, e = fk(parents, offsets, [0, 0, 0], ident, ends)
    pos = {n: p[i] for n, i in idx.items()}
    tol = 1e-6
    for side, sign in (("l", 1), ("r", -1)):
        for a, b in ((f"{side}_shoulder", f"{side}_elbow"), (f"{side}_elbow", f"{side}_wrist")):
            v = sub(pos[b], pos[a])
            check(sign * v[0] > 0.2 and abs(v[1]) < tol and abs(v[2]) < tol,
                  f"rest: {a}->{b} along {'+' if sign > 0 else '-'}X: {v}")
        hand = sub(e[idx[f"{side}_wrist"]], pos[f"{side}_wrist"])
        check(sign * hand[0] > 0.1 and math.degrees(math.atan2(math.hypot(hand[1], hand[2]),
                                                               abs(hand[0]))) < 3,
              f"rest: {side} hand within 3 degrees of {'+' if sign > 0 else '-'}X: {hand}")
        for a, b in ((f"{side}_hip", f"{side}_knee"), (f"{side}_knee", f"{side}_ankle")):
            v = sub(pos[b], pos[a])
            check(v[1] < -0.3 and abs(v[0]) < tol and abs(v[2]) < tol, f"rest: {a}->{b} down: {v}")
        foot = sub(e[idx[f"{side}_ankle"]], pos[f"{side}_ankle"])
        check(foot[2] > 0.1 and abs(foot[0]) < tol and abs(foot[1]) < tol,
              f"rest: {side} foot along +Z, the toe level with the ankle: {foot}")
        check(sign * pos[f"{side}_shoulder"][0] > 0.1 and sign * pos[f"{side}_hip"][0] > 0.05,
              f"rest: the {side} side at {'+' if sign > 0 else '-'}X")
    for a, b in (("chest", "neck"), ("neck", "head")):
        v = sub(pos[b], pos[a])
        check(v[1] > 0.05 and abs(v[0]) < tol and abs(v[2]) < tol, f"rest: {a}->{b} up: {v}")
    for a, b in (("hips", "spine"), ("spine", "chest")):
        v = sub(pos[b], pos[a])
        check(v[1] > 0.05 and abs(v[0]) < tol, f"rest: {a}->{b} up, in the YZ plane: {v}")
    print("rest pose: arms +-X, legs -Y, feet +Z, left at +X; leg hip->ankle",
          f"{pos['l_knee'][1] - pos['l_ankle'][1] + pos['l_hip'][1] - pos['l_knee'][1]:.6f} m,",
          f"foot {norm(sub(e[idx['l_ankle']], pos['l_ankle'])):.6f} m")
    return parents, offsets, ends, idx


def check_stance(frames, parents, offsets, ends, idx):
    """A standing agent's feet: toes on the floor, the foot pitched down, its angle printed."""
    pitches, toe_y, ankle_y = [], [], []
    for m in frames:
        for a in m["agents"]:
            if a.get("contacts") != [True, True, True, True]:
                continue
            g, p, e = fk(parents, offsets, a["root"], a["rot"], ends)
            for f in ("l_ankle", "r_ankle"):
                j = idx[f]
                v = sub(e[j], p[j])
                pitches.append(math.degrees(math.atan2(-v[1], math.hypot(v[0], v[2]))))
                toe_y.append(e[j][1])
                ankle_y.append(p[j][1])
    check(len(pitches) > 20, f"standing frames with all four contacts: {len(pitches)}")
    if pitches:
        print(f"stance: toe-down pitch {min(pitches):.2f} to {max(pitches):.2f} deg, toe y "
              f"{min(toe_y):.4f} to {max(toe_y):.4f} m, ankle y {min(ankle_y):.4f} to "
              f"{max(ankle_y):.4f} m")
        check(all(15 < x < 30 for x in pitches), "stance: the foot pitched 15 to 30 degrees down")
        check(all(abs(y) < 0.01 for y in toe_y), "stance: the toes within 1 cm of the floor")


def check_engines(frames, parents, offsets, ends):
    engines = [
        # name, A, scale, quaternion map, engine FK, tolerance in engine units
        ("unity", UNITY_A, 1.0, unity_q, unity_fk, 1e-6),
        ("unreal", UNREAL_A, 100.0, unreal_q, unreal_fk, 1e-4),
        ("unreal-mesh", UNREAL_MESH_A, 100.0, unreal_mesh_q, unreal_fk, 1e-4),
        ("godot", GODOT_A, 1.0, godot_q, godot_fk, 1e-6),
    ]
    for name, A, s, qmap, engine_fk, tol in engines:
        worst_q = worst_p = 0.0
        n = 0
        lofs = [scale(s, mvec(A, t)) for t in offsets]
        lends = {j: scale(s, mvec(A, v)) for j, v in ends.items()}
        for m in frames:
            for a in m["agents"]:
                _, p, e = fk(parents, offsets, a["root"], a["rot"], ends)
                lrot = [qmap(q) for q in a["rot"]]
                for q, q2 in zip(a["rot"], lrot):
                    want = mmul(mmul(A, qmat(q)), mT(A))
                    got = qmat(q2)
                    worst_q = max(worst_q, max(abs(want[i][k] - got[i][k])
                                               for i in range(3) for k in range(3)))
                lpos = [scale(s, mvec(A, a["root"]))] + lofs[1:]
                pe, ee = engine_fk(parents, lpos, lrot, lends)
                for j in range(len(parents)):
                    worst_p = max(worst_p, dist(pe[j], scale(s, mvec(A, p[j]))))
                for j in ends:
                    worst_p = max(worst_p, dist(ee[j], scale(s, mvec(A, e[j]))))
                n += 1
        print(f"{name}: {n} agent frames, rotation matrices within {worst_q:.2e}, "
              f"positions within {worst_p:.2e} {'cm' if s == 100 else 'm'}")
        check(n > 100, f"{name}: frames compared: {n}")
        check(worst_q < 1e-9, f"{name}: the quaternion map is A R A^T: {worst_q}")
        check(worst_p < tol, f"{name}: engine FK equals the mapped stream FK: {worst_p}")

    # The facing of ground.yaw, mapped as a point, against the yaw each engine reads from it.
    worst = 0.0
    for m in frames:
        for a in m["agents"]:
            yaw = a["ground"]["yaw"]
            f = [math.sin(yaw), 0.0, math.cos(yaw)]
            u = -yaw  # Unity's eulerAngles.y: +Z turned towards +X
            worst = max(worst, dist(mvec(UNITY_A, f), [math.sin(u), 0, math.cos(u)]))
            u = -yaw  # Unreal's Yaw: +X turned towards +Y
            worst = max(worst, dist(mvec(UNREAL_A, f), [math.cos(u), math.sin(u), 0]))
            basis = qmat(qaxis([0, 1, 0], yaw))  # Godot's rotation.y = yaw; forward -basis.z
            worst = max(worst, dist(mvec(GODOT_A, f), [-basis[r][2] for r in range(3)]))
    check(worst < 1e-12, f"ground.yaw as each engine's yaw: {worst}")

    # Godot, a rig imported from glTF (its rest facing +Z, as the stream's): the stream unchanged
    # but for the root, turned half about +Y; the body faces -Z.
    turn = [0, 1, 0, 0]
    worst = 0.0
    for m in frames:
        for a in m["agents"]:
            _, p, e = fk(parents, offsets, a["root"], a["rot"], ends)
            lrot = [qmul(turn, a["rot"][0])] + a["rot"][1:]
            lpos = [qrot(turn, a["root"])] + offsets[1:]
            pe, ee = godot_fk(parents, lpos, lrot, ends)
            for j in range(len(parents)):
                worst = max(worst, dist(pe[j], mvec(GODOT_A, p[j])))
            for j in ends:
                worst = max(worst, dist(ee[j], mvec(GODOT_A, e[j])))
    print(f"godot-root: positions within {worst:.2e} m")
    check(worst < 1e-6, f"godot-root: a turned root equals the mapped stream FK: {worst}")


def check_retarget(frames, parents, offsets, ends, idx):
    """The bind-pose step onto a rig with its own bone lengths and bone frames, bound in an
    A-pose with a twisted forearm."""
    rng = random.Random(20)
    n = len(parents)
    children = [[c for c in range(n) if parents[c] == j] for j in range(n)]

    def rand_q():
        q = [rng.gauss(0, 1) for _ in range(4)]
        k = norm(q)
        return [x / k for x in q]

    # What only the test knows: the rig's bone frames in the contract's rest pose (T_true),
    # its bone lengths relative to the stream's, and the pose it is bound in (the A-pose).
    t_true = [rand_q() for _ in range(n)]
    k = [rng.uniform(0.7, 1.4) for _ in range(n)]
    k[idx["l_knee"]] = k[idx["r_knee"]] = 1.15   # legs of one length, each side
    k[idx["l_ankle"]] = k[idx["r_ankle"]] = 1.05
    rig_ofs = [[0, 0, 0]] + [scale(k[c], qrot(qinv(t_true[parents[c]]), offsets[c]))
                             for c in range(1, n)]
    rig_ends = {j: scale(1.1, qrot(qinv(t_true[j]), v)) for j, v in ends.items()}
    a_pose = [[0, 0, 0, 1]] * n
    a_pose[idx["l_shoulder"]] = qaxis([0, 0, 1], math.radians(-45))
    a_pose[idx["r_shoulder"]] = qaxis([0, 0, 1], math.radians(45))
    a_pose[idx["l_elbow"]] = qaxis([1, 0, 0], math.radians(30))   # a twist about the bone
    a_pose[idx["r_elbow"]] = qaxis([0, 1, 0], math.radians(-20))  # and a bend
    aw, _, _ = fk(parents, offsets, [0, 0, 0], a_pose, {})
    bind_world = [qmul(aw[j], t_true[j]) for j in range(n)]
    bind_local = [bind_world[0]] + [qmul(qinv(bind_world[parents[j]]), bind_world[j])
                                    for j in range(1, n)]

    # What an integrator has: rig_ofs, rig_ends, bind_local. The bind-pose step.
    B = fk(parents, rig_ofs, [0, 0, 0], bind_local, {})[0]
    # Exact: the bind pose said as contract local rotations (the A-pose), T_j = A_j^-1 B_j.
    t_exact = [qmul(qinv(aw[j]), B[j]) for j in range(n)]
    # Directions only: per joint, the shortest arc from its bind bone to the contract's.
    t_arc = []
    for j in range(n):
        if children[j]:
            c = children[j][0]
            bone, want = qrot(B[j], rig_ofs[c]), offsets[c]
        else:
            bone, want = qrot(B[j], rig_ends[j]), ends[j]
        t_arc.append(qmul(qarc(bone, want), B[j]))

    leg = lambda ofs: norm(ofs[idx["l_knee"]]) + norm(ofs[idx["l_ankle"]])
    ratio = leg(rig_ofs) / leg(offsets)
    for label, T in (("exact", t_exact), ("shortest-arc", t_arc)):
        worst = worst_rot = 0.0
        for m in frames:
            for a in m["agents"]:
                g, p, e = fk(parents, offsets, a["root"], a["rot"], ends)
                q = a["rot"]
                local = [qmul(q[0], T[0])] + [qmul(qmul(qinv(T[parents[j]]), q[j]), T[j])
                                              for j in range(1, n)]
                root = scale(ratio, a["root"])
                rg, rp, re = fk(parents, rig_ofs, root, local, rig_ends)
                for c in range(1, n):
                    want = unit(sub(p[c], p[parents[c]]))
                    got = unit(sub(rp[c], rp[parents[c]]))
                    worst = max(worst, dist(want, got))
                for j in ends:
                    worst = max(worst, dist(unit(sub(e[j], p[j])), unit(sub(re[j], rp[j]))))
                if label == "exact":
                    for j in range(n):
                        want = qmat(qmul(g[j], t_true[j]))
                        got = qmat(rg[j])
                        worst_rot = max(worst_rot, max(abs(want[r][s] - got[r][s])
                                                       for r in range(3) for s in range(3)))
        print(f"retarget ({label}): bone directions within {worst:.2e}"
              + (f", bone frames within {worst_rot:.2e}" if label == "exact" else ""))
        check(worst < 1e-6, f"retarget ({label}): bone directions as the stream's: {worst}")
        if label == "exact":
            check(worst_rot < 1e-9, f"retarget (exact): rig world = G_j T_j: {worst_rot}")
    # The shortest arc leaves the forearm's twist of the bind pose in: directions only.
    ta, te = qmat(t_arc[idx["l_elbow"]]), qmat(t_exact[idx["l_elbow"]])
    twist = max(abs(ta[r][s] - te[r][s]) for r in range(3) for s in range(3))
    print(f"retarget: the shortest arc keeps the bind pose's forearm twist ({twist:.3f})")
    check(twist > 0.1, "retarget: the twisted forearm's twist is not recovered by the arc alone")
    check(abs(ratio - (1.15 * norm(offsets[idx["l_knee"]]) + 1.05 * norm(offsets[idx["l_ankle"]]))
              / leg(offsets)) < 1e-12, "retarget: the leg-length ratio")


async def main():
    with Daemon(PRIMD, OUT, "engines", "--model", MODEL, "--linger", "2") as d:
        joints, stand, walk = await collect(d)
    parents, offsets, ends, idx = check_rest_pose(joints)
    check_stance(stand, parents, offsets, ends, idx)
    walking = [m for m in walk if any(a["action"] != "stand" for a in m["agents"])]
    check(len(walking) > 100, f"walking frames: {len(walking)}")
    frames = stand[::4] + walking[::2]
    check_engines(frames, parents, offsets, ends)
    check_retarget(frames, parents, offsets, ends, idx)


asyncio.run(main())
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
