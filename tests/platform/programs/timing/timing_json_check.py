#!/usr/bin/env python3
"""Runs loom-timing and checks its exit status and its JSON line, never its numbers' size.

usage: timing_json_check.py [--vs-cyclictest] PROGRAM ARGS...
       timing_json_check.py --usage-error PROGRAM ARGS...

Passes if the program exits 0 and its last line is a JSON object whose "loom"
summary has samples and finite quantiles; with --vs-cyclictest also a
"cyclictest" summary with as many samples and a finite, positive "ratio_p99"
(null means the comparison did not happen); without it "cyclictest" and
"ratio_p99" are null. --usage-error: the arguments are wrong, so the program
must exit 2 with a message naming the problem on stderr (not crash, not run).
"""
import json
import math
import subprocess
import sys


def fail(msg, out=""):
    print(out)
    print(f"FAIL: {msg}")
    sys.exit(1)


def check_summary(name, s):
    if not isinstance(s, dict):
        fail(f'"{name}" is not an object: {s!r}')
    for k in ("p50_us", "p99_us", "p999_us", "max_us", "mean_us", "samples"):
        v = s.get(k)
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            fail(f'"{name}.{k}" is not a finite number >= 0: {v!r}')
    if s["samples"] <= 0:
        fail(f'"{name}" has no samples')
    if not s["p50_us"] <= s["p99_us"] <= s["p999_us"] <= s["max_us"]:
        fail(f'"{name}" quantiles out of order: {s}')


def main():
    args = sys.argv[1:]
    vs = args and args[0] == "--vs-cyclictest"
    usage_error = args and args[0] == "--usage-error"
    if vs or usage_error:
        args = args[1:]
    p = subprocess.run(args, capture_output=True, text=True, timeout=60)
    out = p.stdout + p.stderr
    if usage_error:
        if p.returncode != 2 or "loom-timing:" not in p.stderr:
            fail(f"expected exit status 2 and a message on stderr, got {p.returncode}", out)
        print(p.stderr.strip())
        print("OK")
        return
    if p.returncode != 0:
        fail(f"exit status {p.returncode}", out)
    lines = [l for l in p.stdout.splitlines() if l.strip()]
    if not lines:
        fail("no output", out)
    try:
        j = json.loads(lines[-1])
    except json.JSONDecodeError as e:
        fail(f"last line is not JSON ({e}): {lines[-1]!r}", out)
    check_summary("loom", j.get("loom"))
    if vs:
        check_summary("cyclictest", j.get("cyclictest"))
        if j["cyclictest"]["samples"] != j["loom"]["samples"]:
            fail(f'cyclictest ran {j["cyclictest"]["samples"]} loops, loom {j["loom"]["samples"]} cycles')
        r = j.get("ratio_p99")
        if not isinstance(r, (int, float)) or not math.isfinite(r) or r <= 0:
            fail(f'"ratio_p99" is not a finite ratio > 0: {r!r}', out)
    else:
        if j.get("cyclictest") is not None or j.get("ratio_p99") is not None:
            fail(f'without --vs-cyclictest "cyclictest" and "ratio_p99" must be null: {lines[-1]}')
    for k in ("period_us", "late_cycles"):
        if not isinstance(j.get(k), int):
            fail(f'"{k}" is not an integer: {j.get(k)!r}')
    print(lines[-1])
    print("OK")


if __name__ == "__main__":
    main()
