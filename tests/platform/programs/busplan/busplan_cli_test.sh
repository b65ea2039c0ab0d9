#!/bin/sh
# loom-busplan: --help works, the default plan fits (the drives' heartbeats counted) and its
# JSON is the last line, one classic bus is refused with exit status 2 and a reason.
set -eu
bin="$1"
"$bin" --help | grep -q -- "--json" || { echo "FAIL: --help lacks --json"; exit 1; }
last=$("$bin" --json | tail -n 1)
case "$last" in
  '{"buses":[{"name":"can0","bitrate":1000000,"fd":true,"frames_per_cycle":9,"heartbeats":4,"heartbeat_utilization":0.013,"utilization":0.5484,"peak_cycle_utilization":0.7954},{"name":"can1","bitrate":1000000,"fd":true,"frames_per_cycle":7,"heartbeats":3,"heartbeat_utilization":0.0098,"utilization":0.4276,"peak_cycle_utilization":0.6128}],"fits":true}') ;;
  *) echo "FAIL: unexpected JSON line: $last"; exit 1 ;;
esac
set +e
"$bin" --config panda-classic-1 --json >/tmp/loom-busplan-cli.$$ 2>&1
rc=$?
set -e
[ $rc -eq 2 ] || { echo "FAIL: one classic bus exited $rc, expected 2"; exit 1; }
grep -q '"fits":false' /tmp/loom-busplan-cli.$$ || { echo "FAIL: no fits:false"; exit 1; }
grep -q 'plan refused: bus can0' /tmp/loom-busplan-cli.$$ || { echo "FAIL: no reason"; exit 1; }
rm -f /tmp/loom-busplan-cli.$$
"$bin" --config nonsense >/dev/null 2>&1 && { echo "FAIL: unknown config accepted"; exit 1; }
# Plain CiA 402 set-points (no SYNC counter): 6-byte RPDO1s and a SYNC without data.
plain=$("$bin" --no-sync-counter --json | tail -n 1)
case "$plain" in
  *'"name":"can0"'*'"utilization":0.5304,'*) ;;
  *) echo "FAIL: --no-sync-counter: $plain"; exit 1 ;;
esac
"$bin" --no-sync-counter | grep -q "panda_joint1 .* frames: 6 B FD 12 B FD" || { echo "FAIL: --no-sync-counter RPDO1 is not 6 bytes"; exit 1; }
"$bin" | grep -q "panda_joint1 .* frames: 7 B FD 12 B FD" || { echo "FAIL: the default RPDO1 is not 7 bytes"; exit 1; }
"$bin" --sync-counter --no-sync-counter >/dev/null 2>&1 && { echo "FAIL: contradictory flags accepted"; exit 1; }
echo "loom-busplan CLI ok"
