#!/bin/sh
# SPDX-License-Identifier: MIT
#
# prim synth with the shipped model walks to targets 0.8 to 8 m ahead and reaches them: each
# run ends in a reach from the agent's stance with the palm on the target, feet planted, no
# joint faster than a person's; farther goals take no fewer actions; a target moved while
# walking adds steps; the posture at the reach's start depends on the step before it (the
# paper's Fig. 9). The metrics are measured by prim synth from the frames it wrote.
# Prints a table of every run's figures. Usage: synth.sh PRIM SOURCE_ROOT OUT_DIR
set -eu
prim=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
root=$(cd "$2" && pwd)
out=$(cd "$3" && pwd)/synth
model=$root/models/default.json
mkdir -p "$out"

failed=0
run() { # NAME ARGS...: one synth run, its log kept beside the outputs
  name=$1
  shift
  if ! "$prim" synth --model "$model" "$@" --out "$out/$name.bvh" --metrics "$out/$name.json" \
    2>"$out/$name.log"; then
    echo "FAIL: prim synth $* (log $out/$name.log):" >&2
    tail -n 3 "$out/$name.log" >&2
    rm -f "$out/$name.json"
    failed=1
  fi
}

distances="0.8 1.0 1.15 1.5 2.0 2.5 3.0 4.0 5.0 6.0 8.0"
for d in $distances; do
  run "d$d" --distance "$d"
done
run jump --distance 3 --jump 1.5:1.0

python3 - "$model" "$out" $distances <<'EOF' || failed=1
import json, math, os, sys

model_path, out, distances = sys.argv[1], sys.argv[2], sys.argv[3:]
model = json.load(open(model_path))
step_len = model["actions"]["step"]["length_m"]
step_dur = model["actions"]["step"]["duration_s"]

# Bounds. Joint speed: the fastest joints of walking and reaching (knee swing, elbow of a
# quick reach) peak near 7 to 10 rad/s; 20 rad/s, at 60 Hz a 19 degree turn in one frame,
# is a pop, not a movement. Durations are measured in whole frames: one frame of slack.
STANCE_TOL_M = 0.03
NEAR_M, HOLD_M = 1.0, 0.1
HAND_TOL_M = 0.03
ACCEL_M_S2 = 40.0  # the hips sampled at 30 Hz; the real walks reach 5-36 m/s^2
SKATE_M = 0.01  # a heel or toe on the floor slides less than this (the data's heel, not the ankle)
PENETRATION_M = 0.005
SPEED_RAD_S = 20.0
ADAPT_DIFF_M = 0.10
POSTURE_DEG = 2.0
SAME_DISTANCE_M = 0.03

failures = []
def check(ok, what):
    if not ok:
        failures.append(what)

def load(name):
    path = os.path.join(out, name + ".json")
    if not os.path.exists(path):
        failures.append(f"{name}: no metrics (the run failed)")
        return None
    return json.load(open(path))

def bounds(name, m):
    """The bounds every walk-and-reach must meet; returns the row of the table."""
    acts = m["actions"]
    check(acts and acts[-1] == "reach", f"{name}: ends in {acts[-1] if acts else 'nothing'}, not a reach")
    fd, stance = m["final_distance_m"], m["stance_m"]
    if fd is None:
        failures.append(f"{name}: no reach frame to measure from")
        fd = float("nan")
    # Nearer than the shortest adaptive step and the stance, the hips hold back the rest.
    near = m.get("target", [0, 0, 99])[2] < NEAR_M if name.startswith("d") else False
    check(-(HOLD_M if near else 0.0) - STANCE_TOL_M < fd - stance < STANCE_TOL_M,
          f"{name}: final distance {fd:.3f} m, stance {stance:.3f} m: off by {fd - stance:+.3f}")
    he = m["hand_error_m"] if m["hand_error_m"] is not None else float("nan")
    check(he < HAND_TOL_M, f"{name}: hand error {he:.3f} m >= {HAND_TOL_M}")
    check(m["foot_skate_m"] < SKATE_M, f"{name}: foot skate {m['foot_skate_m']:.3f} m >= {SKATE_M}")
    check(m["floor_penetration_m"] < PENETRATION_M,
          f"{name}: floor penetration {m['floor_penetration_m']:.4f} m >= {PENETRATION_M}")
    c = m["contact_frames"]
    check(m["hips_accel_m_s2"] < ACCEL_M_S2,
          f"{name}: hips accelerate at {m['hips_accel_m_s2']:.1f} m/s^2 (at 30 Hz) >= {ACCEL_M_S2}")
    check(min(c.values()) > 0,
          f"{name}: a heel or toe never touches the floor (contact frames {c}): foot skate means little")
    check(m["max_joint_speed_rad_s"] < SPEED_RAD_S,
          f"{name}: {m['max_joint_step_joint']} turns at {m['max_joint_speed_rad_s']:.1f} rad/s "
          f"(frame {m['max_joint_step_frame']}) >= {SPEED_RAD_S}")
    slack = 1.0 / m["rate_hz"] + 1e-9
    for i, (l, d) in enumerate(zip(m["step_lengths_m"], m["durations_s"])):
        if acts[i] != "step":
            continue
        check(step_len[0] <= l <= step_len[1],
              f"{name}: step {i} is {l:.3f} m long, data {step_len[0]:.3f}..{step_len[1]:.3f}")
        check(step_dur[0] - slack <= d <= step_dur[1] + slack,
              f"{name}: step {i} takes {d:.3f} s, data {step_dur[0]:.3f}..{step_dur[1]:.3f}")
    return m

def row(name, m):
    short = {"start": "s", "step": "S", "adapt": "A", "reach": "r", "stop": "x"}
    seq = "".join(short.get(a, "?") for a in m["actions"])
    pl = " ".join(f"{p['length_m']:.2f}" for p in m["planned"])
    ms = " ".join(f"{l:.2f}" for l in m["step_lengths_m"])
    num = lambda v, f: "-" if v is None else format(v, f)
    return (f"{name:>6} {len(m['actions']):>2} {seq:<16} {pl:<36} {ms:<31} "
            f"{num(m['final_distance_m'], '.3f'):>6} {num(m['hand_error_m'], '.3f'):>6} "
            f"{num(m['reach_miss_m'], '.3f'):>6} {m['foot_skate_m']:>6.3f} "
            f"{m['floor_penetration_m']:>6.4f} {m['max_joint_speed_rad_s']:>5.1f} "
            f"{m['max_joint_step_joint']:<10} {m['frames']:>5}")

runs = {}
for d in distances:
    m = load("d" + d)
    if m is not None:
        runs[d] = bounds("d" + d, m)
jump = load("jump")
if jump is not None:
    bounds("jump", jump)

# Farther goals take no fewer actions.
prev = None
for d in distances:
    if d in runs:
        n = len(runs[d]["actions"])
        if prev is not None:
            check(n >= prev[1], f"d{d}: {n} actions, fewer than the {prev[1]} of d{prev[0]}")
        prev = (d, n)

# The moved target inserts steps.
if jump is not None and "3.0" in runs:
    check(len(jump["actions"]) > len(runs["3.0"]["actions"]),
          f"jump: {len(jump['actions'])} actions, not more than the {len(runs['3.0']['actions'])} without the jump")

# Predictive posture (Fig. 9): two runs with the same actions, reaching from the same
# distance, whose steps before the reach differ by 10 cm or more, start the reach in
# postures that differ by more than POSTURE_DEG in some joint.
def before_reach(m):
    """The planned length of the action before the reach."""
    p = m["planned"]
    i = max(k for k, a in enumerate(p) if a["type"] == "reach") if any(a["type"] == "reach" for a in p) else len(p)
    return p[i - 1]["length_m"] if i > 0 else None

def angle_deg(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b))) / math.sqrt(sum(x * x for x in a) * sum(y * y for y in b))
    return math.degrees(2.0 * math.acos(min(1.0, dot)))

pair = None
names = [d for d in distances if d in runs and float(d) >= NEAR_M]  # the near hold back
for i, a in enumerate(names):
    for b in names[i + 1:]:
        ma, mb = runs[a], runs[b]
        la, lb = before_reach(ma), before_reach(mb)
        if ma["actions"] == mb["actions"] and la is not None and lb is not None \
                and abs(la - lb) >= ADAPT_DIFF_M and ma["reach_start_rot"] and mb["reach_start_rot"]:
            pair = (a, b, la, lb)
            break
    if pair:
        break
predictive = None
if pair is None:
    failures.append("predictive: no two runs with the same actions whose steps before the reach "
                    f"are planned {ADAPT_DIFF_M} m or more apart")
else:
    a, b, la, lb = pair
    ma, mb = runs[a], runs[b]
    angles = [angle_deg(qa, qb) for qa, qb in zip(ma["reach_start_rot"], mb["reach_start_rot"])]
    joints = ["hips", "spine", "chest", "neck", "head", "l_shoulder", "l_elbow", "l_wrist",
              "r_shoulder", "r_elbow", "r_wrist", "l_hip", "l_knee", "l_ankle", "r_hip",
              "r_knee", "r_ankle"]
    worst = max(range(len(angles)), key=lambda j: angles[j])
    # Outside the hips (heading) and the right arm (corrected towards the target in the reach).
    rest = [j for j in range(1, len(angles)) if joints[j] not in ("r_shoulder", "r_elbow", "r_wrist")]
    body = max(rest, key=lambda j: angles[j])
    dfinal = abs(ma["final_distance_m"] - mb["final_distance_m"])
    predictive = (a, b, la, lb, ma["step_lengths_m"][-1], mb["step_lengths_m"][-1],
                  angles[worst], joints[worst], angles[body], joints[body], dfinal)
    check(angles[worst] > POSTURE_DEG,
          f"predictive: d{a} and d{b} start the reach within {angles[worst]:.2f} deg in every joint "
          f"(<= {POSTURE_DEG})")
    check(dfinal < SAME_DISTANCE_M,
          f"predictive: d{a} and d{b} reach from {dfinal:.3f} m apart (>= {SAME_DISTANCE_M})")

print(f"model {model_path}: comfort {model['comfort_m']:.3f} m, steps {step_len[0]:.3f}..{step_len[1]:.3f} m "
      f"in {step_dur[0]:.3f}..{step_dur[1]:.3f} s")
print("actions: s start, S step, A adapt, r reach, x stop; lengths in m, speed in rad/s")
print(f"{'run':>6} {'n':>2} {'actions':<16} {'planned lengths':<36} {'measured lengths':<31} "
      f"{'final':>6} {'hand':>6} {'miss':>6} {'skate':>6} {'floor':>6} {'speed':>5} {'at':<10} {'frames':>5}")
for d in distances:
    if d in runs:
        print(row("d" + d, runs[d]))
if jump is not None:
    print(row("jump", jump))
if predictive:
    a, b, la, lb, ma, mb, w, wj, bd, bj, df = predictive
    print(f"predictive: d{a} vs d{b}: step before the reach planned {la:.3f} / {lb:.3f} m, "
          f"measured {ma:.3f} / {mb:.3f} m; reach-start posture differs by {w:.2f} deg ({wj}), "
          f"{bd:.2f} deg outside the hips and the right arm ({bj}); final distances {df * 100:.1f} cm apart")
for f in failures:
    print("FAIL: " + f)
sys.exit(1 if failures else 0)
EOF
exit $failed
