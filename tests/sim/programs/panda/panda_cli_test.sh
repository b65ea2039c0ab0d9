#!/bin/sh
# loom-panda: --help names the options; an MIT plan that does not fit is refused (exit 2);
# a missing CAN interface gives exit
# status 3 and a message that names the interface and suggests scripts/vcan;
# bad arguments (a point beyond the arm's reach among them) give exit status 2
# with a reason; a DCF (--dcf) naming another vendor fails the start-up with both
# vendor-IDs named and every drive sent to pre-operational, one the parser refuses
# gives exit 2 with its line; SIGTERM and SIGINT stop a --virtual run cleanly. No bus
# is needed.
set -u
bin="$1"
out=/tmp/loom-panda-cli.$$
"$bin" --help >"$out" 2>&1 || { echo "FAIL: --help exited non-zero"; cat "$out"; exit 1; }
for opt in --bus --virtual --targets --targets-file --base --speed --duration --period-us --json --set --dcf \
  --no-sync-counter --actuators --buses; do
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
"$bin" --no-rt --actuators stepper >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: --actuators stepper accepted"; cat "$out"; exit 1; }
# MIT actuators are classic CAN: seven commands and replies do not fit two buses at 1 kHz (the plan says so).
"$bin" --no-rt --actuators mit --bus loomnosuch0,loomnosuch1 >"$out" 2>&1
rc=$?
[ $rc -eq 2 ] || { echo "FAIL: an MIT plan on two buses at 1 kHz exited $rc, expected 2"; cat "$out"; exit 1; }
grep -q "does not fit" "$out" || { echo "FAIL: no reason for the MIT plan that does not fit"; cat "$out"; exit 1; }
"$bin" --no-rt --speed fast >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: bad --speed accepted"; exit 1; }
"$bin" --no-rt --set no_such_parameter=1 >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: unknown --set name accepted"; cat "$out"; exit 1; }
grep -q "collision.k_b" "$out" || { echo "FAIL: the --set error does not list the names"; cat "$out"; exit 1; }
"$bin" --no-rt --set collision.k_b=much >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: a --set value that is not a number accepted"; cat "$out"; exit 1; }
dcf=/tmp/loom-panda-cli-dcf.$$
printf '[1018sub1]\nObjectType=0x7\nDataType=0x0007\nAccessType=ro\nDefaultValue=0x0000009A\n' >"$dcf"
"$bin" --no-rt --virtual --targets front-mid-left --dcf "2=$dcf" >"$out" 2>&1
rc=$?
virtual=yes
if grep -q "needs the simulated arm" "$out"; then
  virtual=no
  echo "(--virtual not in this build: the --dcf start-up and signal checks are left to the host build)"
else
  [ $rc -eq 1 ] || { echo "FAIL: a DCF naming another vendor exited $rc, expected 1"; cat "$out"; exit 1; }
  grep -q "panda_joint2 (node 2 on virtual0) is not the device expected: vendor-ID 0x1018:01 is 0x4C4F4F4D, expected 0x0000009A" "$out" ||
    { echo "FAIL: no named identity mismatch"; cat "$out"; exit 1; }
  grep -q "sent NMT enter pre-operational" "$out" || { echo "FAIL: pre-operational not reported"; cat "$out"; exit 1; }
  grep -q "drives never enabled" "$out" || { echo "FAIL: the summary claims the drives were stopped"; cat "$out"; exit 1; }
fi
printf '[6060]\nDataType=0x0002\nAccessType=rw\nParameterValue=zz\n' >"$dcf"
"$bin" --no-rt --dcf "$dcf" >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: a DCF with a bad number accepted"; cat "$out"; exit 1; }
grep -q "$dcf:1: not a number" "$out" || { echo "FAIL: the DCF error does not name its line"; cat "$out"; exit 1; }
rm -f "$dcf"
# SIGTERM and SIGINT alike stop a run cleanly (a stop request: safe stop, then the drives'
# quick stop, exit 0), also as a background job of this non-interactive shell, which starts
# with SIGINT ignored. The virtual bus needs no kernel CAN stack.
tour=front-mid-left,left-high,front-low-right,right-high,front-mid-left,left-high,front-low-right,right-high
for sig in TERM INT; do
  [ $virtual = yes ] || break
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
