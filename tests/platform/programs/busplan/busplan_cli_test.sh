#!/bin/sh
# loom-busplan: --help works, the default plan fits and its JSON is the last line,
# one classic bus is refused with exit status 2 and a reason.
set -eu
bin="$1"
"$bin" --help | grep -q -- "--json" || { echo "FAIL: --help lacks --json"; exit 1; }
last=$("$bin" --json | tail -n 1)
case "$last" in
  '{"buses":[{"name":"can0","bitrate":1000000,"fd":true,"frames_per_cycle":9,"utilization":0.5174},{"name":"can1","bitrate":1000000,"fd":true,"frames_per_cycle":7,"utilization":0.4018}],"fits":true}') ;;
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
echo "loom-busplan CLI ok"
