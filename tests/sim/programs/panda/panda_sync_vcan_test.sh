#!/bin/sh
# The SYNC the controller produces, seen on the wire: loom-sim and loom-panda
# as two processes on vcan0/vcan1 (run under scripts/vcan, which brings the
# interfaces up or exits 77) as in panda_vcan_test.sh, with can-utils' candump
# capturing every SYNC (COB-ID 0x080) on vcan0 with the kernel's timestamps.
# loom-panda reports the SYNC intervals from its own send times (the monotonic
# clock read before each send, and the longest send). vcan timestamps a frame
# inside the send call, so each captured interval lies within the longest send
# of the controller's interval; the test checks the relation between these two
# measurements of the same run, never a wall-clock bound:
#   - candump saw exactly the SYNCs the controller counted;
#   - the shortest and longest captured intervals are within the controller's
#     shortest and longest, widened by its longest send and a margin of
#     margin_us for candump's 1 us timestamps and its other clock
#     (CLOCK_REALTIME, which NTP may slew by at most 500 ppm: 5 us a period).
set -u
sim="$1"
panda="$2"
margin_us=200
log=/tmp/loom-panda-sync-vcan.$$
. "$(dirname "$0")/../../../support/vcan_programs_check.sh"
command -v candump >/dev/null && command -v cansend >/dev/null ||
  { echo "SKIP: can-utils (candump, cansend) not installed"; exit 77; }

field() {  # the number after "name": in the summary's "sync" object
  printf '%s\n' "$last" | sed -n 's/.*"sync":{[^}]*"'"$1"'":\([0-9.]*\).*/\1/p'
}
# A loaded guest can stop the run early (stale feedback; panda_vcan_test.sh checks the outcome,
# not this test): then too few SYNCs are left to compare and the run is made again, at most 3
# attempts, each reported.
attempt=1
while :; do
  # The capture first, and ready before any SYNC: a marker frame (0x7FE, nobody's) seen in it.
  candump -L vcan0,080:7FF,7FE:7FF >"$log.dump" 2>&1 &
  dump_pid=$!
  ready=0
  for i in $(seq 1 100); do
    cansend vcan0 7FE#01 2>/dev/null
    if grep -q " 7FE#" "$log.dump" 2>/dev/null; then ready=1; break; fi
    sleep 0.2
  done
  if [ $ready -ne 1 ]; then
    kill "$dump_pid" 2>/dev/null
    echo "FAIL: candump did not capture the marker frame within 20 s"
    exit 1
  fi
  "$sim" --fd --period-us 10000 --q0 0,-0.5,0,-2.7,0,3.5,0.785 --duration 600 vcan0 vcan1 >"$log.sim" 2>&1 &
  sim_pid=$!
  sleep 1
  "$panda" --no-rt --period-us 10000 --max-late 0 --bus vcan0,vcan1 --targets front-mid-left,front-low-center \
    --duration 1.5 --json >"$log" 2>&1
  rc=$?
  kill "$sim_pid" 2>/dev/null
  wait "$sim_pid" 2>/dev/null
  sleep 0.5  # candump's last lines
  kill "$dump_pid" 2>/dev/null
  wait "$dump_pid" 2>/dev/null
  last=$(tail -n 1 "$log")
  case "$last" in
    *'"program":"loom-panda"'*) ;;
    *) echo "FAIL: loom-panda exited $rc without its summary"; tail -n 40 "$log"; exit 1 ;;
  esac
  sent=$(field sent)
  if [ -n "$sent" ] && [ "$sent" -ge 20 ]; then break; fi
  echo "attempt $attempt: loom-panda exited $rc after ${sent:-no} SYNCs ($(grep -o 'first fault: [^,]*' "$log" | head -n 1))"
  if [ $attempt -ge 3 ]; then
    echo "FAIL: too few SYNCs to compare in 3 attempts"
    tail -n 40 "$log"
    exit 1
  fi
  attempt=$((attempt + 1))
done
[ $rc -eq 0 ] || echo "note: loom-panda exited $rc ($(grep -o 'first fault: [^,]*' "$log" | head -n 1)); its SYNCs are compared all the same"
rep_min=$(field interval_min_us)
rep_max=$(field interval_max_us)
send_max=$(field send_max_us)
if [ -z "$rep_min" ] || [ -z "$rep_max" ] || [ -z "$send_max" ]; then
  echo "FAIL: no SYNC intervals in the summary: $last"
  exit 1
fi
# The captured SYNCs: "(seconds.micro) vcan0 080#..." -> their count and shortest/longest interval (us).
captured=$(awk '$3 ~ /^080#/ {
    t = substr($1, 2, length($1) - 2) + 0
    if (n > 0) { d = (t - prev) * 1e6; if (n == 1 || d < lo) lo = d; if (d > hi) hi = d }
    prev = t; n++
  }
  END { printf "%d %.1f %.1f\n", n, lo, hi }' "$log.dump")
set -- $captured
cap_n=$1
cap_min=$2
cap_max=$3
echo "SYNC: controller sent $sent, interval $rep_min .. $rep_max us, longest send $send_max us;" \
  "captured $cap_n, interval $cap_min .. $cap_max us (margin $margin_us us)"
if [ "$cap_n" -ne "$sent" ]; then
  echo "FAIL: candump captured $cap_n SYNCs, the controller reports $sent"
  exit 1
fi
verdict=$(awk -v cmin="$cap_min" -v cmax="$cap_max" -v rmin="$rep_min" -v rmax="$rep_max" \
  -v s="$send_max" -v m="$margin_us" 'BEGIN {
    if (cmax > rmax + s + m) { print "the longest captured interval exceeds the reported longest + send + margin"; exit }
    if (cmin < rmin - s - m) { print "the shortest captured interval is below the reported shortest - send - margin"; exit }
    print "ok" }')
if [ "$verdict" != ok ]; then
  echo "FAIL: $verdict"
  exit 1
fi
rm -f "$log" "$log.sim" "$log.dump"
echo "loom-panda's SYNC intervals match the capture on vcan0"
