#!/bin/sh
# loom-sim's seven simulated drives on vcan0 (run under scripts/vcan, which brings the
# interface up or exits 77), driven by cia402_master.py: a CiA 402 master written from
# CiA 301/402 with python-can alone. It boots the nodes, checks 0x1000 / 0x1018 and a
# wrong-length abort, configures the PDOs and watchdogs, enables and follows a CSP move
# at a 10 ms period (loom-sim in lockstep: one simulated period per SYNC).
set -u
sim="$1"
master="$2"
log=/tmp/loom-python-master.$$
if grep -qa 'libasan\.so' "$sim" 2>/dev/null; then
  echo "SKIP: $sim is built with AddressSanitizer, which cannot run under user-mode Linux; the release build runs this test"
  exit 77
fi
if ! /usr/bin/python3 -c 'import can' 2>/dev/null; then
  echo "SKIP: python-can is not installed for /usr/bin/python3 (Debian python3-can)"
  exit 77
fi
"$sim" --period-us 10000 --duration 600 vcan0 >"$log.sim" 2>&1 &
sim_pid=$!
sleep 1
/usr/bin/python3 "$master" --channel vcan0 --nodes 1-7 --period-us 10000 >"$log" 2>&1
rc=$?
kill "$sim_pid" 2>/dev/null
wait "$sim_pid" 2>/dev/null
cat "$log"
if [ $rc -ne 0 ] || ! tail -n 1 "$log" | grep -q '^result: ok$'; then
  echo "FAIL: the python-can master exited $rc"
  echo "--- loom-sim:"
  tail -n 20 "$log.sim"
  exit 1
fi
rm -f "$log" "$log.sim"
echo "python-can CiA 402 master with loom-sim over vcan ok"
