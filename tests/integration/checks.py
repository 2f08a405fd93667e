# SPDX-License-Identifier: MIT
"""What the Python integration tests share: checks that are counted, not raised, so that one
run reports every failure, and the run's verdict on them; and a free loopback port for a primd
of their own."""
import socket

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what, flush=True)
    return ok


def verdict():
    """The exit status of the run: 1 after saying how many checks failed, else 0."""
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
