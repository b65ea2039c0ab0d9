#!/usr/bin/env python3
"""loom-panda --virtual --log writes replay data beside its CSV; loom-replay makes the same data
from the CSV alone: the same samples (times, joints, link poses, clearances) to the written
precision, no limit ratios (null), the goal inferred; bad input gets a clear error and exit 1 or 2.
Usage: replay_cli_test.py LOOM_PANDA LOOM_REPLAY
"""
import json
import os
import subprocess
import sys
import tempfile

failures = 0


def check(ok, what, detail=""):
    global failures
    print("%s %s%s" % ("ok  " if ok else "FAIL", what, ": " + detail if detail else ""))
    failures += 0 if ok else 1


def main():
    panda, replay = sys.argv[1], sys.argv[2]
    tmp = tempfile.mkdtemp()
    csv = os.path.join(tmp, "arm.csv")
    tour = "front-mid-left,left-high"
    p = subprocess.run([panda, "--virtual", "--targets", tour, "--log", csv], capture_output=True, text=True)
    check(p.returncode == 0, "loom-panda --virtual --log runs the tour", p.stderr[-300:])
    own_path = os.path.join(tmp, "arm.replay.json")
    check("replay data: %s" % own_path in p.stdout, "loom-panda names its replay data")
    own = json.load(open(own_path))
    out = os.path.join(tmp, "from-csv.replay.json")
    r = subprocess.run([replay, csv, "--targets", tour, "--out", out], capture_output=True, text=True)
    check(r.returncode == 0 and out in r.stdout, "loom-replay writes replay data from the CSV", r.stderr)
    made = json.load(open(out))
    a, b = own["samples"], made["samples"]
    check(a["count"] == b["count"] and a["t"] == b["t"], "the same samples, at the same times",
          "%d and %d" % (a["count"], b["count"]))
    n = min(a["count"], b["count"])

    def worst(key):
        return max(abs(x - y) for i in range(n) for x, y in zip(a[key][i], b[key][i]))
    # The CSV carries 9 significant digits of q, the JSON 5 decimals of a joint and 4 of a
    # position: equal but for the last digit's rounding.
    check(worst("q") <= 1.1e-5, "the same joint positions", "%.1e rad" % worst("q"))
    check(worst("pose") <= 2e-4, "the same link poses", "%.1e" % worst("pose"))
    check(worst("clearance") <= 2e-4, "the same covering-sphere clearances", "%.1e m" % worst("clearance"))
    check(all(v is None for v in b["velocity_ratio"] + b["jerk_ratio"]), "no limit ratios from a CSV (null)")
    check(any(v is not None and v > 0 for v in a["velocity_ratio"]), "loom-panda's data has them")
    # loom-panda's goal is the controller's (-1 once the tour is done); loom-replay's is inferred.
    check(b["goal"][0] == 0 and b["goal"][-1] == 1 and max(a["goal"]) == 1,
          "the goal is inferred along the tour", "%s .. %s" % (b["goal"][0], b["goal"][-1]))
    check([t["name"] for t in made["targets"]] == tour.split(","), "the tour's targets")
    bad = subprocess.run([replay, csv, "--targets", "no-such-cubby"], capture_output=True, text=True)
    check(bad.returncode == 2 and "no cubby called 'no-such-cubby'" in bad.stderr, "an unknown cubby: exit 2")
    header_only = os.path.join(tmp, "bad.csv")
    with open(header_only, "w") as f:
        f.write("time,a,b\n1,2,3\n")
    bad = subprocess.run([replay, header_only], capture_output=True, text=True)
    check(bad.returncode == 1 and "no columns t_s and q1..q7" in bad.stderr, "a CSV without t_s, q1..q7: exit 1")
    help_text = subprocess.run([replay, "--help"], capture_output=True, text=True)
    check(help_text.returncode == 0 and help_text.stdout.startswith("usage: loom-replay"), "--help")
    print("all checks held" if failures == 0 else "%d check(s) failed" % failures)
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
