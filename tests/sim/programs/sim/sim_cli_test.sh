#!/bin/sh
# loom-sim --virtual: --help documents the mode; CiA 402 (CSP, CST) and MIT actuators reach a
# target with the built-in master (exit 0, "reached"); a silent master trips the drives'
# watchdogs (EMCY 0x8700) and the MIT actuators' 25 ms watchdog (zero torque at the right
# simulated time); the trace holds the MIT frames; bad options exit 2.
set -eu
bin="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
target=0.3,-0.585,-0.3,-2.1,0.4,1.27,1.285

"$bin" --help >"$dir/help"
for opt in --virtual --actuators --mit-models --target --silent-at --trace; do
  grep -q -- "$opt" "$dir/help" || fail "--help lacks $opt"
done

for extra in "--actuators cia402" "--actuators cia402 --mode cst" "--actuators mit"; do
  # shellcheck disable=SC2086
  "$bin" --virtual $extra --target $target --move-time 1 --duration 1.5 --print-every 0 >"$dir/out" 2>&1 ||
    { cat "$dir/out"; fail "$extra: exit status $?"; }
  grep -q "reached, <" "$dir/out" || { cat "$dir/out"; fail "$extra: target not reached"; }
done

# MIT, master silent from 0.5 s: its last command is sent at 0.499 s, the watchdog fires at the
# first 100 us substep more than 25 ms later, 0.5241 s, on all seven joints.
"$bin" --virtual --actuators mit --silent-at 0.5 --duration 0.6 --print-every 0 --trace "$dir/trace.log" \
  >"$dir/out" 2>&1 || { cat "$dir/out"; fail "MIT silent: exit status $?"; }
[ "$(grep -c 'WATCHDOG t = 0.5241 s' "$dir/out")" -eq 7 ] || { cat "$dir/out"; fail "MIT watchdog not at 0.5241 s x7"; }
grep -q "zero torque" "$dir/out" || fail "MIT watchdog behaviour not reported"
grep -q '^(0.001000) can0 001#FFFFFFFFFFFFFFFC$' "$dir/trace.log" || fail "trace lacks enter-motor-mode to motor 1"
grep -q '^(0.001000) can0 000#01' "$dir/trace.log" || fail "trace lacks the reply of motor 1 on ID 0"
grep -q ' 080#' "$dir/trace.log" && fail "SYNC on an MIT bus"

# CiA 402, master silent: EMCY 0x8700 (SYNC lost) and the fault reaction from every drive.
"$bin" --virtual --silent-at 0.5 --duration 0.6 --print-every 0 >"$dir/out" 2>&1 ||
  { cat "$dir/out"; fail "CiA 402 silent: exit status $?"; }
[ "$(grep -c 'code 0x8700 (SYNC lost)' "$dir/out")" -eq 7 ] || { cat "$dir/out"; fail "not 7 EMCY 0x8700"; }

# Errors: exit status 2 with a reason.
set +e
"$bin" --virtual --actuators ethercat >"$dir/out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "bad --actuators exited $rc"
"$bin" --virtual vcan0 >"$dir/out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "--virtual with an interface exited $rc"
"$bin" >"$dir/out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "no interface and no --virtual exited $rc"
"$bin" --virtual --mit-models AK80-9,AK10-9 >"$dir/out" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "two MIT models exited $rc"
set -e
echo "loom-sim --virtual CLI ok"
