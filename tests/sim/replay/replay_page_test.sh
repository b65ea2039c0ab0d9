#!/usr/bin/env bash
# The replay page end to end: two loom-panda --virtual runs (--log), scripts/replay makes one
# page of both, and replay_page_test.mjs checks it in headless Chromium. Skipped (exit 77) with
# the reason where Chromium, Node.js or the npm packages cannot be had; never passed then.
# Usage: replay_page_test.sh LOOM_PANDA
set -euo pipefail
panda="$1"
root="$(cd "$(dirname "$0")/../../.." && pwd)"
source "$root/scripts/lib/common.sh"

chromium="${LOOM_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}"
[ -n "$chromium" ] && [ -x "$chromium" ] || { echo "SKIP: no Chromium (Debian package chromium, scripts/deps/replay.list)"; exit 77; }
command -v node >/dev/null 2>&1 || { echo "SKIP: no Node.js (Debian package nodejs, scripts/deps/replay.list)"; exit 77; }
node_dir=$(loom_replay_node_modules) || { echo "SKIP: the npm packages three and playwright-core could not be installed (see above)"; exit 77; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Two speeds, two targets each: the second run's duration differs from the first's.
"$panda" --virtual --targets front-mid-left,left-high --speed 0.5 --log "$tmp/run0.csv" >"$tmp/run0.log" 2>&1 \
  || { tail -n 20 "$tmp/run0.log"; echo "FAIL: loom-panda --virtual --speed 0.5"; exit 1; }
"$panda" --virtual --targets front-mid-left,left-high --speed 1.0 --log "$tmp/run1.csv" >"$tmp/run1.log" 2>&1 \
  || { tail -n 20 "$tmp/run1.log"; echo "FAIL: loom-panda --virtual --speed 1.0"; exit 1; }
grep -q "replay data: $tmp/run0.replay.json" "$tmp/run0.log" || { echo "FAIL: loom-panda did not name its replay data"; exit 1; }
page=$("$root/scripts/replay" --out "$tmp/page.html" "$tmp/run0.replay.json" "$tmp/run1.replay.json")
[ "$page" = "$tmp/page.html" ] && [ -s "$page" ] || { echo "FAIL: scripts/replay printed '$page'"; exit 1; }
# Self-contained: no reference to anything outside the file.
if grep -qE '(src|href)="(https?:|//|file:)' "$page"; then echo "FAIL: the page refers to outside files"; exit 1; fi
shots="${LOOM_REPLAY_TEST_SHOTS:-$tmp}"
mkdir -p "$shots"
node "$root/tests/sim/replay/replay_page_test.mjs" "$node_dir" "$chromium" "$page" \
  "$tmp/run0.replay.json" "$tmp/run1.replay.json" "$shots"
