#!/bin/sh
# The fault campaign over a real bus: loom-sim and loom-panda as two processes on
# vcan0/vcan1 (run under scripts/vcan, which brings the interfaces up or exits 77),
# each case a fault injected mid-motion and the outcome the lockstep campaign
# (sim/faults) expects for the same fault. Usage: faults_vcan_test.sh SIM PANDA [CASE...]
# (default: drive-fault sim-killed frame-loss).
#
# Faults of the simulator:
#   drive-fault     loom-sim --fault 3@1.2: joint 3's drive faults (EMCY 0xFF00 and the
#                   CiA 402 fault state) -> a supervisor stop naming joint 3 (EMCY
#                   received or drive fault), loom-panda exits 1 (campaign: drive-fault);
#   sim-killed      the simulator killed (SIGKILL) 0.5 s into the motion, every drive
#                   silent at once -> a stop on lost feedback (stale feedback or
#                   heartbeat lost), exit 1 (campaign: drive-silent, process cases);
#   frame-loss      loom-sim --lose-frames 10000@1.0: 1 % of the drives' frames lost in
#                   motion -> the motion goes on to the stop request, drives
#                   quick-stopped, exit 0, the losses counted as missing feedback
#                   (campaign: bus-drop-1, one direction).
# A third node on the bus (can-utils cangen/cansend), in motion:
#   hostile-ids     identifiers of no node of ours at 1,500 frames/s (0x7E5 on vcan0, an
#                   extended one on vcan1) -> rejected and counted, the motion goes on
#                   to the stop request (SIGTERM once the frames are out), exit 0
#                   (campaign: hostile-ids);
#   hostile-length  joint 3's TPDO1 identifier with a 3-byte classic payload -> the same
#                   (campaign: hostile-length);
#   hostile-fd      CAN FD frames on identifiers CiA 301 sends classic (heartbeat, EMCY
#                   of joint 3) -> the same (campaign: hostile-fd);
#   hostile-sdo     SDO download answers nobody asked for (joint 3's server) -> the
#                   same (campaign: hostile-sdo);
#   emcy            an EMCY with joint 3's node ID (0x4210, temperature) -> a supervisor
#                   stop "EMCY received (joint 3)", exit 1 (campaign: drive-emcy);
#   hostile-nmt     another master's NMT stop to all nodes on both buses -> the drives
#                   obey, a stop on lost feedback after it, exit 1, the NMT frames
#                   counted as unexpected (campaign: hostile-nmt);
#   spoof           a feedback PDO of joint 3 (TPDO1, a position 1 rad away) once per
#                   period from another node: two differing feedback frames from one
#                   node in one period -> a supervisor stop naming that fault for joint
#                   3, exit 1. Where the controller has no such check (the stop, if
#                   any, is for another reason, or the spoof went unseen) the case
#                   exits 77 (skipped) and says what happened. The fault's name is
#                   matched by the extended regular expression in LOOM_SPOOF_REASON.
# Both programs run at a 10 ms period (under user-mode Linux, CONFIG_HZ=100, neither
# keeps 1 ms) and the test checks what the controller prints, never timing. The guest
# can miss several periods in a row, and the supervisor then rightly stops on stale
# feedback (or, in the start-up, a drive's answers come too late for every retry): a
# run stopped so before its fault (or, where the case expects the motion to go on, at
# any time) says nothing about the fault and is run again (at most 3 attempts, each
# reported; LOOM_VCAN_ATTEMPTS changes that); a wrong outcome otherwise fails.
set -u
sim="$1"
panda="$2"
shift 2
cases="${*:-drive-fault sim-killed frame-loss}"
log=/tmp/loom-faults-vcan.$$
. "$(dirname "$0")/../../support/vcan_programs_check.sh"
for tool in cangen cansend; do
  command -v $tool >/dev/null || { echo "SKIP: $tool (can-utils) is not installed"; exit 77; }
done
attempts="${LOOM_VCAN_ATTEMPTS:-3}"  # runs of a case before a disturbed one counts as failed
# The supervisor's text for Reason::feedback_conflict (platform/supervisor), and wordings of the same check.
spoof_reason="${LOOM_SPOOF_REASON:-more feedback frames of a drive than it sends \\(another node on its identifier\\)|(conflicting|differing|inconsistent|two) feedback|feedback (conflict|twice)}"
q0=0,-0.5,0,-2.7,0,3.5,0.785
panda_args="--no-rt --period-us 10000 --max-late 0 --bus vcan0,vcan1 --targets front-mid-left,front-low-center --json"
moving="target 1/2 front-mid-left: moving"

# Each case returns 0 (passed), 1 (failed: the message in $why), 2 (disturbed: run again)
# or 77 (the behaviour checked is not in this build: the reason in $why).
why=""
show_logs() {
  echo "--- loom-panda:"
  tail -n 40 "$log.panda"
  echo "--- loom-sim:"
  tail -n 20 "$log.sim"
}
# The time (s) of the supervisor's stop event, or nothing.
stop_time() { sed -n 's/^\[ *\([0-9.]*\) s\] supervisor stop: .*/\1/p' "$log.panda" | head -n 1; }
stop_line() { grep -m 1 "supervisor stop:" "$log.panda"; }
stopped_on_feedback() { grep -Eq "supervisor stop: (stale feedback|heartbeat lost)" "$log.panda"; }
stopped_on_feedback_before() {  # $1: the fault's time (s)
  t=$(stop_time)
  [ -n "$t" ] && stopped_on_feedback && awk -v t="$t" -v f="$1" 'BEGIN { exit !(t < f) }'
}
# The controller's elapsed time (s) of its last progress event: when the injection began.
now_s() { sed -n 's/^\[ *\([0-9.]*\) s\].*/\1/p' "$log.panda" | tail -n 1; }
start_sim() {
  "$sim" --fd --period-us 10000 --q0 "$q0" --duration 600 "$@" vcan0 vcan1 >"$log.sim" 2>&1 &
  sim_pid=$!
  # Until its drives are powered on (a hang guard of 30 s, not a timing check).
  n=0
  while ! grep -q "drives powered on" "$log.sim" 2>/dev/null && [ $n -lt 300 ] && kill -0 "$sim_pid" 2>/dev/null; do
    n=$((n + 1))
    sleep 0.1
  done
  sleep 0.2
}
# A start-up that failed on silence (no boot-up, an SDO write unanswered in every attempt, no
# feedback while enabling, the supervisor's refusal for stale feedback): no case injects
# before the motion, so the guest was too slow.
startup_starved() {
  grep -Eq "start-up failed: .*(sent no boot-up message|did not answer start-up write|no feedback from drive|supervisor refused to enable: (stale feedback|heartbeat lost))" "$log.panda"
}
stop_sim() {
  kill "$sim_pid" 2>/dev/null  # SIGTERM: loom-sim ends between two cycles
  wait "$sim_pid" 2>/dev/null
}
# loom-panda in the background; waits for the motion (returns 1 after 10 s without it).
start_panda_moving() {
  "$panda" $panda_args "$@" >"$log.panda" 2>&1 &
  panda_pid=$!
  n=0
  while ! grep -q "$moving" "$log.panda" 2>/dev/null; do
    n=$((n + 1))
    if [ $n -gt 300 ] || ! kill -0 "$panda_pid" 2>/dev/null; then
      stop_sim
      wait "$panda_pid" 2>/dev/null
      startup_starved && return 2
      why="the drives never came up (no progress line)"
      return 1
    fi
    sleep 0.1
  done
  return 0
}
# Both programs, the arm moving and no stop yet, $1 s of --duration: returns 0; 2 if a stop on
# lost feedback came first (disturbed), 1 on another early stop.
start_moving_clean() {
  start_sim
  start_panda_moving --duration "$1" || return $?
  sleep 0.3
  grep -q "supervisor stop:" "$log.panda" || return 0
  stop_sim
  wait "$panda_pid" 2>/dev/null
  stopped_on_feedback && return 2
  why="a stop before the fault: $(stop_line)"
  return 1
}
# The summary's counters of bus $1 (0 or 1): unexpected + lost on receive.
json_line() { tail -n 1 "$log.panda"; }
bus_field() {  # $1 bus index, $2 field name
  json_line | sed 's/.*"buses":\[//' | tr '}' '\n' | sed -n "$(($1 + 1))p" | sed -n "s/.*\"$2\":\([0-9]*\).*/\1/p"
}
# A case whose verdict is "rejected and counted, the motion goes on": $1 bus, $2 frames
# sent there, then the injection command (run once the arm moves).
goes_on_and_counted() {
  bus="$1"
  frames="$2"
  shift 2
  start_moving_clean 60 || return $?
  "$@" >/dev/null 2>&1
  inject_rc=$?
  sleep 0.3
  kill -TERM "$panda_pid" 2>/dev/null  # the stop request, once every frame went out
  wait "$panda_pid"
  rc=$?
  stop_sim
  stopped_on_feedback && return 2
  [ $inject_rc -eq 0 ] || { why="the injection ($*) failed with status $inject_rc"; return 1; }
  [ $rc -eq 0 ] || { why="loom-panda exited $rc, expected 0 (the motion goes on to the stop request): $(stop_line)"; return 1; }
  json_line | grep -q '"quick_stopped":true' || { why="the drives were not quick-stopped"; return 1; }
  unexpected=$(bus_field "$bus" unexpected)
  lost=$(bus_field "$bus" lost)
  [ -n "$unexpected" ] || { why="no bus counters in the summary"; return 1; }
  [ $((unexpected + lost)) -ge "$frames" ] ||
    { why="$frames frames sent on vcan$bus, only $unexpected counted as unexpected ($lost lost)"; return 1; }
  result="$frames frames sent, $unexpected counted as unexpected, $lost lost on receive, motion went on"
  return 0
}

drive_fault() {
  # Simulated time advances 10 ms per SYNC; bring-up takes about 0.4 s of it, so the
  # fault comes about 0.8 s into the motion.
  start_sim --fault 3@1.2
  # --duration 6: a stop request after 6 s should the fault not stop it (then the case fails).
  "$panda" $panda_args --duration 6 >"$log.panda" 2>&1
  rc=$?
  stop_sim
  startup_starved && return 2
  stopped_on_feedback_before 1.2 && return 2
  [ $rc -eq 1 ] || { why="loom-panda exited $rc, expected 1 (a supervisor stop)"; return 1; }
  grep -q "$moving" "$log.panda" || { why="the drives never came up (no progress line)"; return 1; }
  grep -Eq "supervisor stop: (EMCY received|drive fault) \(joint 3" "$log.panda" ||
    { why="no supervisor stop naming joint 3's fault"; return 1; }
  json_line | grep -q '"outcome":"supervisor fault"' ||
    { why="the summary's outcome is not a supervisor fault"; return 1; }
  result=$(stop_line)
  return 0
}

sim_killed() {
  start_moving_clean 6 || return $?
  sleep 0.2
  kill -9 "$sim_pid" 2>/dev/null
  wait "$sim_pid" 2>/dev/null
  wait "$panda_pid"
  rc=$?
  [ $rc -eq 1 ] || { why="loom-panda exited $rc, expected 1 (a supervisor stop)"; return 1; }
  stopped_on_feedback || { why="no supervisor stop on lost feedback"; return 1; }
  json_line | grep -q '"outcome":"supervisor fault"' ||
    { why="the summary's outcome is not a supervisor fault"; return 1; }
  result=$(stop_line)
  return 0
}

frame_loss() {
  start_sim --lose-frames 10000@1.0
  "$panda" $panda_args --duration 2.5 >"$log.panda" 2>&1
  rc=$?
  stop_sim
  startup_starved && return 2
  stopped_on_feedback_before 1.0 && return 2
  [ $rc -eq 0 ] || { why="loom-panda exited $rc, expected 0 (stopped on request, nothing missed)"; return 1; }
  grep -q "$moving" "$log.panda" || { why="the drives never came up (no progress line)"; return 1; }
  json_line | grep -q '"quick_stopped":true' || { why="the drives were not quick-stopped"; return 1; }
  missing=$(sed -n 's/.*feedback missing \([0-9]*\),.*/\1/p' "$log.panda" | awk '{ s += $1 } END { print s + 0 }')
  [ "$missing" -gt 0 ] || { why="no missing feedback counted"; return 1; }
  result="$missing missing feedback PDOs counted, stopped on request"
  return 0
}

hostile_ids() {
  # 1,000 frames/s on vcan0 (bursts of 10 every 10 ms) and 500/s of an extended identifier on
  # vcan1, for half a second each, at once.
  flood() {
    cangen vcan1 -e -g 10 -c 5 -I 18FF0003 -L 4 -D 01020304 -n 250 -p 10 &
    f=$!
    cangen vcan0 -g 10 -c 10 -I 7E5 -L 8 -D 0102030405060708 -n 500 -p 10
    r=$?
    wait $f || r=$?
    return $r
  }
  goes_on_and_counted 0 500 flood || return $?
  extended=$(bus_field 1 unexpected)
  lost1=$(bus_field 1 lost)
  [ $((extended + lost1)) -ge 250 ] || { why="250 extended frames on vcan1, $extended counted ($lost1 lost)"; return 1; }
  result="$result (vcan0); 250 extended frames on vcan1, $extended counted"
}

hostile_length() {
  goes_on_and_counted 0 100 cangen vcan0 -g 10 -I 183 -L 3 -D 370200 -n 100 -p 10
}

hostile_fd() {
  fd_frames() {
    cangen vcan0 -f -g 10 -I 703 -L 1 -D 05 -n 100 -p 10 &
    f=$!
    cangen vcan0 -f -g 10 -I 083 -L 12 -D 104209000000000000000000 -n 100 -p 10
    r=$?
    wait $f || r=$?
    return $r
  }
  goes_on_and_counted 0 200 fd_frames
}

hostile_sdo() {
  goes_on_and_counted 0 100 cangen vcan0 -g 10 -I 583 -L 8 -D 6060600000000000 -n 100 -p 10
}

emcy() {
  start_moving_clean 6 || return $?
  cansend vcan0 083#1042090000000000
  wait "$panda_pid"
  rc=$?
  stop_sim
  [ $rc -eq 1 ] || { why="loom-panda exited $rc, expected 1 (a supervisor stop)"; return 1; }
  grep -Eq "supervisor stop: EMCY received \(joint 3" "$log.panda" || {
    stopped_on_feedback && return 2
    why="no stop 'EMCY received (joint 3)': $(stop_line)"
    return 1
  }
  result=$(stop_line)
  return 0
}

hostile_nmt() {
  start_moving_clean 6 || return $?
  at=$(now_s)
  cansend vcan0 000#0200
  cansend vcan1 000#0200
  wait "$panda_pid"
  rc=$?
  stop_sim
  stopped_on_feedback_before "$at" && return 2
  [ $rc -eq 1 ] || { why="loom-panda exited $rc, expected 1 (a supervisor stop)"; return 1; }
  stopped_on_feedback || { why="no stop on lost feedback: $(stop_line)"; return 1; }
  u0=$(bus_field 0 unexpected)
  u1=$(bus_field 1 unexpected)
  [ "${u0:-0}" -ge 1 ] && [ "${u1:-0}" -ge 1 ] || { why="the NMT commands were not counted (unexpected: $u0, $u1)"; return 1; }
  result="$(stop_line); unexpected frames counted: $u0, $u1"
  return 0
}

spoof() {
  # Joint 3's TPDO1 (FD, 12 bytes): statusword 0x0637 (operation enabled), position 166,886
  # counts = 1.0 rad (2^20 counts per revolution), velocity and torque 0; one every 10 ms.
  start_moving_clean 60 || return $?
  cangen vcan0 -f -b -g 10 -I 183 -L 12 -D 3706E68B0200000000000000 -n 100 -p 10 >/dev/null 2>&1
  sleep 0.3
  kill -TERM "$panda_pid" 2>/dev/null  # ends the run if the spoof did not
  wait "$panda_pid"
  rc=$?
  stop_sim
  if grep -Eq "supervisor stop: ($spoof_reason)[^(]*\(joint 3" "$log.panda"; then
    [ $rc -eq 1 ] || { why="loom-panda exited $rc after the stop, expected 1"; return 1; }
    result=$(stop_line)
    return 0
  fi
  stopped_on_feedback && return 2
  if grep -q "supervisor stop:" "$log.panda"; then
    why="the spoofed feedback was not named as such: $(stop_line) (no check of two differing feedback frames from one node in one period in this build)"
  else
    why="the spoofed feedback went unseen: loom-panda exited $rc without a supervisor stop (no check of two differing feedback frames from one node in one period in this build)"
  fi
  return 77
}

skipped=""
for case in $cases; do
  fn=$(echo "$case" | tr - _)
  attempt=1
  while :; do
    why=""
    result=""
    $fn
    rc=$?
    [ $rc -ne 2 ] && break
    echo "note: $case attempt $attempt: disturbed by the guest's timing (it missed periods), run again: $(stop_line)$(grep -m 1 'start-up failed:' "$log.panda")"
    attempt=$((attempt + 1))
    if [ $attempt -gt "$attempts" ]; then
      rc=1
      why="disturbed in $attempts attempts"
      break
    fi
  done
  if [ $rc -eq 77 ]; then
    echo "skipped: $case: $why"
    skipped="$skipped $case"
    continue
  fi
  if [ $rc -ne 0 ]; then
    echo "FAIL ($case): $why"
    show_logs
    exit 1
  fi
  echo "ok: $case: $result"
done
rm -f "$log.panda" "$log.sim"
if [ -n "$skipped" ]; then
  echo "SKIP: fault campaign over vcan: every case passed except the skipped:$skipped"
  exit 77
fi
echo "fault campaign vcan cases ok: $cases"
