#!/usr/bin/env python3
"""Writes one self-contained replay page (HTML) from the replay data of Panda runs.

Usage: make_page.py --three DIR --out PAGE.html [--title TEXT] INPUT...
  INPUT   a *.replay.json file (loom-panda --log, loom-paper cubbies --pair / speeds --out,
          loom-faults --out write them beside their CSVs; format: docs/replay.md), or a
          folder: every *.replay.json in it, in name order. Several runs make one page with
          a toggle between them.
  --three the three.js package folder (node_modules/three, from scripts/replay's npm install)

three.js (build/three.core.js and build/three.module.js) is inlined as two ES modules in the
page's import map (data: URLs), the viewer (viewer.js, viewer.css, viewer.html beside this
file) and the runs' data beside it, so the page opens from the file system with no server and
nothing to fetch. Host tool, standard library only.
"""
import argparse
import base64
import glob
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FORMAT, VERSION = "loom-replay", 1
# Keys a run must have for the viewer (docs/replay.md).
RUN_KEYS = ("run", "sample_period_s", "frames", "capsules", "spheres", "walls", "targets", "events", "samples")
SAMPLE_KEYS = ("count", "t", "goal", "q", "pose", "clearance", "min_clearance", "ee", "speed",
               "velocity_ratio", "acceleration_ratio", "jerk_ratio")


def fail(message):
    print("replay: " + message, file=sys.stderr)
    sys.exit(1)


def inputs_of(paths):
    files = []
    for p in paths:
        if os.path.isdir(p):
            found = sorted(glob.glob(os.path.join(p, "*.replay.json")))
            if not found:
                fail("%s holds no *.replay.json (write one with loom-panda --log, loom-paper --out or "
                     "loom-faults --out)" % p)
            files += found
        elif os.path.isfile(p):
            files.append(p)
        else:
            fail("no such file or folder: %s" % p)
    return files


def load_run(path):
    try:
        with open(path) as f:
            run = json.load(f)
    except (OSError, ValueError) as e:
        fail("cannot read %s: %s" % (path, e))
    if run.get("format") != FORMAT or run.get("version") != VERSION:
        fail("%s is not loom replay data (format %r version %r; want %r version %d)"
             % (path, run.get("format"), run.get("version"), FORMAT, VERSION))
    missing = [k for k in RUN_KEYS if k not in run] + ["samples." + k for k in SAMPLE_KEYS
                                                      if k not in run.get("samples", {})]
    if missing:
        fail("%s lacks %s" % (path, ", ".join(missing)))
    s = run["samples"]
    n = s["count"]
    if n < 1:
        fail("%s has no samples" % path)
    for k in SAMPLE_KEYS[1:]:
        if len(s[k]) != n:
            fail("%s: samples.%s has %d entries, count says %d" % (path, k, len(s[k]), n))
    if any(len(p) != 7 * len(run["frames"]) for p in s["pose"]):
        fail("%s: a pose row does not hold 7 numbers per frame" % path)
    if not run["run"].get("label"):
        run["run"]["label"] = os.path.basename(path)[: -len(".replay.json")]
    return run


def module_url(source):
    return "data:text/javascript;base64," + base64.b64encode(source.encode("utf-8")).decode("ascii")


def three_modules(three_dir):
    build = os.path.join(three_dir, "build")
    try:
        with open(os.path.join(three_dir, "package.json")) as f:
            version = json.load(f)["version"]
        with open(os.path.join(build, "three.core.js"), encoding="utf-8") as f:
            core = f.read()
        with open(os.path.join(build, "three.module.js"), encoding="utf-8") as f:
            module = f.read()
    except (OSError, ValueError, KeyError) as e:
        fail("three.js not found under %s (%s); scripts/replay installs it" % (three_dir, e))
    # three.module.js imports three.core.js by a relative path, which a data: URL cannot resolve:
    # name it by the import map's key instead.
    relative = "'./three.core.js'"
    if module.count(relative) == 0:
        fail("three %s: build/three.module.js does not import %s; this page generator knows the "
             "layout of three 0.187" % (version, relative))
    module = module.replace(relative, "'three/core'")
    return version, {"imports": {"three/core": module_url(core), "three": module_url(module)}}


def script_safe(text):
    # Inside <script>, "</" could close the element: JSON allows "<\/" for it.
    return text.replace("</", "<\\/")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--three", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("inputs", nargs="+")
    a = ap.parse_args()
    runs = []
    for group in a.inputs:
        loaded = [load_run(p) for p in inputs_of([group])]
        # A folder's runs in their place in the group (a pair's layers 1, 1-2, 1-3; the speeds in order).
        loaded.sort(key=lambda r: (r["run"].get("group", ""), r["run"].get("order", 0)))
        runs += loaded
    version, importmap = three_modules(a.three)
    title = a.title or ("loom replay: " + ", ".join(r["run"]["label"] for r in runs))
    data = {"title": title, "three": version, "runs": runs}

    def read(name):
        with open(os.path.join(HERE, name), encoding="utf-8") as f:
            return f.read()

    html = read("viewer.html")
    escaped_title = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    parts = {
        "@TITLE@": escaped_title,
        "@CSS@": read("viewer.css"),
        "@IMPORTMAP@": script_safe(json.dumps(importmap)),
        "@DATA@": script_safe(json.dumps(data, separators=(",", ":"))),
        "@VIEWER@": script_safe(read("viewer.js")),
    }
    # One pass, so that nothing inserted is taken for a placeholder.
    out, i = [], 0
    while True:
        j = html.find("@", i)
        if j < 0:
            out.append(html[i:])
            break
        key = next((k for k in parts if html.startswith(k, j)), None)
        if key is None:
            out.append(html[i:j + 1])
            i = j + 1
            continue
        out.append(html[i:j])
        out.append(parts[key])
        i = j + len(key)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        f.write("".join(out))
    print("replay: %s (%d run%s: %s; three %s, %.1f MB)"
          % (a.out, len(runs), "" if len(runs) == 1 else "s", ", ".join(r["run"]["label"] for r in runs),
             version, os.path.getsize(a.out) / 1e6))
    return 0


if __name__ == "__main__":
    sys.exit(main())
