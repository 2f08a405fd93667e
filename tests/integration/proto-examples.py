#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
#
# The protocol catalogue in proto/ holds together: every schema is a valid draft-07 schema that
# pins its `type`; every example in proto/examples passes the schema of its "type" and every one
# in proto/examples/invalid fails the schema its file name starts with; the definitions the
# self-contained schemas repeat are identical everywhere; plans have one step length an action;
# the annotated hex of each binary frame decodes, by the layout proto/README.md states, to its
# JSON twin (and its records alone, binary_version 1, to the twin without contacts and ground); the README's transcript is made of valid messages, names every message type and
# lists exactly the error codes of schemas/error.json.
# Prints one line a failure and exits 1, or a summary and 0; 77 (skip) without python3-jsonschema.
# Usage: proto-examples.py [SOURCE_ROOT]   (default: two folders above this script)
import json
import math
import os
import re
import struct
import sys

try:
    import jsonschema
except ImportError:
    print("proto-examples: python3-jsonschema is not installed (apt-get install python3-jsonschema);"
          " skipping", file=sys.stderr)
    sys.exit(77)

root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
proto = os.path.join(root, "proto")
failures = []
checked = 0

JOINTS = ["hips", "spine", "chest", "neck", "head", "l_shoulder", "l_elbow", "l_wrist",
          "r_shoulder", "r_elbow", "r_wrist", "l_hip", "l_knee", "l_ankle", "r_hip", "r_knee",
          "r_ankle"]
ACTIONS = ["stand", "start", "step", "adapt", "reach"]
MAGIC = 0x314D5250
GROUND_TAG = 0x31444E47  # "GND1", binary_version 2's section


def fail(where, why):
    failures.append(f"FAIL {os.path.relpath(where, root) if os.path.isabs(where) else where}: {why}")


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(path, f"cannot read JSON: {e}")
        return None


def errors_of(validator, instance):
    return sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))


def describe(err):
    where = "/".join(str(p) for p in err.absolute_path) or "(top)"
    return f"at {where}: {err.message}"


# Schemas: valid, draft-07, `type` pinned, forward compatible.
validators = {}
shared = {}  # definition name -> {its JSON: [schema paths]}, to check the repeated copies agree
schema_dir = os.path.join(proto, "schemas")
for name in sorted(os.listdir(schema_dir)):
    if not name.endswith(".json"):
        continue
    path = os.path.join(schema_dir, name)
    schema = load(path)
    if schema is None:
        continue
    t = name[:-len(".json")]
    checked += 1
    if schema.get("$schema") != "http://json-schema.org/draft-07/schema#":
        fail(path, f"$schema is {schema.get('$schema')!r}, expected draft-07")
    cls = jsonschema.validators.validator_for(schema)
    try:
        cls.check_schema(schema)
    except jsonschema.exceptions.SchemaError as e:
        fail(path, f"not a valid schema: {e.message}")
        continue
    if schema.get("properties", {}).get("type") != {"const": t}:
        fail(path, f'properties.type must be {{"const": "{t}"}}')
    if "type" not in schema.get("required", []):
        fail(path, '"type" is not required')
    if schema.get("additionalProperties") is not True:
        fail(path, "additionalProperties must be true (unknown members are ignored)")
    for dname, dvalue in schema.get("definitions", {}).items():
        shared.setdefault(dname, {}).setdefault(json.dumps(dvalue, sort_keys=True), []).append(path)
    validators[t] = cls(schema)

# Each copy of a definition should match the most common one.
for dname, variants in sorted(shared.items()):
    if len(variants) > 1:
        usual = max(variants.values(), key=len)
        for paths in variants.values():
            if paths is not usual:
                for path in paths:
                    fail(path, f"definitions.{dname} differs from the one in "
                         f"{len(usual)} other schema(s), e.g. {os.path.basename(usual[0])}")

if not validators:
    fail(schema_dir, "no schemas")


def semantic(path, msg):
    """What a schema cannot say: one step length an action."""
    if isinstance(msg, dict) and msg.get("type") in ("plan", "replanned"):
        if len(msg.get("actions", [])) != len(msg.get("step_lengths_m", [])):
            fail(path, "actions and step_lengths_m differ in length")


def check_valid(where, msg):
    global checked
    checked += 1
    t = msg.get("type") if isinstance(msg, dict) else None
    if t not in validators:
        fail(where, f"no schema for type {t!r}")
        return False
    errs = errors_of(validators[t], msg)
    for e in errs:
        fail(where, f"rejected by schemas/{t}.json {describe(e)}")
    semantic(where, msg)
    return not errs


# Valid examples, by their own "type"; the file name must start with it too.
ex_dir = os.path.join(proto, "examples")
seen_types = set()
for name in sorted(os.listdir(ex_dir)):
    path = os.path.join(ex_dir, name)
    if not name.endswith(".json") or not os.path.isfile(path):
        continue
    msg = load(path)
    if msg is None:
        continue
    t = msg.get("type") if isinstance(msg, dict) else None
    if t is not None and re.split(r"[-.]", name)[0] != t:
        fail(path, f"file name should start with its type {t!r}")
    if check_valid(path, msg):
        seen_types.add(t)
for t in sorted(set(validators) - seen_types):
    fail(ex_dir, f"no valid example of {t!r}")

# Invalid examples, by the schema their file name names: each must be rejected.
inv_dir = os.path.join(ex_dir, "invalid")
invalid = 0
for name in sorted(os.listdir(inv_dir)):
    if not name.endswith(".json"):
        continue
    path = os.path.join(inv_dir, name)
    t = name.split("-", 1)[0]
    if t not in validators or "-" not in name:
        fail(path, f"name it <type>-<what>.json with a known type (got {t!r})")
        continue
    msg = load(path)
    if msg is None:
        continue
    checked += 1
    invalid += 1
    if not errors_of(validators[t], msg):
        fail(path, f"accepted by schemas/{t}.json but must be rejected")
if invalid < 12:
    fail(inv_dir, f"{invalid} invalid examples, expected at least 12")


# Binary frames: annotated hex ("OFFSET: BYTES # comment"), decoded by the documented layout.
def read_hex(path):
    data = bytearray()
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            off, sep, rest = line.partition(":")
            if not sep:
                raise ValueError(f"line {n}: expected OFFSET: BYTES")
            if int(off, 16) != len(data):
                raise ValueError(f"line {n}: offset {off} but {len(data):#06x} bytes precede it")
            data += bytes(int(b, 16) for b in rest.split())
    return bytes(data)


def decode_frame(buf):
    if len(buf) < 24:
        raise ValueError(f"{len(buf)} bytes, shorter than the 24-byte header")
    magic, seq, t, count, reserved = struct.unpack_from("<IIdII", buf, 0)
    if magic != MAGIC:
        raise ValueError(f"magic {magic:#010x}, expected {MAGIC:#010x}")
    if reserved:
        raise ValueError("header reserved field is not 0")
    agents, r = [], 24
    for i in range(count):
        if r + 4 > len(buf):
            raise ValueError(f"agent {i}: record at {r} runs past the end")
        id_len, action, res = struct.unpack_from("<HBB", buf, r)
        pad = (id_len + 3) & ~3
        if not 1 <= id_len <= 64 or action >= len(ACTIONS) or res:
            raise ValueError(f"agent {i}: id_length {id_len}, action {action}, reserved {res}")
        if r + 292 + pad > len(buf):
            raise ValueError(f"agent {i}: record of {292 + pad} bytes at {r} runs past the end")
        ident = buf[r + 4:r + 4 + id_len].decode("ascii")
        if any(buf[r + 4 + id_len:r + 4 + pad]):
            raise ValueError(f"agent {i}: id padding is not zero")
        (phase,) = struct.unpack_from("<f", buf, r + 4 + pad)
        rootv = list(struct.unpack_from("<3f", buf, r + 8 + pad))
        flat = struct.unpack_from("<68f", buf, r + 20 + pad)
        rot = [list(flat[j * 4:j * 4 + 4]) for j in range(17)]
        agents.append({"id": ident, "root": rootv, "rot": rot, "action": ACTIONS[action],
                       "phase": phase})
        r += 292 + pad
    # binary_version 2: sections after the records, each a tag and a length; unknown ones are
    # skipped.
    while r < len(buf):
        if r + 8 > len(buf):
            raise ValueError(f"a section header at {r} runs past the end")
        tag, length = struct.unpack_from("<II", buf, r)
        if r + 8 + length > len(buf):
            raise ValueError(f"section {tag:#010x} of {length} bytes at {r} runs past the end")
        if tag == GROUND_TAG:
            if length != 24 * count:
                raise ValueError(f"ground section of {length} bytes for {count} agents")
            for i, a in enumerate(agents):
                e = r + 8 + 24 * i
                bits, res0, res1, res2 = struct.unpack_from("<4B", buf, e)
                if bits > 15 or res0 or res1 or res2:
                    raise ValueError(f"agent {i}: contacts {bits:#04x} or reserved bytes not 0")
                x, z, yaw, vx, vz = struct.unpack_from("<5f", buf, e + 4)
                a["contacts"] = [bool(bits >> k & 1) for k in range(4)]
                a["ground"] = {"position": [x, 0, z], "yaw": yaw, "velocity": [vx, 0, vz]}
        r += 8 + length
    if r != len(buf):
        raise ValueError(f"{len(buf)} bytes, but the records and sections end at {r}")
    return {"type": "frame", "seq": seq, "t": t, "agents": agents}


def records_end(buf):
    """Where the agent records end: the length of the binary_version 1 frame."""
    count, r = struct.unpack_from("<I", buf, 16)[0], 24
    for _ in range(count):
        r += 292 + ((struct.unpack_from("<H", buf, r)[0] + 3) & ~3)
    return r


def same(a, b, path="", tol=1e-6):
    """Where two decoded messages differ (numbers within float32 precision), or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return f"{path or '(top)'}: members {sorted(a)} vs {sorted(b)}"
        for k in a:
            d = same(a[k], b[k], f"{path}/{k}", tol)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} items vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = same(x, y, f"{path}/{i}", tol)
            if d:
                return d
        return None
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return None if math.isclose(a, b, rel_tol=tol, abs_tol=tol) else f"{path}: {a} vs {b}"
    return None if a == b else f"{path}: {a!r} vs {b!r}"


bin_dir = os.path.join(ex_dir, "binary")
hex_texts = []
for name in sorted(os.listdir(bin_dir)) if os.path.isdir(bin_dir) else []:
    if not name.endswith(".hex"):
        continue
    path = os.path.join(bin_dir, name)
    twin = os.path.join(ex_dir, name[:-len(".hex")] + ".json")
    checked += 1
    try:
        with open(path, encoding="utf-8") as f:
            hex_texts.append((path, f.read()))
        decoded = decode_frame(read_hex(path))
    except (OSError, ValueError, UnicodeDecodeError, struct.error) as e:
        fail(path, f"does not decode: {e}")
        continue
    expect = load(twin) if os.path.exists(twin) else None
    if expect is None:
        fail(path, f"no JSON twin {os.path.relpath(twin, root)}")
        continue
    diff = same(decoded, expect)
    if diff:
        fail(path, f"decodes unlike {os.path.basename(twin)}: {diff}")
    # Its records alone are the binary_version 1 frame: the twin without contacts and ground.
    raw = read_hex(path)
    v1 = decode_frame(raw[:records_end(raw)])
    for a in expect.get("agents", []):
        a.pop("contacts", None)
        a.pop("ground", None)
    diff = same(v1, expect)
    if diff:
        fail(path, f"its version 1 part decodes unlike {os.path.basename(twin)}: {diff}")

# The catalogue.
readme_path = os.path.join(proto, "README.md")
try:
    with open(readme_path, encoding="utf-8") as f:
        readme = f.read()
except OSError as e:
    fail(readme_path, f"cannot read: {e}")
    readme = ""

for t in sorted(validators):
    if not re.search(r"^#+ .*`" + re.escape(t) + "`", readme, re.M):
        fail(readme_path, f"no heading names message type `{t}`")

codes = []
if "error" in validators:
    codes = validators["error"].schema["properties"]["code"]["enum"]
table = re.search(r"^#+ Error codes$(.*?)(?=^#)", readme, re.M | re.S)
listed = re.findall(r"^\| `([a-z_]+)` \|", table.group(1), re.M) if table else []
if not table:
    fail(readme_path, 'no "Error codes" section')
for c in codes:
    if c not in listed:
        fail(readme_path, f"error code `{c}` is not in the Error codes table")
for c in listed:
    if c not in codes:
        fail(readme_path, f"error code `{c}` is in the table but not in schemas/error.json")
if len(set(listed)) != len(listed):
    fail(readme_path, "an error code is listed twice in the Error codes table")

for path, text in hex_texts:
    if text.strip() not in readme:
        fail(readme_path, f"does not quote {os.path.relpath(path, root)} verbatim")

transcripts = re.findall(r"^```transcript\n(.*?)^```", readme, re.M | re.S)
if not transcripts:
    fail(readme_path, "no ```transcript block")
for block in transcripts:
    for line in block.splitlines():
        if not line.startswith(("> ", "< ")) or "\u2026" in line:
            continue
        where = f"proto/README.md transcript line {line[:40]!r}"
        try:
            msg = json.loads(line[2:])
        except ValueError as e:
            fail(where, f"not JSON: {e}")
            continue
        direction = {"client": ("hello", "spawn", "goal", "stop", "despawn", "bye")}
        if line[0] == ">" and msg.get("type") not in direction["client"]:
            fail(where, "a client line with a server message type")
        check_valid(where, msg)

for line in failures:
    print(line)
if failures:
    print(f"proto-examples: {len(failures)} failure(s) in {checked} checks", file=sys.stderr)
    sys.exit(1)
print(f"proto-examples: ok, {len(validators)} schemas, {len(seen_types)} types with examples, "
      f"{invalid} invalid examples rejected, {checked} checks")
