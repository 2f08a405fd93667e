#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""How synthesized walking-and-reaching compares with real motion capture: a benchmark.

Usage: python3 tests/bench/motion-quality.py [--quick] [--json OUT] [--only synth|real]
           [--jobs N] [--prim PRIM] [--model MODEL] [--mocap DIR] [--workdir DIR]

Runs `prim synth` over a grid of goals (distances, target heights, directions, goal jumps,
30/60/120 Hz) and `prim convert` over real walks (ACCAD, CMU) and reaches (ACCAD pick-up-box,
HDM05 grabHighR / depositFloorR), reads every BVH with its own parser and forward kinematics
(nothing from lib/) and measures, per take:
  - contacts of each heel and toe (within 2 cm of the floor, slower than 0.25 m/s), the slide
    while in contact (worst / median, heels and toes apart) and from heel strike to foot flat;
  - floor penetration (frames with a foot point over 5 mm below the floor, the deepest);
  - the hips moving backwards along the pelvis facing, the hips acceleration at 30 Hz;
  - the largest limb-bone turn per 60 Hz frame, the knee flexion while walking;
  - per gait cycle: stride, cadence, left arm swing, pelvis bob;
  - synth: the palm's closest approach to the target and how long it stays within 3 cm;
  - elbow and wrist peak (joint) angular speeds during the reach;
  - the hips path length against the straight line, the final stance, and how far the final
    stances of one goal at 30, 60 and 120 Hz lie apart.
The heel is the point on the floor below the ankle while the foot stands flat, estimated per
take. Synth walks stand on y = 0; a real take's floor is a plane (capture floors are not level
in the takes' frame: they rise by up to 2 cm a metre), its slope fitted to the flat-stance
ankles and its level the 2nd percentile of the lowest foot point. The first 0.1 s of the CMU
takes, a blend from the converter's rest pose, is dropped. Prints one line per synth walk, one
per real take and a "synth vs real" summary; progress goes to stderr. It does not judge: exit 0
when it ran, 2 on bad arguments or a missing prim binary.
"""
import argparse
import concurrent.futures
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

LIMB_JOINTS = [f"{side}_{joint}" for side in "lr"
               for joint in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")]
FOOT_POINTS = ["l_heel", "l_toe", "r_heel", "r_toe"]

CONTACT_HEIGHT_M = 0.02      # a point touches the floor below this height ...
CONTACT_SPEED_M_S = 0.25     # ... moving horizontally slower than this
RELEASE_HEIGHT_M = 0.03      # and leaves it above this height or faster than this speed
RELEASE_SPEED_M_S = 0.5
MIN_CONTACT_S = 0.05         # shorter contacts are flicker
MERGE_GAP_S = 0.1            # contacts apart by less than this are one (real stance feet jitter)
FLAT_BAND_M = 0.02           # flat stance: the ankle within this of its low level ...
FLAT_SPEED_M_S = 0.25        # ... and both slower than this
PENETRATION_M = 0.005
PALM_M = 0.08
HOLD_RADIUS_M = 0.03
ACCEL_HZ = 30
CMU_BLEND_S = 0.1            # cmu-daz takes blend in from the rest pose over their first frames


# --- vectors and 3x3 rotation matrices (row-major 9-tuples) -----------------------------------

IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def norm(v):
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def hdist(a, b):
    """Horizontal (x, z) distance."""
    return math.hypot(a[0] - b[0], a[2] - b[2])


def vector_angle(a, b):
    cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b))
    return math.acos(max(-1.0, min(1.0, cos)))


def axis_rotation(axis, degrees):
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    if axis == 0:
        return (1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    if axis == 1:
        return (c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    return (c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)


def mat_mul(a, b):
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
            a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
            a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
            a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
            a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


def mat_vec(m, v):
    return (m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
            m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2])


def mat_t_vec(m, v):
    """Transpose(m) times v: a world vector in the frame m."""
    return (m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
            m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
            m[2] * v[0] + m[5] * v[1] + m[8] * v[2])


def rotation_angle(a, b):
    """Angle of the rotation taking a to b (radians): trace(aᵀb) = 1 + 2 cos."""
    trace = sum(x * y for x, y in zip(a, b))
    return math.acos(max(-1.0, min(1.0, (trace - 1.0) / 2.0)))


def facing(rot):
    """The pelvis facing: the rotation applied to +Z, on the floor, normalised (None if vertical)."""
    x, z = rot[2], rot[8]
    length = math.hypot(x, z)
    return (x / length, z / length) if length > 1e-9 else None


def percentile(values, p):
    ordered = sorted(values)
    if not ordered:
        return None
    x = (len(ordered) - 1) * p / 100.0
    i = int(x)
    if i + 1 >= len(ordered):
        return ordered[-1]
    return ordered[i] + (ordered[i + 1] - ordered[i]) * (x - i)


def median(values):
    return statistics.median(values) if values else None


# --- BVH and forward kinematics --------------------------------------------------------------

END_SITE = "End Site"


def read_bvh(path):
    """Joints (names, parents, offsets, channels, first End Site offset), frames and frame time."""
    with open(path) as f:
        tokens = f.read().split()
    names, parents, offsets, channels, end_sites = [], [], [], [], {}
    stack, declared, i = [], None, 0
    while tokens[i].upper() != "MOTION":
        word = tokens[i]
        if word in ("ROOT", "JOINT"):
            names.append(tokens[i + 1])
            parents.append(stack[-1] if stack else -1)
            offsets.append((0.0, 0.0, 0.0))
            channels.append([])
            declared = len(names) - 1
            i += 2
        elif word == "End":
            declared = END_SITE
            i += 2
        elif word == "{":
            stack.append(declared)
            i += 1
        elif word == "}":
            stack.pop()
            i += 1
        elif word == "OFFSET":
            offset = tuple(float(t) for t in tokens[i + 1:i + 4])
            if stack[-1] == END_SITE:
                end_sites.setdefault(stack[-2], offset)
            else:
                offsets[stack[-1]] = offset
            i += 4
        elif word == "CHANNELS":
            count = int(tokens[i + 1])
            channels[stack[-1]] = tokens[i + 2:i + 2 + count]
            i += 2 + count
        else:  # HIERARCHY
            i += 1
    count, frame_time = int(tokens[i + 2]), float(tokens[i + 5])  # MOTION Frames: N Frame Time: T
    values = [float(t) for t in tokens[i + 6:]]
    width = sum(len(c) for c in channels)
    count = min(count, len(values) // width)
    frames = [values[k * width:(k + 1) * width] for k in range(count)]
    return {"names": names, "parents": parents, "offsets": offsets, "channels": channels,
            "end_sites": end_sites, "frames": frames, "frame_time": frame_time}


class Motion:
    """World positions and rotations of every joint per frame, local rotations, End Sites."""

    def __init__(self, bvh):
        rate = 1.0 / bvh["frame_time"]
        self.rate = float(round(rate)) if abs(rate - round(rate)) < 1e-3 else rate
        self.n = len(bvh["frames"])
        names, parents, offsets = bvh["names"], bvh["parents"], bvh["offsets"]
        columns, column = [], 0
        for chans in bvh["channels"]:
            spec = []
            for chan in chans:
                spec.append((chan[1:].lower() == "position", "XYZ".index(chan[0].upper()), column))
                column += 1
            columns.append(spec)
        self.pos = {name: [] for name in names}
        self.rot = {name: [] for name in names}
        self.local = {name: [] for name in names}
        self.end = {names[j]: [] for j in bvh["end_sites"]}
        for frame in bvh["frames"]:
            world_pos, world_rot = [], []
            for j, name in enumerate(names):
                t, r = list(offsets[j]), IDENTITY
                for is_position, axis, col in columns[j]:
                    if is_position:
                        t[axis] += frame[col]
                    else:
                        r = mat_mul(r, axis_rotation(axis, frame[col]))
                p = parents[j]
                if p < 0:
                    wp, wr = tuple(t), r
                else:
                    d = mat_vec(world_rot[p], t)
                    wp = (world_pos[p][0] + d[0], world_pos[p][1] + d[1], world_pos[p][2] + d[2])
                    wr = mat_mul(world_rot[p], r)
                world_pos.append(wp)
                world_rot.append(wr)
                self.pos[name].append(wp)
                self.rot[name].append(wr)
                self.local[name].append(r)
                if j in bvh["end_sites"]:
                    d = mat_vec(wr, bvh["end_sites"][j])
                    self.end[name].append((wp[0] + d[0], wp[1] + d[1], wp[2] + d[2]))


def velocities(points, rate):
    """Central differences over 1/30 s either side (mocap at 120 Hz jitters by millimetres), m/s."""
    half = max(1, round(rate / 30))
    out = []
    for f in range(len(points)):
        a, b = max(0, f - half), min(len(points) - 1, f + half)
        if b == a:
            out.append((0.0, 0.0, 0.0))
            continue
        d = sub(points[b], points[a])
        out.append((d[0] * rate / (b - a), d[1] * rate / (b - a), d[2] * rate / (b - a)))
    return out


def resample(points, rate, hz):
    """Every k-th frame when the rate is a multiple of hz, linear interpolation otherwise."""
    ratio = rate / hz
    if ratio >= 1 and abs(ratio - round(ratio)) < 1e-6:
        return points[::round(ratio)]
    out = []
    for i in range(int((len(points) - 1) / ratio) + 1):
        x = i * ratio
        k = int(x)
        a = x - k
        if k + 1 >= len(points):
            out.append(points[k])
        else:
            out.append(tuple(p + (q - p) * a for p, q in zip(points[k], points[k + 1])))
    return out


def angles_per_60hz_frame(rots, rate):
    """Angle between rotations 1/60 s apart; where the rate is not a multiple of 60 (30 Hz), the
    angle between consecutive frames scaled by rate/60. Index: the earlier frame."""
    ratio = rate / 60.0
    if ratio >= 1 and abs(ratio - round(ratio)) < 1e-6:
        step, scale = round(ratio), 1.0
    else:
        step, scale = 1, ratio
    return [rotation_angle(rots[f], rots[f + step]) * scale for f in range(len(rots) - step)]


# --- the points: floor, heels, toes, palms ---------------------------------------------------

class Floor:
    """A floor plane: its level at the centre and its slope along x and z (m/m). Real capture
    floors are not always level in the take's frame (CMU 07_01 rises about 2 cm a metre)."""

    def __init__(self, level=0.0, slope=(0.0, 0.0), centre=(0.0, 0.0)):
        self.level, self.slope, self.centre = level, slope, centre

    def height(self, p):
        """Height of p above the floor."""
        return (p[1] - self.level - self.slope[0] * (p[0] - self.centre[0])
                - self.slope[1] * (p[2] - self.centre[1]))

    def at_level(self, level):
        return Floor(level, self.slope, self.centre)


def flat_frames(m, side, floor=None):
    """Flat stance: frames in which the ankle and the toe of a foot are both slow and, with a
    floor, the ankle within 2 cm of its low level (5th percentile of its height). (The toe, an
    End Site above the floor in some takes, is lowest at toe-off, not in flat stance.)"""
    ankle, toe = m.pos[f"{side}_ankle"], m.end[f"{side}_ankle"]
    ankle_v, toe_v = velocities(ankle, m.rate), velocities(toe, m.rate)
    frames = [f for f in range(m.n) if norm(ankle_v[f]) < FLAT_SPEED_M_S and norm(toe_v[f]) < FLAT_SPEED_M_S]
    if floor is None:
        return frames
    ankle_h = [floor.height(p) for p in ankle]
    ankle_low = percentile(ankle_h, 5)
    return [f for f in frames if ankle_h[f] < ankle_low + FLAT_BAND_M]


def heel_offsets(m, floor):
    """Per foot, the vector from the ankle straight down to the floor in the ankle's frame,
    averaged over flat-stance frames; zero (the heel is the ankle) if there are none."""
    offsets, notes = {}, []
    for side in "lr":
        ankle, rot = m.pos[f"{side}_ankle"], m.rot[f"{side}_ankle"]
        flat = flat_frames(m, side, floor)
        if len(flat) < 3:
            offsets[side] = (0.0, 0.0, 0.0)
            notes.append(f"{side} foot: no flat stance, heel = ankle")
            continue
        total = [0.0, 0.0, 0.0]
        for f in flat:
            local = mat_t_vec(rot[f], (0.0, -floor.height(ankle[f]), 0.0))
            total = [t + c for t, c in zip(total, local)]
        offsets[side] = tuple(t / len(flat) for t in total)
    return offsets, notes


def foot_points(m, offsets):
    """Heel and toe tracks of both feet."""
    points = {}
    for side in "lr":
        ankle, rot = m.pos[f"{side}_ankle"], m.rot[f"{side}_ankle"]
        heel = []
        for a, r in zip(ankle, rot):
            d = mat_vec(r, offsets[side])
            heel.append((a[0] + d[0], a[1] + d[1], a[2] + d[2]))
        points[f"{side}_heel"] = heel
        points[f"{side}_toe"] = m.end[f"{side}_ankle"]
    return points


def floor_tilt(m):
    """The floor's slope, fitted to the ankles in flat stance (a level per foot), ridge-regularised
    by (0.5 m)² a sample so that only the directions the feet cover get a slope."""
    rows = []  # (x, z, y) about each foot's mean
    for side in "lr":
        samples = [m.pos[f"{side}_ankle"][f] for f in flat_frames(m, side)]
        if samples:
            mean = [sum(p[i] for p in samples) / len(samples) for i in range(3)]
            rows += [(p[0] - mean[0], p[2] - mean[2], p[1] - mean[1]) for p in samples]
    ridge = 0.25 * len(rows)
    sxx = sum(x * x for x, _, _ in rows) + ridge
    szz = sum(z * z for _, z, _ in rows) + ridge
    sxz = sum(x * z for x, z, _ in rows)
    sxy, szy = sum(x * y for x, _, y in rows), sum(z * y for _, z, y in rows)
    det = sxx * szz - sxz * sxz
    slope = ((sxy * szz - szy * sxz) / det, (szy * sxx - sxy * sxz) / det) if rows else (0.0, 0.0)
    hips = m.pos["hips"]
    return Floor(0.0, slope, (sum(p[0] for p in hips) / m.n, sum(p[2] for p in hips) / m.n))


def estimate_floor(m):
    """Real takes: the tilt from the flat-stance ankles; the heels from a first level, the 2nd
    percentile of the lowest toe or ankle per frame; the floor's level the 2nd percentile of the
    lowest foot point per frame. Returns the floor and heel_offsets() (made with the first level:
    made again with the floor, each round would lower the heels and the floor)."""
    tilt = floor_tilt(m)
    lowest = [min(tilt.height(m.pos["l_ankle"][f]), tilt.height(m.pos["r_ankle"][f]),
                  tilt.height(m.end["l_ankle"][f]), tilt.height(m.end["r_ankle"][f])) for f in range(m.n)]
    offsets, notes = heel_offsets(m, tilt.at_level(percentile(lowest, 2)))
    points = foot_points(m, offsets)
    level = percentile([min(tilt.height(points[p][f]) for p in FOOT_POINTS) for f in range(m.n)], 2)
    return tilt.at_level(level), (offsets, notes)


def palm_track(m, side):
    """8 cm along the wrist's bone towards its End Site (the End Site if nearer)."""
    out = []
    for w, e in zip(m.pos[f"{side}_wrist"], m.end[f"{side}_wrist"]):
        d = sub(e, w)
        length = norm(d)
        k = min(PALM_M, length) / length if length > 0 else 0.0
        out.append((w[0] + d[0] * k, w[1] + d[1] * k, w[2] + d[2] * k))
    return out


# --- the measures ---------------------------------------------------------------------------

def contact_intervals(points, floor, rate):
    """[start, end) frames in contact: enters within 2 cm of the floor and below 0.25 m/s
    horizontally, leaves above 3 cm or 0.5 m/s (so that a foot skating on the floor stays in
    contact); contacts less than 0.1 s apart merged (real stance feet jitter), contacts shorter
    than 0.05 s dropped."""
    speeds = [math.hypot(v[0], v[2]) for v in velocities(points, rate)]
    intervals, start = [], None
    for f, (p, v) in enumerate(zip(points, speeds)):
        height = floor.height(p)
        if start is None:
            if height < CONTACT_HEIGHT_M and v < CONTACT_SPEED_M_S:
                start = f
        elif height > RELEASE_HEIGHT_M or v > RELEASE_SPEED_M_S:
            intervals.append((start, f))
            start = None
    if start is not None:
        intervals.append((start, len(points)))
    merged = []
    for a, b in intervals:
        if merged and (a - merged[-1][1]) / rate < MERGE_GAP_S:
            merged[-1] = (merged[-1][0], b)
        else:
            merged.append((a, b))
    return [(a, b) for a, b in merged if (b - a) / rate >= MIN_CONTACT_S]


def slide(track, start, end):
    """Largest horizontal displacement over [start, end) from where the point was at start."""
    return max(hdist(track[f], track[start]) for f in range(start, end))


def contact_slides(points, contacts):
    """Slide of every contact interval, heels and toes apart (m)."""
    out = {"heel": [], "toe": []}
    for name in FOOT_POINTS:
        out[name.split("_")[1]] += [slide(points[name], a, b) for a, b in contacts[name]]
    return out


def strike_to_flat_slides(points, contacts):
    """The heel's slide from heel strike until the toe of that foot touches down (m)."""
    out = []
    for side in "lr":
        for start, end in contacts[f"{side}_heel"]:
            toe_downs = [a for a, _ in contacts[f"{side}_toe"] if start <= a < end]
            if toe_downs:
                out.append(slide(points[f"{side}_heel"], start, toe_downs[0] + 1))
    return out


def penetration(points, floor, n):
    """Fraction of frames with a foot point more than 5 mm below the floor, the deepest (m)."""
    depths = [-min(floor.height(points[p][f]) for p in FOOT_POINTS) for f in range(n)]
    return sum(d > PENETRATION_M for d in depths) / n, max(0.0, max(depths))


def hips_backwards(m):
    """The most negative hips horizontal speed along the pelvis facing, as a positive m/s."""
    worst, frame = 0.0, None
    for f, (v, r) in enumerate(zip(velocities(m.pos["hips"], m.rate), m.rot["hips"])):
        face = facing(r)
        if face and -(v[0] * face[0] + v[2] * face[1]) > worst:
            worst, frame = -(v[0] * face[0] + v[2] * face[1]), f
    return worst, frame


def hips_acceleration(hips30, rate):
    """Largest second difference of the hips resampled at 30 Hz (m/s²) and its frame."""
    worst, frame = 0.0, None
    for i in range(1, len(hips30) - 1):
        a = norm(tuple(p - 2 * q + r for p, q, r in zip(hips30[i - 1], hips30[i], hips30[i + 1])))
        if a * ACCEL_HZ ** 2 > worst:
            worst, frame = a * ACCEL_HZ ** 2, round(i * rate / ACCEL_HZ)
    return worst, frame


def largest_bone_turn(m):
    """The largest world-rotation change of a limb bone per 60 Hz frame: (rad, joint, frame)."""
    best = (0.0, None, None)
    for joint in LIMB_JOINTS:
        for f, angle in enumerate(angles_per_60hz_frame(m.rot[joint], m.rate)):
            if angle > best[0]:
                best = (angle, joint, f)
    return best


def knee_flexion(m, end):
    """Largest angle between thigh and shin over frames [0, end), degrees, per knee."""
    out = {}
    for side in "lr":
        hip, knee, ankle = m.pos[f"{side}_hip"], m.pos[f"{side}_knee"], m.pos[f"{side}_ankle"]
        out[f"{side}_knee"] = max(math.degrees(vector_angle(sub(knee[f], hip[f]), sub(ankle[f], knee[f])))
                                  for f in range(max(1, end)))
    return out


def arm_swing_angle(m, f):
    """The left upper arm's angle from hanging down, forwards positive, in the pelvis' sagittal
    plane (degrees)."""
    face = facing(m.rot["hips"][f])
    arm = sub(m.pos["l_elbow"][f], m.pos["l_shoulder"][f])
    return math.degrees(math.atan2(arm[0] * face[0] + arm[2] * face[1], -arm[1]))


def heel_strikes(m, contacts, side):
    """Starts of the heel's contacts, but for one under way as the take starts (first 0.1 s)."""
    return [a for a, _ in contacts[f"{side}_heel"] if a >= 0.1 * m.rate]


def gait_cycles(m, floor, contacts, end):
    """Heel strike to the next heel strike of the same foot with one strike of the other foot
    between, ending by frame end: stride (hips horizontal travel, m), cadence (steps/min), arm
    swing (deg), pelvis bob (hips height range, m)."""
    cycles = []
    hips = m.pos["hips"]
    for side, other in (("l", "r"), ("r", "l")):
        strikes, others = heel_strikes(m, contacts, side), heel_strikes(m, contacts, other)
        for a, b in zip(strikes, strikes[1:]):
            if b > end:
                break
            if sum(a < o < b for o in others) != 1:
                continue
            swing = [arm_swing_angle(m, f) for f in range(a, b + 1)]
            heights = [floor.height(hips[f]) for f in range(a, b + 1)]
            cycles.append({"foot": side, "start": a, "end": b,
                           "stride_m": hdist(hips[a], hips[b]),
                           "cadence_steps_min": 120.0 * m.rate / (b - a),
                           "arm_swing_deg": max(swing) - min(swing),
                           "pelvis_bob_m": max(heights) - min(heights)})
    return sorted(cycles, key=lambda c: c["start"])


def reach_to_target(m, target):
    """The palm nearest the target: its closest distance (m), the longest it stays within 3 cm
    (s), and which hand."""
    best = None
    for side in "lr":
        distances = [norm(sub(p, target)) for p in palm_track(m, side)]
        run = longest = 0
        for d in distances:
            run = run + 1 if d < HOLD_RADIUS_M else 0
            longest = max(longest, run)
        if best is None or min(distances) < best[0]:
            best = (min(distances), longest / m.rate, side)
    return best


def reach_joint_speeds(m, start):
    """Peak joint (local) angular speeds of the elbows and of the wrists from frame start, rad/s."""
    out = {}
    for joint in ("elbow", "wrist"):
        out[joint] = max(max(angles_per_60hz_frame(m.local[f"{side}_{joint}"][start:], m.rate),
                             default=0.0) * 60.0 for side in "lr")
    return out


def hips_path(hips30):
    """Horizontal path length of the hips and the straight line from start to final stance (m)."""
    path = sum(hdist(a, b) for a, b in zip(hips30, hips30[1:]))
    return path, hdist(hips30[0], hips30[-1])


def measure(m, floor=None, walk_end=None, reach_start=None, target=None):
    """Every measure of one take; floor None: estimated (real takes)."""
    out = {"rate_hz": m.rate, "frames": m.n}
    if floor is None:
        floor, (offsets, notes) = estimate_floor(m)
        out["floor_estimated"] = {"level_m": floor.level, "slope_x": floor.slope[0], "slope_z": floor.slope[1],
                                  "centre_xz": floor.centre}
    else:
        floor = Floor(floor)
        offsets, notes = heel_offsets(m, floor)
    out["heel_offsets"], out["heel_notes"] = offsets, notes
    points = foot_points(m, offsets)
    contacts = {p: contact_intervals(points[p], floor, m.rate) for p in FOOT_POINTS}
    out["contacts"] = contacts
    slides = contact_slides(points, contacts)
    flat = strike_to_flat_slides(points, contacts)
    out.update(toe_slide_worst_m=max(slides["toe"], default=None), toe_slide_median_m=median(slides["toe"]),
               heel_slide_worst_m=max(slides["heel"], default=None), heel_slide_median_m=median(slides["heel"]),
               strike_to_flat_worst_m=max(flat, default=None), strike_to_flat_median_m=median(flat))
    out["penetration_fraction"], out["penetration_deepest_m"] = penetration(points, floor, m.n)
    out["backwards_m_s"], out["backwards_frame"] = hips_backwards(m)
    hips30 = resample(m.pos["hips"], m.rate, ACCEL_HZ)
    out["hips_accel_m_s2"], out["hips_accel_frame"] = hips_acceleration(hips30, m.rate)
    out["bone_turn_rad"], out["bone_turn_joint"], out["bone_turn_frame"] = largest_bone_turn(m)
    walk_end = m.n if walk_end is None else walk_end
    out["knee_flex_max_deg"] = knee_flexion(m, walk_end)
    out["knee_flex_min_of_max_deg"] = min(out["knee_flex_max_deg"].values())
    out["cycles"] = gait_cycles(m, floor, contacts, walk_end)
    if target is not None:
        out["palm_min_m"], out["palm_hold_s"], out["palm_side"] = reach_to_target(m, target)
    if reach_start is not None:
        speeds = reach_joint_speeds(m, reach_start)
        out["elbow_peak_rad_s"], out["wrist_peak_rad_s"] = speeds["elbow"], speeds["wrist"]
    out["path_m"], out["straight_m"] = hips_path(hips30)
    out["path_excess_m"] = out["path_m"] - out["straight_m"]
    final = m.pos["hips"][-1]
    out["final_stance"] = [final[0], final[2]]
    if target is not None:
        out["stance_to_target_m"] = hdist(final, target)
    return out


# --- the runs -------------------------------------------------------------------------------

def goal(name, args, rate=60, rate_group=None):
    return {"name": name if rate == 60 else f"{name} @{rate}Hz",
            "args": args + ([] if rate == 60 else ["--rate", str(rate)]), "rate_group": rate_group}


def direction_args(degrees):
    a = math.radians(degrees)
    return ["--target", f"{3 * math.sin(a):.4f},0.8,{3 * math.cos(a):.4f}"]


def synth_goals(quick):
    if quick:
        return [goal("d1.5", ["--distance", "1.5"]), goal("d3", ["--distance", "3"], rate_group="d3"),
                goal("d3", ["--distance", "3"], 30, "d3"),
                goal("d3 h1.2", ["--distance", "3", "--target-height", "1.2"]),
                goal("a90", direction_args(90)), goal("d3 jump1:+0.8", ["--distance", "3", "--jump", "1.0:0.8"])]
    goals = [goal(f"d{d:g}", ["--distance", f"{d:g}"], rate_group=f"d{d:g}" if d in (3, 6) else None)
             for d in (0.8, 1.5, 2.5, 3, 4, 6, 10)]
    goals += [goal(f"d3 h{h:g}", ["--distance", "3", "--target-height", f"{h:g}"]) for h in (0.05, 0.3, 0.8, 1.2, 1.6)]
    goals += [goal(f"a{a}", direction_args(a), rate_group="a90" if a == 90 else None)
              for a in (0, 45, 90, 135, 180, -45, -90, -135)]
    goals += [goal(f"d3 jump{t:g}:{dx:+g}", ["--distance", "3", "--jump", f"{t:g}:{dx:g}"])
              for t, dx in ((1.0, 0.8), (1.0, -0.5), (2.0, 1.5))]
    for rate in (30, 120):
        goals += [goal("d3", ["--distance", "3"], rate, "d3"), goal("d6", ["--distance", "6"], rate, "d6"),
                  goal("a90", direction_args(90), rate, "a90")]
    return goals


def real_takes(mocap, quick):
    """Walks and reaches found under the mocap root: {name, kind, path, asf, skip_s}."""
    def found(pattern):
        return sorted(glob.glob(os.path.join(mocap, pattern)))
    walks = found("accad-female1/Female1_B03_Walk1.bvh") + found("accad-male1/Male1_B3_Walk.bvh")
    walks += found("cmu-daz/07_0*.bvh") + found("cmu-daz/08_0*.bvh")
    walks += found("cmu-daz/02_01.bvh") + found("cmu-daz/05_01.bvh")
    walks += found("accad-female1/Female1_B01_StandToWalk.bvh") + found("accad-female1/Female1_B02_WalkToStand.bvh")
    walks += found("accad-male1/Male1_B1_StandToWalk.bvh") + found("accad-male1/Male1_B2_WalkToStand.bvh")
    for n in range(9, 16):
        walks += found(f"accad-female1/Female1_B{n:02d}_WalkTurn*.bvh") + found(f"accad-male1/Male1_B{n}_*.bvh")
    reaches = [p for p in found("accad-*/*PickUpBox*.bvh") if "Run" not in os.path.basename(p)]
    hdm = found("hdm05-cut/*")
    hdm = [p for p in hdm if p.lower().endswith(".amc")
           and ("grabhighr" in p.lower() or "depositfloorr" in p.lower())]
    if quick:
        walks, reaches = walks[:3], reaches[:1] + hdm[:1] + hdm[-1:]
    else:
        reaches += hdm
    takes = []
    for kind, paths in (("walk", walks), ("reach", reaches)):
        for path in paths:
            asf = None
            if path.lower().endswith(".amc"):  # HDM_<actor>_....amc, the actor's skeleton HDM_<actor>.asf
                asf = os.path.join(os.path.dirname(path), "_".join(os.path.basename(path).split("_")[:2]) + ".asf")
            rel = os.path.relpath(path, mocap)
            takes.append({"name": os.path.splitext(rel)[0], "kind": kind, "path": path, "asf": asf,
                          "skip_s": CMU_BLEND_S if rel.startswith("cmu-daz") else 0.0})
    return takes


def slug(name):
    return "".join(c if c.isalnum() or c in ".-" else "_" for c in name)


def run(cmd):
    """Run prim; None when it worked, else the last line it said."""
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if proc.returncode == 0:
        return None
    lines = proc.stderr.strip().splitlines()
    return f"exit {proc.returncode}: {lines[-1] if lines else ''}"


def synth_walk(g, prim, model, workdir):
    base = os.path.join(workdir, "synth-" + slug(g["name"]))
    result = {"name": g["name"], "kind": "synth", "args": g["args"], "rate_group": g["rate_group"]}
    failure = run([prim, "synth", "--model", model, *g["args"], "--out", base + ".bvh", "--metrics", base + ".json"])
    if failure:
        return {**result, "failed": failure}
    with open(base + ".json") as f:
        metrics = json.load(f)
    reach_start = metrics.get("reach_start_frame")
    result["target"] = metrics["target"]
    result.update(measure(Motion(read_bvh(base + ".bvh")), floor=0.0, walk_end=reach_start,
                          reach_start=reach_start or 0, target=metrics["target"]))
    result.update({k: metrics.get(k) for k in ("reach_miss_m", "hand_error_m", "actions",
                                              "reach_start_frame", "reached_frame")})
    return result


def real_take(take, prim, workdir):
    out = os.path.join(workdir, "real-" + slug(take["name"]) + ".bvh")
    result = {"name": take["name"], "kind": take["kind"]}
    failure = run([prim, "convert", *(["--asf", take["asf"]] if take["asf"] else []), take["path"], out])
    if failure:
        return {**result, "failed": failure}
    bvh = read_bvh(out)
    bvh["frames"] = bvh["frames"][round(take["skip_s"] / bvh["frame_time"]):]
    result.update(measure(Motion(bvh), reach_start=0 if take["kind"] == "reach" else None))
    return result


def run_all(jobs, tasks):
    """Run (function, args) tasks in processes, in order of the list; progress to stderr."""
    results = [None] * len(tasks)
    with concurrent.futures.ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(fn, *args): i for i, (fn, args) in enumerate(tasks)}
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            i = futures[future]
            try:
                results[i] = future.result()
            except Exception as e:  # a take this script cannot read: keep it in the table
                fn, (item, *_) = tasks[i]
                results[i] = {"name": item["name"], "kind": "synth" if fn is synth_walk else item["kind"],
                              "failed": f"{type(e).__name__}: {e}"}
            r = results[i]
            print(f"[{done}/{len(tasks)}] {r['name']}: {'FAILED ' + r['failed'] if 'failed' in r else 'ok'}",
                  file=sys.stderr)
    return results


def stance_spreads(synth):
    """Per rate group, the largest distance between the final stances at 30, 60 and 120 Hz (m)."""
    groups = {}
    for r in synth:
        if r.get("rate_group") and "failed" not in r:
            groups.setdefault(r["rate_group"], []).append(r["final_stance"])
    return {name: max(math.dist(a, b) for a in s for b in s) for name, s in groups.items() if len(s) > 1}


# --- the report -----------------------------------------------------------------------------

def num(value, scale=1.0, digits=1):
    return "-" if value is None else f"{value * scale:.{digits}f}"


def span(cycles, key, scale=1.0, digits=2):
    values = [c[key] * scale for c in cycles]
    return "-" if not values else f"{min(values):.{digits}f}-{max(values):.{digits}f}"


def header(title):
    return (f"{title:<46}{'toe':>6}{'heel':>6}{'pen':>6}{'back':>10}{'acc':>6}{'turn':>6} {'(joint@frame)':<16}"
            f"{'knee':>5}{'palm':>6}{'hold':>6}{'miss':>6}{'exc':>6}  {'stride':<10}{'cadence':<10}\n"
            f"{'':<46}{'cm':>6}{'cm':>6}{'%':>6}{'m/s@frame':>10}{'m/s2':>6}{'rad':>6} {'/60 Hz frame':<16}"
            f"{'deg':>5}{'cm':>6}{'s':>6}{'cm':>6}{'m':>6}  {'m':<10}{'/min':<10}")


def table_line(r):
    if "failed" in r:
        return f"{r['name']:<46}FAILED {r['failed']}"
    back = num(r["backwards_m_s"], 1, 2) + (f"@{r['backwards_frame']}" if r["backwards_frame"] else "")
    turn = f"{r['bone_turn_joint']}@{r['bone_turn_frame']}" if r["bone_turn_joint"] else "-"
    line = (f"{r['name']:<46}{num(r['toe_slide_worst_m'], 100):>6}{num(r['heel_slide_worst_m'], 100):>6}"
            f"{num(r['penetration_fraction'], 100):>6}{back:>10}"
            f"{num(r['hips_accel_m_s2']):>6}{num(r['bone_turn_rad'], 1, 2):>6} {turn:<16}"
            f"{num(r['knee_flex_min_of_max_deg'], 1, 0):>5}{num(r.get('palm_min_m'), 100):>6}"
            f"{num(r.get('palm_hold_s'), 1, 2):>6}{num(r.get('reach_miss_m'), 100):>6}"
            f"{num(r['path_excess_m'], 1, 2):>6}"
            f"  {span(r['cycles'], 'stride_m'):<10}{span(r['cycles'], 'cadence_steps_min', 1, 0):<10}")
    notes = list(r["heel_notes"])
    if "floor_estimated" in r:
        floor = r["floor_estimated"]
        notes.insert(0, f"floor {floor['level_m'] * 100:+.1f} cm, tilt "
                        f"{math.hypot(floor['slope_x'], floor['slope_z']) * 100:.1f} cm/m")
    untouched = [p for p in FOOT_POINTS if not r["contacts"][p]]
    if untouched:
        notes.append("no contact: " + " ".join(untouched))
    return line + "; ".join(notes)


# (label, key, scale, digits, the worst is the largest)
SCALARS = [("toe slide in contact, worst (cm)", "toe_slide_worst_m", 100, 1, True),
           ("toe slide in contact, median (cm)", "toe_slide_median_m", 100, 1, True),
           ("heel slide in contact, worst (cm)", "heel_slide_worst_m", 100, 1, True),
           ("heel slide in contact, median (cm)", "heel_slide_median_m", 100, 1, True),
           ("heel slide strike->flat, worst (cm)", "strike_to_flat_worst_m", 100, 1, True),
           ("penetration (% frames)", "penetration_fraction", 100, 1, True),
           ("penetration, deepest (cm)", "penetration_deepest_m", 100, 1, True),
           ("hips backwards (m/s)", "backwards_m_s", 1, 2, True),
           ("hips acceleration at 30 Hz (m/s2)", "hips_accel_m_s2", 1, 1, True),
           ("largest bone turn (rad/60 Hz frame)", "bone_turn_rad", 1, 3, True),
           ("knee flexion, lesser knee's max (deg; least)", "knee_flex_min_of_max_deg", 1, 0, False),
           ("path excess (m)", "path_excess_m", 1, 2, True)]
REACH_SCALARS = [("elbow peak speed in the reach (rad/s)", "elbow_peak_rad_s", 1, 1, True),
                 ("wrist peak speed in the reach (rad/s)", "wrist_peak_rad_s", 1, 1, True)]
CYCLE_MEASURES = [("stride (m)", "stride_m", 1, 2), ("cadence (steps/min)", "cadence_steps_min", 1, 0),
                  ("arm swing (deg)", "arm_swing_deg", 1, 0), ("pelvis bob (cm)", "pelvis_bob_m", 100, 1)]


def worst_median(results, key, scale, digits, largest):
    values = [r[key] for r in results if "failed" not in r and r.get(key) is not None]
    if not values:
        return "-"
    worst = max(values) if largest else min(values)
    return f"{worst * scale:.{digits}f} / {median(values) * scale:.{digits}f}"


def pooled(results, key, scale, digits):
    values = [c[key] * scale for r in results if "failed" not in r for c in r["cycles"]]
    if not values:
        return "-"
    return "{:.{d}f} / {:.{d}f} / {:.{d}f}  (n {})".format(*(percentile(values, p) for p in (5, 50, 95)),
                                                          len(values), d=digits)


def summary(synth, walks, reaches):
    lines = [f"{'synth vs real':<48}{'synth':<28}real",
             f"{'per take: worst / median':<48}{'(' + str(len(synth)) + ' walks)':<28}"
             f"({len(walks)} walks; the reach speeds: {len(reaches)} reaches)"]
    for label, key, scale, digits, largest in SCALARS:
        lines.append(f"  {label:<46}{worst_median(synth, key, scale, digits, largest):<28}"
                     f"{worst_median(walks, key, scale, digits, largest)}")
    for label, key, scale, digits, largest in REACH_SCALARS:
        lines.append(f"  {label:<46}{worst_median(synth, key, scale, digits, largest):<28}"
                     f"{worst_median(reaches, key, scale, digits, largest)}")
    lines.append("per gait cycle, pooled: 5th / 50th / 95th percentile")
    for label, key, scale, digits in CYCLE_MEASURES:
        lines.append(f"  {label:<46}{pooled(synth, key, scale, digits):<28}{pooled(walks, key, scale, digits)}")
    return "\n".join(lines)


def report(synth, real, spreads):
    if synth:
        print(header("walk"))
        for r in synth:
            print(table_line(r))
        print()
        if spreads:
            print("final stance spread across 30/60/120 Hz: " +
                  ", ".join(f"{name} {d * 100:.1f} cm" for name, d in spreads.items()))
        stances = [r for r in synth if "stance_to_target_m" in r]
        if stances:
            print("final stance (hips) to target, horizontal: " +
                  ", ".join(f"{r['name']} {r['stance_to_target_m']:.2f} m" for r in stances))
        print()
    if real:
        print(header("real take"))
        for r in real:
            print(table_line(r))
        print()
    ok = [r for r in real if "failed" not in r]
    print(summary([r for r in synth if "failed" not in r], [r for r in ok if r["kind"] == "walk"],
                  [r for r in ok if r["kind"] == "reach"]))


class Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"motion-quality: {message}\n")


def main():
    parser = Parser(description="Motion quality of prim synth against real motion capture.")
    parser.add_argument("--prim", default=os.path.join(REPO, "build", "tools", "prim"))
    parser.add_argument("--model", default=os.path.join(REPO, "models", "default.json"))
    parser.add_argument("--mocap", default=os.environ.get("PRIM_MOCAP") or
                        os.path.normpath(os.path.join(REPO, "..", "shared", "mocap")))
    parser.add_argument("--quick", action="store_true", help="a handful of goals and takes")
    parser.add_argument("--json", metavar="OUT", help="write every per-take figure as JSON")
    parser.add_argument("--only", choices=("synth", "real"))
    parser.add_argument("--jobs", type=int, default=2, help="prim runs in parallel (default 2)")
    parser.add_argument("--workdir", help="keep the BVH and metrics here (default: a temporary folder)")
    args = parser.parse_args()
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    if not (os.path.isfile(args.prim) and os.access(args.prim, os.X_OK)):
        print(f"motion-quality: no prim binary at {args.prim}", file=sys.stderr)
        return 2
    if args.only != "real" and not os.path.isfile(args.model):
        print(f"motion-quality: no model at {args.model}", file=sys.stderr)
        return 2
    if args.only == "real" and not os.path.isdir(args.mocap):
        print(f"motion-quality: no mocap folder at {args.mocap}", file=sys.stderr)
        return 2
    prim, model = os.path.abspath(args.prim), os.path.abspath(args.model)
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="motion-quality-") as tmp:
        workdir = args.workdir or tmp
        os.makedirs(workdir, exist_ok=True)
        tasks = []
        if args.only != "real":
            tasks += [(synth_walk, (g, prim, model, workdir)) for g in synth_goals(args.quick)]
        if args.only != "synth":
            if os.path.isdir(args.mocap):
                tasks += [(real_take, (t, prim, workdir)) for t in real_takes(args.mocap, args.quick)]
            else:
                print(f"motion-quality: no mocap folder at {args.mocap}, real takes skipped", file=sys.stderr)
        results = run_all(args.jobs, tasks)
    synth = [r for r in results if r["kind"] == "synth"]
    real = [r for r in results if r["kind"] != "synth"]
    spreads = stance_spreads(synth)
    report(synth, real, spreads)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"prim": prim, "model": model, "mocap": args.mocap, "synth": synth, "real": real,
                       "stance_spread_across_rates_m": spreads}, f, indent=1)
    print(f"motion-quality: {len(results)} takes in {time.monotonic() - started:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
