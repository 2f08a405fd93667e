#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""build-page.py - what meson runs to build the preview client: build.mjs under node when
node and web/node_modules are there, and otherwise a stand-in that says what is missing and
how to get it, both on the build's output and on the page primd then serves at /.

    python3 build-page.py OUTDIR DEPFILE BUILD_ROOT OUTPUT...

Both are looked for each time the page is built, not when the build is configured, so a
build configured before `npm ci --prefix web` builds the real page on the first `ninja`
after it, without a new `meson setup`. The stand-in writes every OUTPUT (an install still
finds its files) and a depfile naming a file that never exists, so that ninja runs this
again on every build, says again what is missing, and builds the real page as soon as it
can. Exit code 0 either way: the C parts build and work without the page.
"""
import html
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
MARK = '<meta name="prim-preview" content="not built">'  # tests/e2e look for it


def missing_parts():
    """What the page build lacks, as (what, how to get it) pairs; node's path or None."""
    node = shutil.which("node") or shutil.which("nodejs")
    missing = []
    if node is None:
        missing.append(("node is not installed (Debian)", "apt-get install nodejs npm"))
    if not os.path.isfile(os.path.join(HERE, "node_modules", "esbuild", "package.json")):
        missing.append(("web/node_modules is missing (three.js, plotly, esbuild)",
                        "npm ci --prefix web"))
    return node, missing


def stand_in(outdir, depfile, build_dir, outputs, missing):
    lines = ["%s: %s" % (what, how) for what, how in missing]
    print("web: the preview client (primd's page at /) is not built: %s. Then build again "
          "(ninja -C %s); `bash tools/dev.sh run` does all of it. Until then / answers with "
          "a page that says so." % ("; ".join(lines), build_dir), file=sys.stderr)
    items = "\n".join("    <li>%s: <code>%s</code></li>" % (html.escape(what), html.escape(how))
                      for what, how in missing)
    page = """<!doctype html>
<html lang="en">
<head>
  <meta charset="utf-8">
  %s
  <title>prim preview: not built</title>
</head>
<body>
  <h1>The preview client is not built</h1>
  <p>primd is running; the page it serves here was left by a build that could not make the
  preview client (web/ in the source tree):</p>
  <ul>
%s
  </ul>
  <p>Then build again (<code>ninja -C %s</code>) and reload this page; <code>bash tools/dev.sh
  run</code> does all of it. The stream, <a href="/healthz">/healthz</a>,
  <a href="/metrics">/metrics</a> and <a href="/v1/model">/v1/model</a> work without it.</p>
</body>
</html>
""" % (MARK, items, html.escape(build_dir))
    for out in outputs:
        name = os.path.basename(out)
        if name.endswith(".html"):
            text = page
        elif name.endswith(".map"):
            text = '{"version":3,"sources":[],"names":[],"mappings":""}\n'
        elif name.endswith(".js"):
            text = "// The preview client is not built: see index.html.\n"
        else:
            text = "/* The preview client is not built: see index.html. */\n"
        with open(out, "w", encoding="utf-8") as f:
            f.write(text)
    never = os.path.join(os.path.abspath(outdir), ".preview-not-built")
    with open(depfile, "w", encoding="utf-8") as f:
        f.write("%s: %s\n" % (os.path.abspath(outputs[0]).replace(" ", "\\ "),
                              never.replace(" ", "\\ ")))


def main(argv):
    if len(argv) < 4:
        print("usage: build-page.py OUTDIR DEPFILE BUILD_ROOT OUTPUT...", file=sys.stderr)
        return 2
    outdir, depfile, build_dir, outputs = argv[0], argv[1], argv[2], argv[3:]
    node, missing = missing_parts()
    if not missing:
        os.execv(node, [node, os.path.join(HERE, "build.mjs"), outdir, depfile])
    os.makedirs(outdir, exist_ok=True)
    stand_in(outdir, depfile, build_dir, outputs, missing)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
