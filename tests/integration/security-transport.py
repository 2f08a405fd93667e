#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""What primd promises a network it is put on, tried against a real primd on loopback ports.

Usage: security-transport.py PRIMD SOURCE_ROOT OUT_DIR

Checks that a bind is honoured exactly (--bind ::1 listens on no IPv4 address, on either port);
that a port primd cannot listen on stops it at start with an error; that a FIFO or a device as
the model neither hangs the start nor a reload; and the Origin and Host checks (the default
allow-list, --origin '*', a foreign Host refused on both ports); and that HTTP answers a health
check under a crowd of half-sent requests, whose heads are cut off after 5 s; and that a ping
flood is charged to its connection's budget, closing it, so a watching viewer loses nothing;
that WebSocket connections are counted against their address before the handshake; and that a
client's errors and libwebsockets' own lines reach the log through primd's logger, rate-limited;
that a handshake's head too big is answered 431 (one overdue 408, one over the address's share
429, one from a foreign Host or Origin 403); and that an unmasked frame closes with 1002.
"""
import asyncio
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import websockets

from checks import check, failures, free_port
from daemon import Daemon

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")


def start_primd(name, *extra, **kw):
    return Daemon(PRIMD, OUT, name, *extra, **kw)


def refused(address, port):
    """Whether a TCP connect to address:port is refused (nothing listens there)."""
    try:
        with socket.create_connection((address, port), timeout=2):
            return False
    except ConnectionRefusedError:
        return True
    except OSError:
        return False


def test_bind_v6():
    with start_primd("bind-v6", "--model", MODEL, bind="::1", host="::1") as d:
        for name, port in (("HTTP", d.http), ("WebSocket", d.ws)):
            check(refused("127.0.0.1", port), f"--bind ::1: no IPv4 listener on the {name} port")
            check(not refused("::1", port), f"--bind ::1: the {name} port is on ::1")

        async def hello():
            async with websockets.connect(d.url(), subprotocols=["prim.v1"]) as c:
                await c.send('{"type": "hello"}')
                return await asyncio.wait_for(c.recv(), 5)
        try:
            said = asyncio.run(hello())
        except (OSError, websockets.WebSocketException) as e:
            said = repr(e)
        check('"welcome"' in said, f"--bind ::1: a hello over IPv6 is welcomed: {said[:60]}")
        check(d.get("/healthz")[0] == 200, "--bind ::1: /healthz over IPv6")
        check("ws://[::1]:" in d.text(), "the serving line writes an IPv6 address in brackets")
    with start_primd("bind-v4", "--model", MODEL) as d:
        for name, port in (("HTTP", d.http), ("WebSocket", d.ws)):
            check(refused("127.0.0.2", port), f"--bind 127.0.0.1: not on 127.0.0.2 ({name})")
            check(refused("::1", port), f"--bind 127.0.0.1: not on ::1 ({name})")
    print("bind: ::1 and 127.0.0.1 listen only where told, both ports")


def test_bind_failure():
    for which in ("ws", "http"):
        taken = socket.socket()
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        other = free_port()
        ports = (["--ws-port", str(port), "--http-port", str(other)] if which == "ws"
                 else ["--ws-port", str(other), "--http-port", str(port)])
        start = time.time()
        r = subprocess.run([PRIMD, "--bind", "127.0.0.1", "--model", MODEL, *ports],
                           capture_output=True, text=True, timeout=20)
        taken.close()
        check(r.returncode != 0 and "cannot listen" in r.stderr and str(port) in r.stderr
              and "serving" not in r.stderr,
              f"a {which} port in use stops primd at start: {r.returncode} {r.stderr!r}")
        print(f"bind failure ({which}): exit {r.returncode} after {time.time() - start:.2f} s: "
              f"{r.stderr.strip().splitlines()[-1]}")
    # An address this machine does not have (TEST-NET-1), the WebSocket port alone.
    try:
        r = subprocess.run([PRIMD, "--bind", "192.0.2.1", "--model", MODEL, "--http-port", "0",
                            "--ws-port", str(free_port())], capture_output=True, text=True,
                           timeout=10)
        said = r.stderr.strip().splitlines()[-1]
        check(r.returncode != 0 and "cannot listen on 192.0.2.1" in said,
              f"a bind to an address not here stops primd: {r.returncode} {said!r}")
    except subprocess.TimeoutExpired:
        check(False, "a bind to an address not here stops primd: it serves with no listener")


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
    with start_primd("model-fifo", "--model", model) as d:
        os.unlink(model)
        os.mkfifo(model)
        d.proc.send_signal(signal.SIGHUP)
        deadline = time.time() + 5
        while "not a regular file" not in d.text() and time.time() < deadline:
            time.sleep(0.05)
        check("keeping the model" in d.text(), "a FIFO at reload keeps the old model")
        check(d.get("/healthz")[0] == 200, "still serving after a reload of a FIFO")


def handshake(port, path="/v1/stream", host=None, origin=None, extra=b"", address="127.0.0.1",
              source=None):
    """A WebSocket handshake by hand; returns the socket and the response's head."""
    s = socket.create_connection((address, port), timeout=5,
                                 source_address=(source, 0) if source else None)
    head = (f"GET {path} HTTP/1.1\r\nHost: {host or f'127.0.0.1:{port}'}\r\n"
            "Upgrade: websocket\r\nConnection: Upgrade\r\n"
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
            "Sec-WebSocket-Protocol: prim.v1\r\n").encode()
    if origin:
        head += f"Origin: {origin}\r\n".encode()
    s.sendall(head + extra + b"\r\n")
    got = b""
    try:
        while b"\r\n\r\n" not in got:
            more = s.recv(4096)
            if not more:
                break
            got += more
    except OSError:
        pass
    return s, got


def status(head):
    """The status code of a response head, or None for none (a bare close)."""
    parts = head.split(b" ", 2)
    return int(parts[1]) if len(parts) > 1 and parts[0].startswith(b"HTTP/") else None


def http_status(d, path, host):
    try:
        return d.get(path, headers={"Host": host})[0]
    except urllib.error.HTTPError as e:
        return e.code


def test_origin_and_host():
    with start_primd("origin-default", "--model", MODEL) as d:
        own = f"http://127.0.0.1:{d.http}"
        for origin, want in ((own, 101), (f"http://localhost:{d.http}", 101),
                             (f"http://[::1]:{d.http}", 101), (None, 101),
                             ("http://evil.example", 403), (f"http://127.0.0.1:{d.ws}", 403)):
            s, head = handshake(d.ws, origin=origin)
            s.close()
            check(status(head) == want, f"no --origin: Origin {origin}: {want}, got {head[:40]}")
        check("no --origin" in d.text() and own in d.text(),
              "without --origin the log says which pages may open the stream")
        for host, want in ((f"127.0.0.1:{d.ws}", 101), (f"localhost:{d.ws}", 101),
                           (f"[::1]:{d.ws}", 101), (f"evil.example:{d.ws}", 403),
                           ("evil.example", 403), ("127.0.0.1", 101), ("127.0.0.1:9", 101),
                           ("evil.example:x", 403), ("[::1", 403)):
            s, head = handshake(d.ws, host=host)
            s.close()
            check(status(head) == want, f"WebSocket Host {host}: {want}, got {head[:40]}")
        s, head = handshake(d.ws, path="/elsewhere")
        s.close()
        check(status(head) == 404, f"an upgrade to another path: 404, got {head[:40]}")
        for host, want in ((f"127.0.0.1:{d.http}", 200), (f"localhost:{d.http}", 200),
                           (f"evil.example:{d.http}", 403), ("127.0.0.1.evil.example", 403)):
            got = http_status(d, "/v1/model", host)
            check(got == want, f"HTTP Host {host}: {want}, got {got}")
    with start_primd("origin-any", "--model", MODEL, "--origin", "*") as d:
        s, head = handshake(d.ws, origin="http://evil.example")
        s.close()
        check(status(head) == 101, f"--origin '*' takes any page, got {head[:40]}")
        check(http_status(d, "/healthz", "evil.example") == 403,
              "--origin '*' still checks Host")
    with start_primd("origin-list", "--model", MODEL, "--origin", "https://prim.example") as d:
        s, head = handshake(d.ws, origin=f"http://127.0.0.1:{d.http}")
        s.close()
        check(status(head) == 403, f"with --origin, only the list: {head[:40]}")
        check(http_status(d, "/healthz", "prim.example") == 200,
              "an --origin's host is a Host primd answers to (behind a proxy)")
    print("origin and host: the default list, '*', a list; foreign Hosts refused on both ports")


def test_slowloris():
    with start_primd("slowloris", "--model", MODEL) as d:
        crowd = []
        try:
            for a in range(10):
                for _ in range(30):
                    c = socket.create_connection(("127.0.0.1", d.http), timeout=5,
                                                 source_address=(f"127.0.0.{a + 2}", 0))
                    c.sendall(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-A: ")
                    crowd.append(c)
            start = time.time()
            try:
                code = d.get("/healthz", timeout=3)[0]
            except OSError as e:
                code = repr(e)
            took = time.time() - start
            check(code == 200 and took < 3, f"/healthz under 300 half-sent requests from 10 "
                  f"addresses: {code} in {took:.2f} s")
            # The crowd trickles a byte a second: their heads are still overdue after 5 s.
            dropped, start = 0, time.time()
            while time.time() - start < 8 and dropped < len(crowd):
                time.sleep(1)
                d.get("/healthz")  # connections arriving are when overdue ones are looked for
                dropped = 0
                for c in crowd:
                    try:
                        c.sendall(b"x")
                        c.setblocking(False)
                        dropped += c.recv(1) == b""
                    except BlockingIOError:
                        pass
                    except OSError:
                        dropped += 1
            check(dropped == len(crowd), f"heads still unsent after 5 s are dropped: {dropped} of "
                  f"{len(crowd)} in {time.time() - start:.1f} s")
            print(f"slowloris: /healthz in {took * 1000:.0f} ms under 300 half-sent requests; "
                  f"{dropped} of them dropped within {time.time() - start:.1f} s though trickling")
        finally:
            for c in crowd:
                c.close()


def masked(opcode, payload=b"", key=b"\x01\x02\x03\x04", mask=True):
    """A client frame: FIN, opcode, a short payload, masked with key unless mask is False."""
    head = bytes([0x80 | opcode])
    n = len(payload)
    head += bytes([(0x80 if mask else 0) | n]) if n < 126 else \
        bytes([(0x80 if mask else 0) | 126]) + n.to_bytes(2, "big")
    if not mask:
        return head + payload
    return head + key + bytes(b ^ key[i % 4] for i, b in enumerate(payload))


async def watch(d, seconds):
    """Frames a viewer of a fresh session with one walking agent gets in that many seconds."""
    async with websockets.connect(d.url(), subprotocols=["prim.v1"]) as c:
        await c.send('{"type": "hello"}')
        await c.send('{"type": "spawn", "id": "a", "position": [0, 0]}')
        await c.send('{"type": "goal", "id": "a", "target": [0, 0.3, 50]}')
        seqs, start = [], time.time()
        while time.time() - start < seconds:
            m = await asyncio.wait_for(c.recv(), 5)
            if '"frame"' in m[:20]:
                seqs.append(m)
        return len(seqs)


def cpu_s(d):
    """CPU seconds the daemon has used, user and system."""
    with open(f"/proc/{d.proc.pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def test_ping_flood():
    with start_primd("ping-flood", "--model", MODEL) as d:
        s, head = handshake(d.ws, source="127.0.0.2")
        check(status(head) == 101, f"flooder's handshake: {head[:40]}")
        # One ping a send, as a client pinging in a loop does: each a wake of the server.
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        ping = masked(0x9, b"flood")
        sent, stop = [0], [False]

        def flood():
            s.settimeout(0.5)
            while not stop[0]:
                try:
                    s.send(ping)
                    sent[0] += 1
                except socket.timeout:
                    pass
                except OSError:
                    return
        cpu_before = cpu_s(d)
        t = threading.Thread(target=flood)
        t.start()
        frames = asyncio.run(watch(d, 4))
        stop[0] = True
        t.join()
        check(frames >= 216, f"a viewer beside a ping flood gets 90 % of 240 frames: {frames}")
        cpu = cpu_s(d) - cpu_before
        s.settimeout(2)
        closed = False
        try:
            while True:
                got = s.recv(65536)
                if not got or b"\x03\xf0" in got:  # the end, or a close frame's 1008
                    closed = True
                    break
        except socket.timeout:
            pass
        except OSError:
            closed = True
        s.close()
        check(closed, "the flooding connection is closed")
        check(cpu < 0.5, f"a ping flood costs primd little CPU: {cpu:.2f} s in 4 s")

        async def message_flood():
            """A flood of messages is throttled, not taken for control frames."""
            async with websockets.connect(d.url(), subprotocols=["prim.v1"]) as c:
                await c.send('{"type": "hello"}')
                for _ in range(2000):
                    await c.send('{"type": "despawn", "id": "' + "x" * 60 + '"}')
                await asyncio.sleep(3)
                await c.send('{"type": "despawn", "id": "last", "req": 7}')
                while True:
                    m = await asyncio.wait_for(c.recv(), 5)
                    if '"req":7' in m.replace(" ", ""):
                        return "answered"
        try:
            after = asyncio.run(message_flood())
        except (websockets.WebSocketException, asyncio.TimeoutError, OSError) as e:
            after = repr(e)
        check(after == "answered", f"after a flood of messages the connection goes on: {after}")
        print(f"ping flood: {sent[0]} pings sent; the viewer got {frames} frames in 4 s; primd "
              f"took {cpu:.2f} s of CPU")


def test_half_open():
    with start_primd("half-open", "--model", MODEL, "--max-connections-per-ip", "32") as d:
        held = []
        try:
            for _ in range(32):
                held.append(socket.create_connection(("127.0.0.1", d.ws), timeout=5,
                                                     source_address=("127.0.0.3", 0)))
            time.sleep(0.3)
            s, head = handshake(d.ws, source="127.0.0.3")
            s.close()
            check(status(head) == 429, f"a 33rd connection from an address holding 32 half-open "
                  f"ones: 429, got {head[:40]}")
            s, head = handshake(d.ws, source="127.0.0.4")
            s.close()
            check(status(head) == 101, f"another address meanwhile: 101, got {head[:40]}")
            # Half-open connections are dropped when their handshake is overdue, and their count
            # given back.
            start, gone = time.time(), 0
            for c in held:
                c.settimeout(max(0.1, 15 - (time.time() - start)))
                try:
                    got = c.recv(64)
                    gone += got == b"" or got.startswith(b"HTTP/1.1 408")
                except socket.timeout:
                    pass
                except OSError:
                    gone += 1
            took = time.time() - start
            check(gone == 32,
                  f"half-open connections are dropped (408): {gone} of 32 in {took:.1f} s")
            s, head = handshake(d.ws, source="127.0.0.3")
            s.close()
            check(status(head) == 101, f"the address may connect again: got {head[:40]}")
            print(f"half-open: the 33rd refused with 429 before any handshake; the 32 dropped "
                  f"after {took:.1f} s")
        finally:
            for c in held:
                c.close()


def test_log():
    d = start_primd("log-verbose", "--model", MODEL, "--verbose")
    check(d.stop() == 0, "log-verbose daemon drains")
    lines = d.text().splitlines()
    check(any("libwebsockets: " in line for line in lines),
          "libwebsockets' lines are in the log with --verbose")
    check(all(line.startswith("primd: ") for line in lines),
          f"every line is primd's: {[x for x in lines if not x.startswith('primd: ')][:2]}")
    with start_primd("log-flood", "--model", MODEL, "--token", "secret") as d:
        # 2,000 requests without the token: each a 401, a line each before.
        answered, start = 0, time.time()
        for _ in range(2000):
            with socket.create_connection(("127.0.0.1", d.http), timeout=10) as s:
                s.sendall(b"GET /v1/model HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                          b"Connection: close\r\n\r\n")
                answered += s.recv(4096).startswith(b"HTTP/1.1 401")
        took = time.time() - start
        check(answered == 2000, f"2,000 requests without the token are answered: {answered}")
        time.sleep(0.5)
        d.get("/healthz")
        logged = [x for x in d.text().splitlines() if " 401 " in x]
        said = sum(int(x.split()[1]) for x in logged if "more like this left out" in x)
        check(len(logged) <= 20 + 5 * took + 5,
              f"a flood of 401s logs a few lines: {len(logged)} in {took:.1f} s")
        written = sum(1 for x in logged if "more like this left out" not in x)
        check(written + said == 2000,
              f"the lines left out are counted: {len(logged)} lines, {said} left out")
        print(f"log: 2,000 unauthorized requests in {took:.1f} s gave {written} lines, saying "
              f"{said} more")


def close_code(s, seconds):
    """The code of the close frame the server sends on s within seconds, or None."""
    buf, end = b"", time.time() + seconds
    while time.time() < end:
        while len(buf) >= 2:
            n, at = buf[1] & 0x7f, 2
            if n == 126:
                n, at = int.from_bytes(buf[2:4], "big"), 4
            elif n == 127:
                n, at = int.from_bytes(buf[2:10], "big"), 10
            if len(buf) < at + n:
                break
            if buf[0] & 0x0f == 0x8:
                return int.from_bytes(buf[at:at + 2], "big")
            buf = buf[at + n:]
        s.settimeout(max(0.01, end - time.time()))
        try:
            more = s.recv(65536)
        except socket.timeout:
            break
        except OSError:
            return None
        if not more:
            return None
        buf += more
    return None


def test_handshakes():
    with start_primd("handshakes", "--model", MODEL) as d:
        for size, want in ((6000, 101), (9000, 431)):
            s, head = handshake(d.ws, extra=b"Cookie: " + b"c" * size + b"\r\n")
            s.close()
            check(status(head) == want, f"an upgrade with {size} bytes of headers: {want}, got "
                  f"{head[:40]}")
        s = socket.create_connection(("127.0.0.1", d.ws), timeout=5)
        s.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{d.ws}\r\n\r\n".encode())
        try:
            head = s.recv(4096)
        except OSError:
            head = b""
        s.close()
        check(status(head) == 400, f"a plain request on the stream's port: 400, got {head[:40]}")
        # An unmasked frame closes with 1002; masked ones, of each length form, do not.
        codes = {}
        for name, frames in (("unmasked", [masked(0x1, b'{"type": "hello"}', mask=False)]),
                             ("masked", [masked(0x1, b'{"type": "nothing"}'),
                                         masked(0x1, b" " * 125), masked(0x1, b" " * 200),
                                         masked(0x9, b"hi")])):
            s, head = handshake(d.ws)
            for f in frames:
                s.sendall(f)
            codes[name] = close_code(s, 1.5)
            s.close()
        check(codes["unmasked"] == 1002, f"an unmasked frame closes with 1002: {codes}")
        check(codes["masked"] is None, f"masked frames leave the connection open: {codes}")
        print("handshakes: 6 kB of headers taken, 9 kB answered 431, a plain GET 400, an "
              "unmasked frame closed with 1002")


def main():
    test_bind_v6()
    test_bind_failure()
    test_model_not_a_file()
    test_origin_and_host()
    test_slowloris()
    test_ping_flood()
    test_half_open()
    test_log()
    test_handshakes()
    if failures:
        print(f"{len(failures)} failures")
        sys.exit(1)


if __name__ == "__main__":
    main()
