# SPDX-License-Identifier: MIT
#
# libprim's folders and the order between them: core -> import -> learn -> model -> synth, the
# daemon, the tools and the clients on top. Every #include "x.h" of a file in lib/ names a
# header of its own folder or of one before it (prim.h, the public header, from anywhere); a
# header name is in one folder only. The daemon, the tools and the clients include prim.h
# alone of the library (the clients not even that), and the tools (primload a client of
# libprim-client) no header but the two public ones, prim.h and prim-client.h, and their own.
# Usage: include-order.py SOURCE_ROOT
import os
import re
import sys

root = sys.argv[1]
ORDER = ["core", "import", "learn", "model", "synth"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
failures = []


def sources(folder):
    for dirpath, _, names in os.walk(os.path.join(root, folder)):
        for name in sorted(names):
            if name.endswith((".c", ".h")):
                yield os.path.join(dirpath, name)


def includes(path):
    with open(path, encoding="utf-8") as f:
        return INCLUDE.findall(f.read())


home = {}  # header name -> its folder
for folder in ORDER:
    for path in sources(os.path.join("lib", folder)):
        name = os.path.basename(path)
        if name.endswith(".h"):
            if name in home:
                failures.append(f"{name} is in lib/{home[name]} and lib/{folder}")
            home[name] = folder
if sorted(os.listdir(os.path.join(root, "lib", "include"))) != ["prim.h"]:
    failures.append("lib/include holds prim.h alone")

checked = 0
for folder in ORDER:
    for path in sources(os.path.join("lib", folder)):
        rel = os.path.relpath(path, root)
        for name in includes(path):
            checked += 1
            if name == "prim.h":
                continue
            if name not in home:
                failures.append(f"{rel}: includes {name}, which is in no folder of lib/")
            elif ORDER.index(home[name]) > ORDER.index(folder):
                failures.append(f"{rel}: includes {name} of lib/{home[name]}, which comes after "
                                f"lib/{folder} ({' -> '.join(ORDER)})")

for top in ("daemon", "tools", "clients"):
    for path in sources(top):
        rel = os.path.relpath(path, root)
        for name in includes(path):
            checked += 1
            # A quoted include is looked for beside the file first (clients/c has a private.h)
            if name in home and not os.path.exists(os.path.join(os.path.dirname(path), name)):
                failures.append(f"{rel}: includes {name} of lib/{home[name]}; the daemon, "
                                "the tools and the clients use prim.h alone")

# libprim-client's include folder holds its internals too (private.h, ws.h): only its public
# header is the tools' to use.
PUBLIC = ("prim.h", "prim-client.h")
for path in sources("tools"):
    rel = os.path.relpath(path, root)
    for name in includes(path):
        if name not in PUBLIC and not os.path.exists(os.path.join(os.path.dirname(path), name)):
            failures.append(f"{rel}: includes {name}; the tools use {' and '.join(PUBLIC)} "
                            "and their own headers alone")

for f in failures:
    print(f"FAIL: {f}", file=sys.stderr)
if not failures:
    print(f"{checked} includes follow {' -> '.join(ORDER)}, the daemon, the tools and the "
          "clients on top", file=sys.stderr)
sys.exit(1 if failures else 0)
