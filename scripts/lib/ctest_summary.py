#!/usr/bin/env python3
"""The summary scripts/test prints, from ctest's own records.

  ctest_summary.py preset NAME JUNIT TESTS_JSON NOT_BUILT_LABELS SECONDS OUT_JSON
      One preset: JUNIT is ctest's --output-junit file of the run, TESTS_JSON
      `ctest --show-only=json-v1` of the preset without label filters (every
      registered test, with its labels and DISABLED property). Prints the
      preset's counts and every skipped, not-built or left-out test by name
      with its reason; writes the counts to OUT_JSON.
  ctest_summary.py total OUT_JSON...
      Adds the presets' counts up and prints the total line.

Categories (each test in exactly one):
  passed     ran and passed
  failed     ran and failed (or timed out)
  skipped    ran and exited with its SKIP_RETURN_CODE (77): what it needs is
             missing here, the reason is the SKIP line of its output
  not built  registered but disabled: not built in this preset (bare metal
             builds only the tests labelled portable; LOOM_TEST_LABELS_NOT_BUILT)
  left out   built, not run by this scripts/test invocation (label extended:
             scripts/test --extended runs them)
"""
import json
import sys
import xml.etree.ElementTree as ET


def labels_of(test):
    for p in test.get("properties", []):
        if p["name"] == "LABELS":
            return list(p["value"])
    return []


def disabled(test):
    return any(p["name"] == "DISABLED" and p["value"] for p in test.get("properties", []))


def skip_reason(case):
    out = case.findtext("system-out") or ""
    lines = [l.strip() for l in out.splitlines() if "SKIP" in l]
    if lines:
        reason = lines[-1]
        for prefix in ("[vcan] SKIP:", "SKIP:", "SKIPPED:"):
            if reason.startswith(prefix):
                reason = reason[len(prefix):].strip()
        return reason
    sk = case.find("skipped")
    return (sk.get("message") if sk is not None else "") or "exit code 77, no SKIP line printed"


def not_built_reason(labels, not_built_labels):
    if "host_only" in labels:
        return "bare metal builds only the tests labelled portable (no files, no OS); the host presets run it"
    hit = [l for l in labels if l in not_built_labels]
    if hit:
        where = "the host presets" if hit == ["sim"] else "the release preset"
        return f"label {hit[0]} is not built in this preset (LOOM_TEST_LABELS_NOT_BUILT); {where} runs it"
    return "DISABLED in its CMakeLists.txt"


def preset(name, junit, tests_json, not_built_labels, seconds, out_json):
    registered = json.load(open(tests_json)).get("tests", [])
    not_built_labels = [l for l in not_built_labels.split(";") if l]
    cases = {}
    try:
        root = ET.parse(junit).getroot()
        for c in root.iter("testcase"):
            cases[c.get("name")] = c
    except (OSError, ET.ParseError) as e:
        print(f"  (no JUnit file {junit}: {e})")
    passed, failed, skipped, not_built, left_out = [], [], [], [], []
    for t in registered:
        n = t["name"]
        labels = labels_of(t)
        if disabled(t):
            not_built.append((n, not_built_reason(labels, not_built_labels)))
            continue
        c = cases.get(n)
        if c is None:
            why = "label extended: scripts/test --extended runs it" if "extended" in labels else \
                  "excluded by scripts/test's label filter"
            left_out.append((n, why))
            continue
        status = c.get("status")
        if status == "run":
            passed.append(n)
        elif status == "notrun" and c.find("skipped") is not None and \
                "SKIP_RETURN_CODE" in (c.find("skipped").get("message") or ""):
            skipped.append((n, skip_reason(c)))
        else:
            failed.append(n)
    # A test ctest ran that is not registered (cannot happen) still counts.
    for n, c in cases.items():
        if n not in {t["name"] for t in registered}:
            (passed if c.get("status") == "run" else failed).append(n)
    counts = {"preset": name, "passed": len(passed), "failed": len(failed), "skipped": len(skipped),
              "not_built": len(not_built), "left_out": len(left_out), "seconds": int(seconds)}
    json.dump(counts, open(out_json, "w"))
    line = (f"{name}: {len(passed)} passed, {len(failed)} failed, {len(skipped)} skipped, "
            f"{len(not_built)} not built")
    if left_out:
        line += f", {len(left_out)} left out"
    print(f"[loom] {line}, {int(seconds)} s")
    for n in failed:
        print(f"    FAILED     {n}")
    for n, why in skipped:
        print(f"    skipped    {n}: {why}")
    for group, title in ((not_built, "not built"), (left_out, "left out")):
        by_reason = {}
        for n, why in group:
            by_reason.setdefault(why, []).append(n)
        for why, names in by_reason.items():
            if len(names) > 1:
                why = why.replace("the host presets run it", "the host presets run them").replace(
                    "preset runs it", "preset runs them").replace("--extended runs it", "--extended runs them")
            print(f"    {title:<10} {', '.join(names)}: {why}")


def total(files):
    keys = ("passed", "failed", "skipped", "not_built", "left_out")
    s = {k: 0 for k in keys}
    for f in files:
        c = json.load(open(f))
        for k in keys:
            s[k] += c[k]
    line = f"total: {s['passed']} passed, {s['failed']} failed, {s['skipped']} skipped, {s['not_built']} not built"
    if s["left_out"]:
        line += f", {s['left_out']} left out"
    print(line)


if __name__ == "__main__":
    if len(sys.argv) == 8 and sys.argv[1] == "preset":
        preset(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], float(sys.argv[6]), sys.argv[7])
    elif len(sys.argv) >= 3 and sys.argv[1] == "total":
        total(sys.argv[2:])
    else:
        sys.exit(__doc__)
