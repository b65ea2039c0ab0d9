#!/bin/sh
# loom-faults: --help, --list, bad arguments, one case's table row, and --json with two short soaks
# (each seed's result and the worst over them).
set -u
prog="$1"
fail() { echo "FAIL: $*"; exit 1; }
$prog --help | grep -q "usage: loom-faults" || fail "--help"
$prog --list | grep -q "^bus-drop-1 " || fail "--list lacks bus-drop-1"
$prog --bogus >/dev/null 2>&1; [ $? -eq 2 ] || fail "a bad argument must exit 2"
$prog --case no-such-case >/dev/null 2>&1; [ $? -eq 2 ] || fail "an unknown case must exit 2"
out=$($prog --quiet --case bus-drop-0.1) || fail "bus-drop-0.1 did not pass"
echo "$out" | grep -q "^| fault | injected | expected | outcome | worst invariant | result |" || fail "no table header"
echo "$out" | grep -q "0.1 % of all frames dropped.*| pass |" || fail "no passing row: $out"
$prog --seed 3-1 >/dev/null 2>&1; [ $? -eq 2 ] || fail "a backwards seed range must exit 2"
$prog --seed x >/dev/null 2>&1; [ $? -eq 2 ] || fail "a bad seed must exit 2"
# Two seeds: each seed's soak and the table of the worst over them; with --json one object instead.
out=$($prog --quiet --case bus-clean --soak 2000 --seed 4,6) || fail "bus-clean + two short soaks did not pass"
echo "$out" | grep -q "^| limit | worst over the seeds | seed |" || fail "no worst-over-seeds table: $out"
out=$($prog --quiet --case bus-clean --soak 2000 --seed 4,6 --json) || fail "bus-clean + two short soaks did not pass (--json)"
[ "$(echo "$out" | wc -l)" -eq 1 ] || fail "--json printed more than its one line: $out"
if command -v python3 >/dev/null; then
  echo "$out" | tail -n 1 | python3 -c '
import json, sys
j = json.load(sys.stdin)
assert j["pass"] is True, j["pass"]
assert [c["id"] for c in j["cases"]] == ["bus-clean"]
assert j["passed"] == 1 and j["failed"] == 0
assert j["soak"] is None  # (set only when exactly one seed ran)
runs = j["soaks"]
assert [r["seed"] for r in runs] == [4, 6], runs
assert all(r["pass"] and r["cycles"] >= 2000 for r in runs), runs
w = j["soak_worst"]
for k in ("command_velocity_ratio", "command_acceleration_ratio", "command_jerk_ratio", "sim_velocity_ratio"):
    assert w[k]["value"] == max(r["invariants"][k] for r in runs), k
    assert w[k]["seed"] in (4, 6)
for k in ("command_position_margin_rad", "sim_position_margin_rad"):
    assert w[k]["value"] == min(r["invariants"][k] for r in runs), k
' || fail "the --json line is not the results: $(echo "$out" | tail -n 1)"
fi
echo "ok"
