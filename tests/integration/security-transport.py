#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""What primd promises a network it is put on, tried against a real primd on loopback ports.

Usage: security-transport.py PRIMD SOURCE_ROOT OUT_DIR

Checks that a FIFO or a device as the model neither hangs the start nor a reload.
"""
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

from checks import check, failures, free_port

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")


class Daemon:
    def __init__(self, name, *extra, bind="127.0.0.1", host="127.0.0.1", wait=True):
        self.http = free_port()
        self.ws = free_port()
        self.host = host
        os.makedirs(OUT, exist_ok=True)
        self.log_path = os.path.join(OUT, name + ".log")
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen(
            [PRIMD, "--bind", bind, "--http-port", str(self.http), "--ws-port", str(self.ws),
             *extra],
            stdout=self.log, stderr=subprocess.STDOUT)
        if not wait:
            return
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                self.get("/healthz")
                return
            except (OSError, urllib.error.URLError):
                if self.proc.poll() is not None:
                    break
                time.sleep(0.1)
        raise RuntimeError(f"primd did not come up; log {self.log_path}:\n" + self.text())

    def netloc(self, port):
        return f"[{self.host}]:{port}" if ":" in self.host else f"{self.host}:{port}"

    def url(self):
        return f"ws://{self.netloc(self.ws)}/v1/stream"

    def get(self, path, headers=None, timeout=5):
        req = urllib.request.Request(f"http://{self.netloc(self.http)}{path}",
                                     headers=headers or {})
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.read().decode()

    def text(self):
        self.log.flush()
        return open(self.log_path).read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                return self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                return None
        return self.proc.returncode


def test_model_not_a_file():
    os.makedirs(OUT, exist_ok=True)
    fifo = os.path.join(OUT, "model.fifo")
    if os.path.exists(fifo):
        os.unlink(fifo)
    os.mkfifo(fifo)
    for path in (fifo, "/dev/zero"):
        start = time.time()
        try:
            r = subprocess.run([PRIMD, "--model", path, "--http-port", str(free_port()),
                                "--ws-port", str(free_port())],
                               capture_output=True, text=True, timeout=10)
            check(r.returncode != 0 and "not a regular file" in r.stderr,
                  f"--model {path}: refused at start: {r.returncode} {r.stderr!r}")
        except subprocess.TimeoutExpired:
            check(False, f"--model {path}: the start hangs")
        print(f"model {path}: refused in {time.time() - start:.2f} s")
    # A reload after the file was replaced by a FIFO keeps the old model, and SIGTERM works.
    model = os.path.join(OUT, "model.json")
    if os.path.exists(model):
        os.unlink(model)  # the FIFO of an earlier run
    shutil.copyfile(MODEL, model)
    d = Daemon("model-fifo", "--model", model)
    try:
        os.unlink(model)
        os.mkfifo(model)
        d.proc.send_signal(signal.SIGHUP)
        deadline = time.time() + 5
        while "not a regular file" not in d.text() and time.time() < deadline:
            time.sleep(0.05)
        check("keeping the model" in d.text(), "a FIFO at reload keeps the old model")
        check(d.get("/healthz")[0] == 200, "still serving after a reload of a FIFO")
    finally:
        check(d.stop() == 0, "SIGTERM after a reload of a FIFO drains")


def main():
    test_model_not_a_file()
    if failures:
        print(f"{len(failures)} failures")
        sys.exit(1)


if __name__ == "__main__":
    main()
