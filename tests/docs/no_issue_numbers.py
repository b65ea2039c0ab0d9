#!/usr/bin/env python3
"""No issue numbers anywhere in the tree (code, help text, docs): a reader has no issue tracker.

usage: no_issue_numbers.py ROOT

Fails listing every line of a tracked text file that cites one of the project's issues: the
word issue followed by a number, a number after '#' in parentheses, or helper- and a number.
References to other projects' issue trackers, named as such on the same line (a URL, the
project's name), are sources and allowed.
"""
import os
import re
import subprocess
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else "."
PATTERN = re.compile(r"\bissues? ?#?\d+|\(#\d+\)|\bhelper[-_]\d+\b", re.IGNORECASE)
# Another project's tracker, named on the same line.
EXTERNAL = re.compile(r"github\.com|menagerie|robotics-toolbox|rtb-|\bPR #|issues/\d+", re.IGNORECASE)
SKIP_DIRS = {".git", "build", "out"}
TEXT = (".cpp", ".hpp", ".h", ".c", ".txt", ".cmake", ".md", ".py", ".sh", ".json", ".in", ".ld", ".scene",
        ".list", ".xml", ".yml", ".yaml", "")


def files():
    try:
        out = subprocess.run(["git", "-C", ROOT, "ls-files"], capture_output=True, text=True, check=True).stdout
        return [os.path.join(ROOT, f) for f in out.splitlines()]
    except (OSError, subprocess.CalledProcessError):
        found = []
        for d, dirs, fs in os.walk(ROOT):
            dirs[:] = [x for x in dirs if x not in SKIP_DIRS]
            found += [os.path.join(d, f) for f in fs]
        return found


hits = []
for path in files():
    if os.path.splitext(path)[1] not in TEXT or not os.path.isfile(path):
        continue
    try:
        lines = open(path, encoding="utf-8").read().splitlines()
    except (UnicodeDecodeError, OSError):
        continue
    for n, line in enumerate(lines, 1):
        if PATTERN.search(line) and not EXTERNAL.search(line):
            hits.append(f"{os.path.relpath(path, ROOT)}:{n}: {line.strip()[:160]}")
if hits:
    print("issue numbers in the tree (history goes to git log and CHANGELOG.md):")
    print("\n".join(hits))
    sys.exit(1)
print("no issue numbers in the tree")
