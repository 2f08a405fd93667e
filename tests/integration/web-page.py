#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""web-page.py - a build that cannot make the preview client says what is missing and how
to get it, and primd then serves a page at / that says the same (web/build-page.py).

    web-page.py PRIMD SOURCE_ROOT OUT_DIR

web/build-page.py is run from a copy of it in a folder without node_modules beside it (as
in a checkout before `npm ci --prefix web`), once as it is and once with no node on PATH:
each run exits 0, names what is missing and the command that brings it on stderr, writes
every output the build declares (the page, marked as a stand-in, and empty scripts, styles
and source maps), and a depfile naming a file that does not exist, so that ninja runs it
again on the next build. Then a real primd with that folder as --web-root answers / with
200 and the stand-in page.
"""
import os
import shutil
import subprocess
import sys

from checks import check, failures
from daemon import Daemon

MARK = '<meta name="prim-preview" content="not built">'
OUTPUTS = ["index.html", "style.css", "inspector.html", "inspector.css", "prim-client.js",
           "preview.js", "preview.js.map", "inspector.js", "inspector.js.map"]


def build_page(script, out, env):
    outputs = [os.path.join(out, name) for name in OUTPUTS]
    depfile = os.path.join(out, "web.d")
    p = subprocess.run([sys.executable, script, out, depfile, "/path/to/build"] + outputs,
                       capture_output=True, text=True, env=env, check=False)
    print("build-page.py:", p.stderr.strip(), flush=True)
    check(p.returncode == 0, "build-page.py exited %d, expected 0" % p.returncode)
    for path in outputs:
        check(os.path.isfile(path), "no %s" % path)
    with open(depfile, encoding="utf-8") as f:
        deps = f.read().split(":", 1)[1].split()
    check(deps and not any(os.path.exists(d) for d in deps),
          "the depfile names %s: ninja would not run the page build again" % deps)
    with open(os.path.join(out, "index.html"), encoding="utf-8") as f:
        page = f.read()
    check(MARK in page, "index.html is not marked as the stand-in")
    return p.stderr, page


def main(primd, root, out_dir):
    web = os.path.join(out_dir, "web-src")
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(web)
    script = os.path.join(web, "build-page.py")
    shutil.copy(os.path.join(root, "web", "build-page.py"), script)

    out = os.path.join(out_dir, "no-node-modules")
    stderr, page = build_page(script, out, dict(os.environ))
    for text, where in ((stderr, "the build's output"), (page, "the page")):
        check("web/node_modules is missing" in text and "npm ci --prefix web" in text,
              "%s does not say web/node_modules is missing and npm ci --prefix web" % where)
        check("ninja -C /path/to/build" in text, "%s does not say to build again" % where)

    empty = os.path.join(out_dir, "empty-path")
    os.makedirs(empty)
    stderr, page = build_page(script, os.path.join(out_dir, "no-node"),
                              dict(os.environ, PATH=empty))
    for text, where in ((stderr, "the build's output"), (page, "the page")):
        check("node is not installed" in text and "apt-get install nodejs npm" in text,
              "%s does not say node is missing and how to install it" % where)

    with Daemon(primd, out_dir, "primd", "--model", os.path.join(root, "models", "default.json"),
                "--web-root", out) as d:
        status, ctype, body = d.get("/")
        check(status == 200 and ctype.startswith("text/html"),
              "GET /: %d %s, expected 200 text/html" % (status, ctype))
        check(MARK in body and "npm ci --prefix web" in body,
              "GET / is not the stand-in page that says what to do")
    print("primd log:\n" + d.text())
    print("%d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
