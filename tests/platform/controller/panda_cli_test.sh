#!/bin/sh
# loom-panda: --help names the options; a missing CAN interface gives exit
# status 3 and a message that names the interface and suggests scripts/vcan;
# bad arguments (a point beyond the arm's reach among them) give exit status 2
# with a reason; SIGTERM and SIGINT stop a --virtual run cleanly. No bus is needed.
set -u
bin="$1"
out=/tmp/loom-panda-cli.$$
"$bin" --help >"$out" 2>&1 || { echo "FAIL: --help exited non-zero"; cat "$out"; exit 1; }
for opt in --bus --virtual --targets --targets-file --base --speed --duration --period-us --json --set \
  --no-sync-counter; do
  grep -q -- "$opt" "$out" || { echo "FAIL: --help lacks $opt"; exit 1; }
done
"$bin" --no-rt --bus loomnosuch0,loomnosuch1 >"$out" 2>&1
rc=$?
[ $rc -eq 3 ] || { echo "FAIL: missing interface exited $rc, expected 3"; cat "$out"; exit 1; }
grep -q "cannot open CAN interface loomnosuch0" "$out" || { echo "FAIL: no interface name in the error"; cat "$out"; exit 1; }
grep -q "scripts/vcan" "$out" || { echo "FAIL: no scripts/vcan hint"; cat "$out"; exit 1; }
grep -q "plan fits" "$out" || { echo "FAIL: the bus plan was not printed first"; cat "$out"; exit 1; }
grep -q "panda_joint1 .* frames: 7 B FD" "$out" || { echo "FAIL: set-points without the SYNC counter by default"; cat "$out"; exit 1; }
# --no-sync-counter: plain CiA 402 set-points (6-byte RPDO1), for drives without object 0x2F00.
"$bin" --no-rt --no-sync-counter --bus loomnosuch0,loomnosuch1 >"$out" 2>&1
grep -q "panda_joint1 .* frames: 6 B FD" "$out" || { echo "FAIL: --no-sync-counter kept the counter"; cat "$out"; exit 1; }
"$bin" --no-rt --targets no-such-cubby >"$out" 2>&1
rc=$?
[ $rc -eq 2 ] || { echo "FAIL: unknown cubby exited $rc, expected 2"; exit 1; }
grep -q "unknown target 'no-such-cubby'" "$out" || { echo "FAIL: no reason for the unknown cubby"; cat "$out"; exit 1; }
"$bin" --no-rt --targets '1.5,0,0.5' >"$out" 2>&1
rc=$?
[ $rc -eq 2 ] || { echo "FAIL: a point beyond the reach exited $rc, expected 2"; cat "$out"; exit 1; }
grep -q "target 1.5,0,0.5 is 1.509 m from the shoulder (robot frame); the Panda's TCP reaches at most 1.019 m" "$out" ||
  { echo "FAIL: no reason for the point beyond the reach"; cat "$out"; exit 1; }
"$bin" --no-rt --speed fast >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: bad --speed accepted"; exit 1; }
"$bin" --no-rt --set no_such_parameter=1 >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: unknown --set name accepted"; cat "$out"; exit 1; }
grep -q "collision.k_b" "$out" || { echo "FAIL: the --set error does not list the names"; cat "$out"; exit 1; }
"$bin" --no-rt --set collision.k_b=much >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: a --set value that is not a number accepted"; cat "$out"; exit 1; }
# SIGTERM and SIGINT alike stop a run cleanly (a stop request: safe stop, then the drives'
# quick stop, exit 0), also as a background job of this non-interactive shell, which starts
# with SIGINT ignored. The virtual bus needs no kernel CAN stack.
tour=front-mid-left,left-high,front-low-right,right-high,front-mid-left,left-high,front-low-right,right-high
for sig in TERM INT; do
  rm -f "$out"
  "$bin" --no-rt --virtual --targets $tour >"$out" 2>&1 &
  pid=$!
  n=0
  until grep -q ": moving" "$out" 2>/dev/null; do  # (a hang guard, not a timing check)
    n=$((n + 1))
    [ $n -le 1200 ] && kill -0 $pid 2>/dev/null || { kill -KILL $pid 2>/dev/null; echo "FAIL: SIG$sig: no motion"; cat "$out"; exit 1; }
    sleep 0.05
  done
  kill -$sig $pid
  wait $pid
  rc=$?
  grep -q "loom-panda: SIG$sig received" "$out" || { echo "FAIL: SIG$sig not reported (the tour may have ended first)"; cat "$out"; exit 1; }
  [ $rc -eq 0 ] || { echo "FAIL: SIG$sig: exit status $rc, expected 0"; cat "$out"; exit 1; }
  grep -q "summary: stopped on request" "$out" || { echo "FAIL: SIG$sig: not stopped on request"; cat "$out"; exit 1; }
done
"$bin" --frobnicate >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: unknown option accepted"; exit 1; }
rm -f "$out"
echo "loom-panda CLI ok"
