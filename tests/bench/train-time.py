#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""How long training the default model takes: a benchmark.

Usage: python3 tests/bench/train-time.py [--prim PRIM] [--baseline PRIM] [--runs N]
           [--mocap DIR] [--expect MODEL] [--stages] [--workdir DIR]

Runs the command models/default.json is made with, from the checkout's root,
  prim train --data MOCAP/accad-female1 --data MOCAP/accad-male1 --data MOCAP/cmu-daz --out F
(MOCAP as typed, default ../shared/mocap, since the model's provenance records the arguments)
--runs times (default 3) and prints each run's wall, user and system seconds (the child's own
CPU time, from wait4) and then the median and the best of each. With --baseline a second prim
runs alternately with the first (baseline, prim, baseline, ...), so that both see the same load
on a shared machine, and both are summarized. Every output file is compared byte for byte with
the first run's (the same command must give the same model, and a faster build the same model
as its baseline) and with --expect when given (e.g. models/default.json); a difference is
reported and makes the exit status 1. --stages prints, for the first run of each prim, the wall
times of the first and the last progress line of each stage (a job's line comes when it starts
or, for cross-validation, when it ends). It does not judge the times: exit 0 when every output
matched.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
FOLDERS = ["accad-female1", "accad-male1", "cmu-daz"]


def stage_of(line):
    """The stage a progress line belongs to: its words before the counter."""
    words = line.split()
    if len(words) < 3 or words[0] != "prim:" or words[1] != "train:":
        return None
    stage = []
    for w in words[2:]:
        if "/" in w and w.split("/")[0].isdigit():
            break
        stage.append(w)
    name = " ".join(stage)
    if name == "cross-validation":
        # The Fig. 4 curves report "cross-validation N/M Fig. 4 curves, ..."
        name = "cross-validation, Fig. 4 curves"
    return name or None


def run_once(prim, mocap, out, want_stages):
    cmd = [prim, "train"]
    for f in FOLDERS:
        cmd += ["--data", os.path.join(mocap, f)]
    cmd += ["--out", os.path.abspath(out)]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=ROOT)
    stages = []  # [name, first line at, last line at]
    for raw in proc.stderr:
        line = raw.decode(errors="replace").rstrip("\n")
        name = stage_of(line)
        now = time.monotonic() - t0
        if want_stages and name and (not stages or stages[-1][0] != name):
            stages.append([name, now, now])
        elif want_stages and name:
            stages[-1][2] = now
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.monotonic() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        sys.exit("train-time: %s exited with %d" % (prim, proc.returncode))
    return wall, ru.ru_utime, ru.ru_stime, stages


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--prim", default=os.path.join(ROOT, "build", "tools", "prim"))
    ap.add_argument("--baseline", help="another prim binary, run alternately with --prim")
    ap.add_argument("--runs", type=int, default=3)
    # Relative to the checkout, as the model's provenance records it.
    ap.add_argument("--mocap", default=os.path.join("..", "shared", "mocap"))
    ap.add_argument("--expect", help="a model file every output must equal")
    ap.add_argument("--stages", action="store_true")
    ap.add_argument("--workdir")
    args = ap.parse_args()
    if args.expect:
        args.expect = os.path.abspath(args.expect)
    prims = [("prim", os.path.abspath(args.prim))]
    if args.baseline:
        prims.insert(0, ("baseline", os.path.abspath(args.baseline)))
    for _, p in prims:
        if not os.access(p, os.X_OK):
            print("train-time: %s: no such program" % p, file=sys.stderr)
            return 2
    workdir = args.workdir or tempfile.mkdtemp(prefix="train-time-")
    os.makedirs(workdir, exist_ok=True)
    times = {label: [] for label, _ in prims}
    first = None
    bad = 0
    for r in range(args.runs):
        for label, prim in prims:
            out = os.path.join(workdir, "%s-%d.json" % (label, r))
            wall, user, sys_s, stages = run_once(prim, args.mocap, out, args.stages and r == 0)
            times[label].append((wall, user, sys_s))
            print("%-8s run %d: %6.1f s wall, %6.1f s user, %5.1f s sys, %6.1f s CPU"
                  % (label, r + 1, wall, user, sys_s, user + sys_s), flush=True)
            for name, at, last in stages:
                print("           %6.1f s .. %6.1f s  %s" % (at, last, name))
            if first is None:
                first = out
            elif not same_bytes(first, out):
                print("train-time: %s differs from %s" % (out, first))
                bad += 1
            if args.expect and not same_bytes(args.expect, out):
                print("train-time: %s differs from %s" % (out, args.expect))
                bad += 1
    for label, _ in prims:
        t = times[label]
        cols = list(zip(*t))
        cpu = [u + s for _, u, s in t]
        print("%-8s median %6.1f s wall, %6.1f s CPU; best %6.1f s wall, %6.1f s CPU (%d runs)"
              % (label, statistics.median(cols[0]), statistics.median(cpu), min(cols[0]),
                 min(cpu), len(t)))
    print("outputs: %s" % ("all identical" if bad == 0 else "%d differ" % bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
