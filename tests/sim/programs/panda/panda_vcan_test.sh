#!/bin/sh
# loom-sim and loom-panda as two processes on vcan0/vcan1 (run under
# scripts/vcan, which brings the interfaces up or exits 77): the controller
# brings the seven simulated drives up over SocketCAN (NMT, SDO start-up, CiA 402
# enable), starts the tour, is stopped on request after 1.5 s, quick-stops the
# drives and prints its JSON summary last. Under user-mode Linux neither
# process keeps 1 ms (cycles of 30 ms happen), so it runs at a 10 ms period
# and checks the protocol path end to end, not the timing or the tour.
set -u
sim="$1"
panda="$2"
log=/tmp/loom-panda-vcan.$$
. "$(dirname "$0")/../../../support/vcan_programs_check.sh"
"$sim" --fd --period-us 10000 --q0 0,-0.5,0,-2.7,0,3.5,0.785 --duration 600 vcan0 vcan1 >"$log.sim" 2>&1 &
sim_pid=$!
sleep 1
"$panda" --no-rt --period-us 10000 --max-late 0 --bus vcan0,vcan1 --targets front-mid-left,front-low-center --duration 1.5 --json >"$log" 2>&1
rc=$?
kill "$sim_pid" 2>/dev/null
wait "$sim_pid" 2>/dev/null
if [ $rc -ne 0 ]; then
  echo "FAIL: loom-panda exited $rc"
  tail -n 40 "$log"
  echo "--- loom-sim:"
  tail -n 20 "$log.sim"
  exit 1
fi
last=$(tail -n 1 "$log")
case "$last" in
  *'"quick_stopped":true'*) ;;
  *) echo "FAIL: unexpected summary: $last"; tail -n 40 "$log"; exit 1 ;;
esac
grep -q "target 1/2 front-mid-left: moving" "$log" || { echo "FAIL: the drives never came up (no progress line)"; exit 1; }
rm -f "$log" "$log.sim"
echo "loom-panda over vcan with loom-sim ok"
