#!/bin/sh
# loom-sim with MIT-mode actuators and loom-panda --actuators mit as two
# processes on vcan0/vcan1 (run under scripts/vcan, which brings the interfaces
# up or exits 77): the controller sends "enter motor mode" to the seven
# simulated actuators over SocketCAN, holds them under impedance commands with
# the arm's gravity as feed-forward, starts the tour, is stopped on request
# after 1.5 s, holds the last position (the protocol's only stop) and prints its
# JSON summary last. At a 10 ms period (user-mode Linux keeps no 1 ms) seven
# commands and replies fit two classic buses; loom-sim's time advances once
# every actuator of a bus got its command (its lockstep mode), so the
# actuators' 25 ms watchdog counts simulated time, not the guest's jitter.
set -u
sim="$1"
panda="$2"
log=/tmp/loom-panda-mit-vcan.$$
. "$(dirname "$0")/../../../support/vcan_programs_check.sh"
# The guest can miss several periods in a row under CPU contention; the supervisor then rightly
# stops on stale feedback, which says nothing about the protocol path: such a run is run again
# (at most 3 attempts, each reported).
attempt=1
while :; do
  "$sim" --actuators mit --period-us 10000 --q0 0,-0.5,0,-2.7,0,3.5,0.785 --duration 600 vcan0 vcan1 >"$log.sim" 2>&1 &
  sim_pid=$!
  sleep 1
  "$panda" --actuators mit --no-rt --period-us 10000 --max-late 0 --bus vcan0,vcan1 \
    --targets front-mid-left,front-low-center --duration 1.5 --json >"$log" 2>&1
  rc=$?
  kill "$sim_pid" 2>/dev/null
  wait "$sim_pid" 2>/dev/null
  [ $rc -eq 0 ] && break
  grep -q "stale feedback" "$log" || break
  echo "note: attempt $attempt: a stop on stale feedback (the guest missed periods): $(grep -m1 "stale feedback" "$log")"
  attempt=$((attempt + 1))
  [ $attempt -gt 3 ] && { echo "FAIL: disturbed in 3 attempts"; break; }
done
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
grep -q "target 1/2 front-mid-left: moving" "$log" || { echo "FAIL: the actuators never came up (no progress line)"; tail -n 40 "$log"; exit 1; }
if echo "$last" | grep -q '"unexpected":[1-9]'; then echo "FAIL: frames nobody took: $last"; exit 1; fi
rm -f "$log" "$log.sim"
echo "loom-panda --actuators mit over vcan with loom-sim --actuators mit ok"
