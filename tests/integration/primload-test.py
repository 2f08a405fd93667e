#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""primload against a real primd on 127.0.0.1 with ephemeral ports.

Usage: primload-test.py PRIMD PRIMLOAD OUT_DIR

A short run in each frame format must deliver the frames due, in order, none malformed and
none missed but those primd says it skipped (a stall of the host's, now and then), with goals
sent and no error; a primd that pings after a second of silence must get its pongs (or
it hangs up); a primd that refuses the handshake (an Origin not allowed), a session
or a connection (over its limits per address) must make primload exit 1 saying why.
"""
import json
import os
import signal
import subprocess
import sys
import time
import urllib.request

from checks import check, free_port, verdict

PRIMD, PRIMLOAD, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
SECONDS = 2


def start_primd(name, *extra):
    http, ws = free_port(), free_port()
    os.makedirs(OUT, exist_ok=True)
    log = open(os.path.join(OUT, name + ".log"), "w")
    proc = subprocess.Popen([PRIMD, "--http-port", str(http), "--ws-port", str(ws), *extra],
                            stdout=log, stderr=subprocess.STDOUT)
    deadline = time.time() + 20
    while time.time() < deadline:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{http}/healthz", timeout=2).read()
            return proc, f"ws://127.0.0.1:{ws}/v1/stream", http
        except OSError:
            if proc.poll() is not None:
                break
            time.sleep(0.1)
    raise RuntimeError(f"primd did not come up; see {log.name}")


def stop_primd(proc):
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=10)


def missed_by_primd(http):
    """The seqs primd skipped in what it sent its viewers (primd_frames_dropped_total: frames
    dropped for newer ones, and ticks skipped)."""
    text = urllib.request.urlopen(f"http://127.0.0.1:{http}/metrics", timeout=5).read().decode()
    for line in text.splitlines():
        if line.startswith("primd_frames_dropped_total "):
            return int(line.split()[1])
    raise RuntimeError("no primd_frames_dropped_total in /metrics")


def primload(url, *extra, seconds=SECONDS):
    return subprocess.run([PRIMLOAD, "--url", url, "--seconds", str(seconds), "--seed", "3",
                           *extra], capture_output=True, text=True, timeout=60)


def test_runs(url, http):
    for fmt in ("binary", "json"):
        missed_before = missed_by_primd(http)
        run = primload(url, "--sessions", "3", "--agents", "4", "--format", fmt)
        missed = missed_by_primd(http) - missed_before
        if not check(run.returncode == 0, f"{fmt}: primload exits 0 (got {run.returncode}: "
                     f"{run.stderr.strip()[-300:]})"):
            continue
        r = json.loads(run.stdout)
        due = r["expected_frames_per_s"] * r["measured_s"]
        print(f"{fmt}: {r['frames_received']} frames of {due:.0f} due, gaps {r['gaps']} "
              f"(primd dropped or skipped {missed}), "
              f"p99 {r['interval_ms']['p99']} ms, goals {r['goals_sent']}")
        check(r["expected_frames_per_s"] == 180, f"{fmt}: 3 sessions at 60 Hz are due")
        check(r["frames_received"] >= 0.95 * due, f"{fmt}: the frames due arrive")
        # A gap primd did not cause (a frame it dropped, a tick it skipped: a stall of the
        # host's, now and then) would be primload losing count of the stream.
        check(r["gaps"] <= missed and r["stale_frames"] == 0,
              f"{fmt}: frames in order, none missed but those primd says it dropped or skipped "
              f"({r['gaps']} gaps, primd {missed})")
        check(r["bad_frames"] == 0, f"{fmt}: no frame is malformed")
        check(r["goals_sent"] >= 12 and r["spawns_sent"] == 12, f"{fmt}: agents spawned, walking")
        check(r["errors"] == {} and r["connections_lost"] == 0, f"{fmt}: no error, none lost")
        check(0 < r["interval_ms"]["p50"] < 25, f"{fmt}: frames come about every 16.7 ms")


def test_pongs():
    proc, url, _ = start_primd("primload-ping", "--ping-after", "1", "--hangup-after", "2")
    try:
        # One agent walking 2 to 8 m: its connection is silent for seconds between goals.
        run = primload(url, "--sessions", "1", "--agents", "1", seconds=5)
        if check(run.returncode == 0, f"pinged: primload exits 0 (got {run.returncode})"):
            r = json.loads(run.stdout)
            check(r["connections_lost"] == 0 and r["gaps"] == 0,
                  f"pinged after 1 s of silence, hung up after 2: the connection stays: {r}")
    finally:
        stop_primd(proc)


def expect_refused(what, primd_flags, sessions, says):
    """primload against a primd started with primd_flags: exit 1, and stderr that says `says`."""
    proc, url, _ = start_primd("primload-" + primd_flags[0].lstrip("-"), *primd_flags)
    try:
        run = primload(url, "--sessions", str(sessions), "--agents", "1")
        check(run.returncode == 1, f"{what}: exit 1 (got {run.returncode})")
        check(says in run.stderr, f"{what}: says \"{says}\": {run.stderr.strip()[-300:]}")
    finally:
        stop_primd(proc)


def test_refusals():
    expect_refused("an Origin not allowed", ["--origin", "http://example.org"], 1,
                   "refused the handshake: HTTP/1.0 403")
    expect_refused("over the sessions per address", ["--max-sessions-per-ip", "2"], 3,
                   "--max-sessions-per-ip")
    expect_refused("over the connections per address", ["--max-connections-per-ip", "2"], 3,
                   "refused the handshake: HTTP/1.1 429")


def main():
    proc, url, http = start_primd("primload")
    try:
        test_runs(url, http)
    finally:
        stop_primd(proc)
    test_pongs()
    test_refusals()
    return verdict()


if __name__ == "__main__":
    sys.exit(main())
