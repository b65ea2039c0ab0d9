#!/usr/bin/env bash
# Inside scripts/vcan (vcan0 and vcan1 up): the simulated arm and the
# controller as two processes on the two CAN FD buses. Arguments: OUT_DIR
# TARGETS PERIOD_US. Writes OUT_DIR/{sim.log,panda.log,arm.csv}; exit status is
# loom-panda's, or 3 if the simulator reported a contact.
set -u
out="$1"
targets="$2"
period_us="$3"
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="$root/build/bin"
"$bin/loom-sim" --fd --period-us "$period_us" --q0 0,-0.5,0,-2.7,0,3.5,0.785 --scene "$root/sim/scenes/cubbies.scene" --log "$out/arm.csv" --duration 600 vcan0 vcan1 \
  >"$out/sim.log" 2>&1 &
sim=$!
sleep 1
# Under user-mode Linux neither process keeps a 1 ms period (its clock is a
# guest's); --max-late 0 keeps the supervisor from stopping on lateness there.
late=3
[ "$period_us" -gt 1000 ] && late=0
"$bin/loom-panda" --bus vcan0,vcan1 --targets "$targets" --period-us "$period_us" --max-late "$late" --json \
  >"$out/panda.log" 2>&1
rc=$?
# loom-sim in lockstep waits for SYNCs that no longer come: ask it to stop. SIGTERM, not
# SIGINT: a background job of a non-interactive shell starts with SIGINT ignored. loom-sim
# ends between two cycles, closes its log and exits 3 if the arm touched the scene, 0
# otherwise; SIGKILL only if it has not ended within 5 s (then said so).
kill -TERM "$sim" 2>/dev/null
for _ in $(seq 20); do kill -0 "$sim" 2>/dev/null || break; sleep 0.25; done
if kill -0 "$sim" 2>/dev/null; then
  echo "demo: loom-sim did not end within 5 s of SIGTERM: killed" >&2
  kill -KILL "$sim" 2>/dev/null
fi
wait "$sim" 2>/dev/null
sim_rc=$?
# loom-sim prints one "CONTACT t = ..." line per contact (and exits 3).
if [ $sim_rc -eq 3 ] || grep -q "CONTACT t = " "$out/sim.log"; then exit 3; fi
exit $rc
