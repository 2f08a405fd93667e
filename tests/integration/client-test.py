#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""libprim-client (clients/c) against a real primd on 127.0.0.1 with ephemeral ports.

Usage: client-test.py TEST_CLIENT PRIMD OUT_DIR

Runs test-client.c's cases, each a process of its own: a walk in JSON frames, in binary
version 2 and in binary version 1 (spawn, goal, frames, stop, despawn, bye), a second viewer
joining the session, the server's and the library's errors, a port nothing listens on, and a
primd that wants a token.
"""
import subprocess
import sys

from checks import check, free_port, verdict
from daemon import Daemon

TEST_CLIENT, PRIMD, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
HOST = "127.0.0.1"
TOKEN = "c-client-token"


def run(what, *args):
    proc = subprocess.run([TEST_CLIENT, *args], capture_output=True, text=True, timeout=60)
    print(f"{what}:\n{proc.stderr.rstrip()}")
    check(proc.returncode == 0, f"{what}: test-client exits 0 (got {proc.returncode})")


def main():
    with Daemon(PRIMD, OUT, "client") as d:
        for how in ("json", "binary", "binary1"):
            run(f"walk, {how} frames", "walk", how, HOST, str(d.ws))
        run("a viewer joining the session", "join", HOST, str(d.ws))
        run("errors", "errors", HOST, str(d.ws))
    run("nothing listening", "refused", HOST, str(free_port()))
    d = Daemon(PRIMD, OUT, "client-token", "--token", TOKEN, "--token-backoff", "0")
    try:
        run("a token", "token", HOST, str(d.ws), TOKEN)
    finally:
        d.stop()
    return verdict()


if __name__ == "__main__":
    sys.exit(main())
