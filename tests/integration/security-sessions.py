#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A real primd on 127.0.0.1 with ephemeral ports, against clients that would take what is not
theirs: the sessions' part of primd being safe on a network.

Usage: security-sessions.py PRIMD SOURCE_ROOT OUT_DIR

Checks that a session takes its secret to join: ids and secrets of 128 random bits, the secret
only in its creator's welcome, one answer (unauthorized) to a missing or wrong secret and to a
session that does not exist, and /v1/sessions without ids unless primd has a token; that busy
viewers, each within its rate limit, cannot queue a session's commands without bound (a fresh
request is answered within 1 s, the excess rate_limited); that a few addresses cannot fill the
sessions or the agents (per-address quotas; a session nobody came back to lingers 10 s, not 60;
IPv6's /64 grouping is tests/unit/daemon/test-address.c's, primd listening on IPv4 here); that wrong
tokens are logged with their address and refuse it for growing times, other addresses not; and
that `req` is counted in characters, not bytes or escapes.
Clients that need another address bind to 127.0.0.2, 127.0.0.3, ... (all of 127/8 is loopback).
"""
import asyncio
import json
import os
import re
import sys
import time

import websockets

from checks import check, failures
from daemon import Daemon, closed, connect, reply, send

PRIMD, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
MODEL = os.path.join(ROOT, "models", "default.json")


def start_primd(name, *extra):
    return Daemon(PRIMD, OUT, name, "--model", MODEL, *extra)


async def refused(d, hello, source):
    """The answer to hello from source, which must be unauthorized and close the connection."""
    c = await connect(d, source)
    r = await reply(c, dict(hello, type="hello"))
    code = await closed(c)
    check(r.get("code") == "unauthorized" and code == 1008,
          f"{json.dumps(hello)[:90]}: unauthorized and closed, got {r}, close {code}")
    return r


async def test_secret():
    with start_primd("secret", "--node", "n7") as d:
        owner = await connect(d)
        w = await reply(owner, {"type": "hello", "req": 1})
        session, secret = w.get("session", ""), w.get("secret", "")
        check(re.fullmatch(r"n7-[0-9a-f]{32}", session) is not None,
              f"a session id is the node prefix and 128 random bits: {session}")
        check(re.fullmatch(r"[0-9a-f]{32}", secret) is not None,
              f"the creator's welcome has the secret, 128 bits in hex: {w.get('secret')}")
        others = []
        for _ in range(8):
            c = await connect(d)
            m = await reply(c, {"type": "hello"})
            others.append((m["session"], m["secret"]))
            await c.close()
        check(len({x for pair in others for x in pair} | {session, secret}) == 18,
              "ids and secrets of nine sessions are all different")

        # Another address, with the id but not the secret: the same answer as for no session.
        stranger = "127.0.0.2"
        without = await refused(d, {"session": session}, stranger)
        wrong = await refused(d, {"session": session, "secret": "0" * 32}, stranger)
        other = await refused(d, {"session": session, "secret": others[0][1]}, stranger)
        nowhere = await refused(d, {"session": "n7-" + "0" * 32, "secret": secret}, stranger)
        check(without == wrong == other == nowhere,
              f"one answer whether the session exists or not: {without}, {nowhere}")
        check(session not in json.dumps(nowhere) and secret not in json.dumps(wrong),
              "the refusals name no session and no secret")
        c = await connect(d, stranger)
        r = await reply(c, {"type": "hello", "session": session, "secret": "X" * 32})
        check(r.get("code") == "bad_message", f"a secret that is not 32 hex digits: {r}")

        # With the secret, from anywhere: a viewer, not told the secret again.
        j = await reply(c, {"type": "hello", "session": session, "secret": secret, "req": 2})
        check(j.get("type") == "welcome" and j.get("session") == session and "secret" not in j,
              f"the id and its secret join the session, and the welcome has no secret: "
              f"{ {k: v for k, v in j.items() if k != 'skeleton'} }")
        await c.close()

        # /v1/sessions: counts and ages for anyone, no ids (a primd without a token).
        status, _, body = d.get("/v1/sessions")
        listed = json.loads(body)["sessions"]
        check(status == 200 and len(listed) == 9 and all(
            set(e) == {"rate_hz", "agents", "viewers", "age_s"} for e in listed),
              f"/v1/sessions without a token: counts and ages only: {body[:200]}")
        check(all(x not in body for pair in others for x in pair) and session not in body
              and secret not in body, "/v1/sessions without a token shows no id and no secret")
        await owner.close()

    with start_primd("secret-token", "--token", "t0ken-9") as d:
        c = await connect(d)
        w = await reply(c, {"type": "hello", "token": "t0ken-9"})
        status, _, body = d.get("/v1/sessions", {"Authorization": "Bearer t0ken-9"})
        listed = json.loads(body)["sessions"]
        check([e.get("id") for e in listed] == [w["session"]] and w["secret"] not in body,
              f"/v1/sessions with the token: ids, no secret: {body}")
        await c.close()
    print("secret: joining takes the secret; one answer without it, session or not; "
          "/v1/sessions names ids only to the token")


async def test_busy_viewers():
    """14 viewers, each sending 40 commands a second (within the budget of 50), into a 30 Hz
    session, which applies 240 a second: the excess is refused, and a 15th viewer's request
    is answered (not refused) within 1 s."""
    with start_primd("busy") as d:
        owner = await connect(d)
        w = await reply(owner, {"type": "hello", "rate_hz": 30})
        join = {"type": "hello", "session": w["session"], "secret": w["secret"]}
        busy = [await connect(d) for _ in range(14)]
        for b in busy:
            await reply(b, join)
        answers = {"rate_limited": 0, "unknown_agent": 0}
        stop = asyncio.Event()

        async def flood(b):
            k = 0
            while not stop.is_set():
                await send(b, {"type": "despawn", "id": "nobody", "req": k})
                k += 1
                await asyncio.sleep(1 / 40)

        async def drain(b):
            try:
                while True:
                    m = json.loads(await b.recv())
                    if m.get("type") == "error":
                        answers[m["code"]] = answers.get(m["code"], 0) + 1
            except websockets.ConnectionClosed:
                pass

        tasks = [asyncio.ensure_future(f(b)) for b in busy for f in (flood, drain)]
        fresh = await connect(d, "127.0.0.2")
        await reply(fresh, join)
        waits, codes = [], []
        for i in range(4):
            await asyncio.sleep(1.5)
            sent = time.time()
            try:
                r = await reply(fresh, {"type": "despawn", "id": "nobody", "req": f"fresh{i}"},
                                timeout=5.0)
            except asyncio.TimeoutError:
                waits.append(float("inf"))
                codes.append("no answer in 5 s")
                break
            waits.append(time.time() - sent)
            codes.append(r.get("code"))
        stop.set()
        worst = max(waits)
        check(worst < 1.0 and all(c == "unknown_agent" for c in codes),
              f"under 14 busy viewers a fresh request is answered within 1 s: waits "
              f"{[round(x, 3) for x in waits]} s, answers {codes}")
        check(answers["rate_limited"] > 0,
              f"the busy viewers' excess is answered rate_limited: {answers}")
        print(f"busy: a fresh request waited {1e3 * worst:.0f} ms at most under 14 busy viewers; "
              f"their answers {answers}")
        for t in tasks:
            t.cancel()
        for b in busy + [fresh, owner]:
            await b.close()


def healthz(d):
    return json.loads(d.get("/healthz")[2])


async def test_address_quotas():
    """The sessions and agents one address makes are its share: another address is not
    refused; agents spawned by anyone count against the session creator's address."""
    with start_primd("quotas", "--max-sessions-per-ip", "3", "--max-agents-per-ip", "5") as d:
        hog, other = "127.0.0.2", "127.0.0.3"
        held, welcomes = [], []
        for i in range(3):
            c = await connect(d, hog)
            welcomes.append(await reply(c, {"type": "hello"}))
            held.append(c)
        check(all(w.get("type") == "welcome" for w in welcomes), "3 sessions from one address")
        c = await connect(d, hog)
        r = await reply(c, {"type": "hello"})
        check(r.get("code") == "too_many_sessions" and "address" in r.get("message", ""),
              f"a 4th session from that address: {r}")
        await c.close()
        mine = await connect(d, other)
        r = await reply(mine, {"type": "hello"})
        check(r.get("type") == "welcome", f"a session from another address meanwhile: {r}")

        spawned = []
        for k, n in ((0, 3), (1, 2)):
            for j in range(n):
                spawned.append(await reply(held[k], {"type": "spawn", "id": f"a{j}",
                                                     "position": [j, 0]}))
        check(all(m.get("type") == "spawned" for m in spawned),
              f"5 agents over the address's sessions: {[m.get('type') for m in spawned]}")
        r = await reply(held[2], {"type": "spawn", "id": "a6", "position": [0, 0]})
        check(r.get("code") == "too_many_agents" and "address" in r.get("message", ""),
              f"a 6th agent in the address's third session: {r}")
        joiner = await connect(d, other)
        await reply(joiner, {"type": "hello", "session": welcomes[0]["session"],
                             "secret": welcomes[0]["secret"]})
        r = await reply(joiner, {"type": "spawn", "id": "b", "position": [5, 0]})
        check(r.get("code") == "too_many_agents",
              f"another address's viewer of it spawns on the creator's share: {r}")
        r = await reply(mine, {"type": "spawn", "id": "b", "position": [5, 0]})
        check(r.get("type") == "spawned", f"the other address's own session spawns: {r}")
        await reply(held[0], {"type": "despawn", "id": "a0"})
        r = await reply(held[2], {"type": "spawn", "id": "a6", "position": [0, 0]})
        check(r.get("type") == "spawned", f"once one is despawned, the address may spawn: {r}")
        for c in held + [mine, joiner]:
            await c.close()
        print("quotas: 3 sessions and 5 agents an address, whoever spawns; other addresses not "
              "refused")


async def test_flood_of_sessions():
    """With the defaults, four addresses making sessions as fast as they can take 64 of the
    256 (16 each); a fifth still gets one; and sessions nobody came back to are gone within
    the 10 s of --linger-unjoined, while one that was rejoined waits the whole --linger."""
    with start_primd("flood") as d:
        made, start = 0, time.time()
        for a in range(2, 6):
            while True:
                c = await connect(d, f"127.0.0.{a}")
                r = await reply(c, {"type": "hello"})
                await c.close()
                if r.get("type") != "welcome":
                    check(r.get("code") == "too_many_sessions", f"the address's limit: {r}")
                    break
                made += 1
        took = time.time() - start
        check(made == 64, f"four addresses made {made} sessions, 16 each")
        late = await connect(d, "127.0.0.6")
        w = await reply(late, {"type": "hello"})
        check(w.get("type") == "welcome", f"a fifth address after the flood: {w}")

        # One the client came back to once, and left again.
        kept = await reply(late, {"type": "spawn", "id": "k", "position": [0, 0]})
        await late.close()
        back = await connect(d, "127.0.0.6")
        r = await reply(back, {"type": "hello", "session": w["session"], "secret": w["secret"]})
        check(r.get("type") == "welcome" and kept.get("type") == "spawned",
              f"its creator comes back to it: {r.get('type')}")
        await back.close()
        left = time.time()
        count = healthz(d)["sessions"]
        check(count == 65, f"65 sessions linger: {count}")
        while time.time() - left < 12.0 and healthz(d)["sessions"] > 1:
            await asyncio.sleep(0.25)
        gone_after = time.time() - left
        check(healthz(d)["sessions"] == 1 and gone_after < 11.5,
              f"the 64 nobody came back to are gone {gone_after:.1f} s after they were left")
        again = await connect(d, "127.0.0.6")
        r = await reply(again, {"type": "hello", "session": w["session"], "secret": w["secret"]})
        check(r.get("type") == "welcome", f"the rejoined one still waits for its client: {r}")
        await again.close()
        c = await connect(d, "127.0.0.2")
        r = await reply(c, {"type": "hello"})
        check(r.get("type") == "welcome", f"the flooding address may make one again: {r}")
        await c.close()
        print(f"flood: 4 addresses made {made} sessions in {took:.2f} s and were refused, a fifth "
              f"was not; theirs were gone {gone_after:.1f} s after, the rejoined one stayed")


async def hello_with(d, source, token):
    c = await connect(d, source)
    r = await reply(c, {"type": "hello", "token": token})
    await c.close()
    return r


async def test_token_backoff():
    """A wrong token refuses its address for 1 s, then 2 s, ...: the right token too meanwhile;
    another address is not refused; each wrong token is logged with the address."""
    with start_primd("backoff", "--token", "right-t0ken", "--token-backoff", "1",
                "--token-backoff-max", "4") as d:
        guesser, other = "127.0.0.2", "127.0.0.3"
        r = await hello_with(d, guesser, "wrong")
        check(r.get("code") == "unauthorized", f"a wrong token: {r}")
        r = await hello_with(d, guesser, "right-t0ken")
        check(r.get("code") == "unauthorized" and "refused" in r.get("message", ""),
              f"the right token from that address at once after: still refused: {r}")
        r = await hello_with(d, other, "right-t0ken")
        check(r.get("type") == "welcome", f"the right token from another address at once: {r}")
        await asyncio.sleep(1.2)
        r = await hello_with(d, guesser, "wrong")
        check(r.get("code") == "unauthorized", f"a second wrong token once the 1 s is over: {r}")
        await asyncio.sleep(1.2)
        r = await hello_with(d, guesser, "right-t0ken")
        check(r.get("code") == "unauthorized",
              f"1.2 s after the second, the right token is still refused (2 s): {r}")
        await asyncio.sleep(1.0)
        r = await hello_with(d, guesser, "right-t0ken")
        check(r.get("type") == "welcome", f"once the 2 s are over, the right token: {r}")

        # Guessing as fast as it can for 3 s: few tokens are even looked at.
        tries, start = 0, time.time()
        while time.time() - start < 3.0:
            await hello_with(d, guesser, f"guess-{tries}")
            tries += 1
        time.sleep(0.2)
        logged = [line for line in d.text().splitlines()
                  if "token in a hello" in line and guesser in line]
        looked_at = len(logged) - 2  # the two wrong ones before
        check(2 <= len(logged) and looked_at <= 3,
              f"{tries} guesses in 3 s: {looked_at} tokens looked at (1 + 2 s refusals)")
        check(all("refused for" in line for line in logged) and other not in d.text(),
              "the log names the guessing address and how long it is refused, not the other")
        print(f"backoff: {tries} guesses in 3 s from one address, {looked_at} tokens looked at; "
              f"{logged[-1]}")


async def test_req_characters():
    """req is 1 to 64 characters (code points), whatever their UTF-8 bytes or JSON escapes."""
    with start_primd("req") as d:
        c = await connect(d)
        await reply(c, {"type": "hello"})
        fits = {"64 two-byte characters": "é" * 64, "64 four-byte characters": "\U0001F642" * 64,
                "64 characters escaped as \\u0001": "\x01" * 64,
                "64 quotes": '"' * 64, "64 ASCII": "r" * 64}
        for what, req in fits.items():
            r = await reply(c, {"type": "despawn", "id": "nobody", "req": req})
            check(r.get("code") == "unknown_agent" and r.get("req") == req,
                  f"req of {what} is echoed: {str(r)[:120]}")
        for what, req in {"65 ASCII": "r" * 65, "65 two-byte characters": "é" * 65,
                          "empty": ""}.items():
            r = await reply(c, {"type": "despawn", "id": "nobody", "req": req})
            check(r.get("code") == "bad_message" and "req" not in r,
                  f"req of {what} is bad_message: {str(r)[:120]}")
        await c.close()
        print("req: 64 characters fit whatever their bytes; 65 do not")


async def main():
    await test_secret()
    await test_busy_viewers()
    await test_token_backoff()
    await test_address_quotas()
    await test_flood_of_sessions()
    await test_req_characters()


asyncio.run(main())
print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
