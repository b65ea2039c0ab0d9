#!/bin/sh
# loom-faults: --help, --list, a bad argument, and one case's table row.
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
echo "ok"
