# Shared by scripts/*: dependency installation and small output helpers.
# shellcheck shell=bash

LOOM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export LOOM_ROOT

say() { printf '[loom] %s\n' "$*"; }
die() { printf '[loom] error: %s\n' "$*" >&2; exit 1; }

# The Debian packages the project needs: every scripts/deps/*.list, one name a
# line, '#' starts a comment.
loom_packages() {
  cat "$LOOM_ROOT"/scripts/deps/*.list | sed 's/#.*//' | tr -s ' \t' '\n' | sed '/^$/d' | sort -u
}

# Install what is missing (as root, with apt-get), or print the exact command
# and stop when not root.
loom_install_deps() {
  local missing=()
  local p
  for p in $(loom_packages); do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    say "Debian dependencies present"
    return 0
  fi
  local cmd="apt-get install -y --no-install-recommends ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    say "missing Debian packages: ${missing[*]}"
    say "run as root:  apt-get update && $cmd"
    exit 1
  fi
  say "installing ${#missing[@]} Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq || die "apt-get update failed"
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-install-recommends ${missing[*]} >/tmp/loom-apt.log 2>&1 \
    || { tail -n 30 /tmp/loom-apt.log >&2; die "apt-get install failed (log: /tmp/loom-apt.log)"; }
}

loom_jobs() { nproc 2>/dev/null || echo 2; }

# The npm packages of the replay tools (scripts/lib/replay/package.json and its lock: three.js
# for the replay pages, playwright-core for their browser test), installed with `npm ci` into
# LOOM_REPLAY_NODE_DIR (default build/replay-node) unless they are there at the locked versions.
# Prints that folder; says why and returns 1 where they cannot be had (no npm, no registry).
loom_replay_node_modules() {
  local dir="${LOOM_REPLAY_NODE_DIR:-$LOOM_ROOT/build/replay-node}"
  local src="$LOOM_ROOT/scripts/lib/replay"
  if [ -f "$dir/package-lock.json" ] && cmp -s "$src/package-lock.json" "$dir/package-lock.json" \
     && [ -f "$dir/node_modules/three/package.json" ] && [ -f "$dir/node_modules/playwright-core/package.json" ]; then
    echo "$dir"
    return 0
  fi
  if ! command -v npm >/dev/null 2>&1; then
    say "npm not found: the replay tools need Node.js with npm (scripts/deps/replay.list)" >&2
    return 1
  fi
  mkdir -p "$dir"
  cp "$src/package.json" "$src/package-lock.json" "$dir/" || return 1
  say "installing the replay tools' npm packages (three.js, playwright-core) into $dir" >&2
  if ! (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) >"$dir/npm.log" 2>&1; then
    tail -n 5 "$dir/npm.log" >&2
    say "npm ci failed (log: $dir/npm.log)" >&2
    rm -f "$dir/package-lock.json"
    return 1
  fi
  echo "$dir"
}
