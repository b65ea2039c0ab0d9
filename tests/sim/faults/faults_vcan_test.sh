#!/bin/sh
# The fault campaign's vcan subset: loom-sim and
# loom-panda as two processes on vcan0/vcan1 (run under scripts/vcan, which
# brings the interfaces up or exits 77), each with a fault injected mid-motion,
# and the outcome the lockstep campaign expects for the same fault:
#   drive-fault  loom-sim --fault 3@1.2: joint 3's drive faults (EMCY 0xFF00 and
#                the CiA 402 fault state) -> a supervisor stop naming joint 3
#                (EMCY received or drive fault), loom-panda exits 1;
#   sim-killed   the simulator process is killed (SIGKILL) 0.5 s into the
#                motion, so every drive falls silent at once -> a supervisor
#                stop on lost feedback (stale feedback or heartbeat lost),
#                loom-panda exits 1 (the campaign's drive-silent and
#                process cases, with the whole arm gone);
#   frame-loss   loom-sim --lose-frames 10000@1.0: 1 % of the drives' frames lost
#                from 1 s of simulated time on, in motion (the campaign's
#                bus-drop-1, one direction; from the start it would also hit the
#                SDO start-up, which has no retry: a clear start-up failure) ->
#                the motion goes on until the stop request after 2.5 s, the
#                drives quick-stop, loom-panda exits 0, and the losses show as
#                missing feedback.
# As in test_platform_panda_vcan, both run at a 10 ms period (under user-mode
# Linux neither process keeps 1 ms) and the test checks what the controller
# prints, not timing. The guest can still miss several periods in a row, and
# the supervisor then rightly stops on stale feedback: a run where that happened
# BEFORE the fault was injected says nothing about the fault, so it is run again
# (at most 3 attempts, each reported); a wrong outcome after the fault fails.
set -u
sim="$1"
panda="$2"
log=/tmp/loom-faults-vcan.$$
. "$(dirname "$0")/../../support/vcan_programs_check.sh"
q0=0,-0.5,0,-2.7,0,3.5,0.785
panda_args="--no-rt --period-us 10000 --max-late 0 --bus vcan0,vcan1 --targets front-mid-left,front-low-center --json"
moving="target 1/2 front-mid-left: moving"

# Each case returns 0 (passed), 1 (failed: the message in $why) or 2 (disturbed before the fault).
why=""
show_logs() {
  echo "--- loom-panda:"
  tail -n 40 "$log.panda"
  echo "--- loom-sim:"
  tail -n 20 "$log.sim"
}
# The time (s) of the supervisor's stop event, or nothing.
stop_time() { sed -n 's/^\[ *\([0-9.]*\) s\] supervisor stop: .*/\1/p' "$log.panda" | head -n 1; }
stopped_on_feedback_before() {  # $1: the fault's time (s)
  t=$(stop_time)
  [ -n "$t" ] && grep -Eq "supervisor stop: (stale feedback|heartbeat lost)" "$log.panda" &&
    awk -v t="$t" -v f="$1" 'BEGIN { exit !(t < f) }'
}
start_sim() {
  "$sim" --fd --period-us 10000 --q0 "$q0" --duration 600 "$@" vcan0 vcan1 >"$log.sim" 2>&1 &
  sim_pid=$!
  sleep 1
}
stop_sim() {
  kill "$sim_pid" 2>/dev/null
  wait "$sim_pid" 2>/dev/null
}

drive_fault() {
  # Simulated time advances 10 ms per SYNC; bring-up takes about 0.4 s of it, so the
  # fault comes about 0.8 s into the motion.
  start_sim --fault 3@1.2
  # --duration 6: a stop request after 6 s should the fault not stop it (then the case fails).
  "$panda" $panda_args --duration 6 >"$log.panda" 2>&1
  rc=$?
  stop_sim
  stopped_on_feedback_before 1.2 && return 2
  [ $rc -eq 1 ] || { why="loom-panda exited $rc, expected 1 (a supervisor stop)"; return 1; }
  grep -q "$moving" "$log.panda" || { why="the drives never came up (no progress line)"; return 1; }
  grep -Eq "supervisor stop: (EMCY received|drive fault) \(joint 3" "$log.panda" ||
    { why="no supervisor stop naming joint 3's fault"; return 1; }
  tail -n 1 "$log.panda" | grep -q '"outcome":"supervisor fault"' ||
    { why="the summary's outcome is not a supervisor fault"; return 1; }
  return 0
}

sim_killed() {
  start_sim
  "$panda" $panda_args --duration 6 >"$log.panda" 2>&1 &
  panda_pid=$!
  n=0
  while ! grep -q "$moving" "$log.panda" 2>/dev/null; do
    n=$((n + 1))
    if [ $n -gt 100 ]; then
      stop_sim
      wait "$panda_pid" 2>/dev/null
      why="the drives never came up within 10 s (no progress line)"
      return 1
    fi
    sleep 0.1
  done
  sleep 0.5
  if grep -q "supervisor stop:" "$log.panda"; then
    stop_sim
    wait "$panda_pid" 2>/dev/null
    grep -Eq "supervisor stop: (stale feedback|heartbeat lost)" "$log.panda" && return 2
    why="the supervisor stopped before the simulator was killed"
    return 1
  fi
  kill -9 "$sim_pid" 2>/dev/null
  wait "$sim_pid" 2>/dev/null
  wait "$panda_pid"
  rc=$?
  [ $rc -eq 1 ] || { why="loom-panda exited $rc, expected 1 (a supervisor stop)"; return 1; }
  grep -Eq "supervisor stop: (stale feedback|heartbeat lost)" "$log.panda" ||
    { why="no supervisor stop on lost feedback"; return 1; }
  tail -n 1 "$log.panda" | grep -q '"outcome":"supervisor fault"' ||
    { why="the summary's outcome is not a supervisor fault"; return 1; }
  return 0
}

frame_loss() {
  start_sim --lose-frames 10000@1.0
  "$panda" $panda_args --duration 2.5 >"$log.panda" 2>&1
  rc=$?
  stop_sim
  stopped_on_feedback_before 1.0 && return 2
  [ $rc -eq 0 ] || { why="loom-panda exited $rc, expected 0 (stopped on request, nothing missed)"; return 1; }
  grep -q "$moving" "$log.panda" || { why="the drives never came up (no progress line)"; return 1; }
  tail -n 1 "$log.panda" | grep -q '"quick_stopped":true' || { why="the drives were not quick-stopped"; return 1; }
  missing=$(sed -n 's/.*feedback missing \([0-9]*\),.*/\1/p' "$log.panda" | awk '{ s += $1 } END { print s + 0 }')
  [ "$missing" -gt 0 ] || { why="no missing feedback counted"; return 1; }
  return 0
}

for case in drive-fault sim-killed frame-loss; do
  fn=$(echo "$case" | tr - _)
  attempt=1
  while :; do
    why=""
    $fn
    rc=$?
    [ $rc -ne 2 ] && break
    echo "note: $case attempt $attempt: a stop on stale feedback before the fault (the guest missed periods): $(grep "supervisor stop:" "$log.panda")"
    attempt=$((attempt + 1))
    if [ $attempt -gt 3 ]; then
      rc=1
      why="disturbed before the fault in 3 attempts"
      break
    fi
  done
  if [ $rc -ne 0 ]; then
    echo "FAIL ($case): $why"
    show_logs
    exit 1
  fi
  case $case in
    frame-loss) echo "ok: $case: $missing missing feedback PDOs counted, stopped on request" ;;
    *) echo "ok: $case: $(grep "supervisor stop:" "$log.panda")" ;;
  esac
done
rm -f "$log.panda" "$log.sim"
echo "fault campaign vcan subset ok"
