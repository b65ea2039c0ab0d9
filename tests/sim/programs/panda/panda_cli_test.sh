#!/bin/sh
# loom-panda: --help names the options; a missing CAN interface gives exit
# status 3 and a message that names the interface and suggests scripts/vcan;
# bad arguments (a point beyond the arm's reach among them) give exit status 2
# with a reason; a DCF (--dcf) naming another vendor fails the start-up with both
# vendor-IDs named and every drive sent to pre-operational, one the parser refuses
# gives exit 2 with its line. No bus is needed.
set -u
bin="$1"
out=/tmp/loom-panda-cli.$$
"$bin" --help >"$out" 2>&1 || { echo "FAIL: --help exited non-zero"; cat "$out"; exit 1; }
for opt in --bus --virtual --targets --targets-file --base --speed --duration --period-us --json --set --dcf; do
  grep -q -- "$opt" "$out" || { echo "FAIL: --help lacks $opt"; exit 1; }
done
"$bin" --no-rt --bus loomnosuch0,loomnosuch1 >"$out" 2>&1
rc=$?
[ $rc -eq 3 ] || { echo "FAIL: missing interface exited $rc, expected 3"; cat "$out"; exit 1; }
grep -q "cannot open CAN interface loomnosuch0" "$out" || { echo "FAIL: no interface name in the error"; cat "$out"; exit 1; }
grep -q "scripts/vcan" "$out" || { echo "FAIL: no scripts/vcan hint"; cat "$out"; exit 1; }
grep -q "plan fits" "$out" || { echo "FAIL: the bus plan was not printed first"; cat "$out"; exit 1; }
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
dcf=/tmp/loom-panda-cli-dcf.$$
printf '[1018sub1]\nObjectType=0x7\nDataType=0x0007\nAccessType=ro\nDefaultValue=0x0000009A\n' >"$dcf"
"$bin" --no-rt --virtual --targets front-mid-left --dcf "2=$dcf" >"$out" 2>&1
rc=$?
if grep -q "needs the simulated arm" "$out"; then
  echo "(--virtual not in this build: the --dcf start-up check is left to the host build)"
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
"$bin" --frobnicate >"$out" 2>&1
[ $? -eq 2 ] || { echo "FAIL: unknown option accepted"; exit 1; }
rm -f "$out"
echo "loom-panda CLI ok"
