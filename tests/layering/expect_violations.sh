#!/bin/sh
# expect_violations.sh PYTHON CHECKER FIXTURE N: the checker must exit 1 and
# report exactly N violations on the fixture tree.
out=$("$1" "$2" "$3")
rc=$?
printf '%s\n' "$out"
[ "$rc" -eq 1 ] || { echo "FAIL: the checker exited $rc on the fixture, expected 1"; exit 1; }
printf '%s\n' "$out" | grep -qx "$4 include(s) run up the layers" \
  || { echo "FAIL: expected $4 violations on the fixture"; exit 1; }
echo "the checker names all $4 planted violations"
