#!/bin/sh
# docs/tuning.md against loom-paper: its table of defaults equals `loom-paper params` (every
# parameter, each value), and every `--set NAME=` it quotes names a parameter --set knows.
# Usage: tuning_doc_test.sh DOC LOOM_PAPER
set -eu
doc=$1
paper=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$paper" params > "$tmp/program"
# Table rows: | `NAME` | VALUE | meaning |
sed -n 's/^| `\([A-Za-z0-9_.]*\)` | \([^ |]*\) |.*/\1 \2/p' "$doc" > "$tmp/doc"
status=0
if ! awk 'NR == FNR { want[$1] = $2; next }
          { if (!($1 in want)) { print "docs/tuning.md lists " $1 ", which loom-paper params does not"; bad = 1 }
            else if (want[$1] + 0 != $2 + 0) { print $1 ": docs/tuning.md says " $2 ", the default is " want[$1]; bad = 1 }
            seen[$1] = 1 }
          END { for (n in want) if (!(n in seen)) { print "docs/tuning.md does not list " n; bad = 1 }
                exit bad }' "$tmp/program" "$tmp/doc"; then
  status=1
fi
grep -o -- '--set [a-z][a-z0-9_.]*=' "$doc" | sed 's/--set //; s/=$//' | sort -u > "$tmp/quoted"
while read -r name; do
  if ! grep -q "^$name " "$tmp/program"; then
    echo "docs/tuning.md quotes --set $name=..., which is no parameter (loom-paper params)"
    status=1
  fi
done < "$tmp/quoted"
[ "$status" -eq 0 ] && echo "docs/tuning.md: $(wc -l < "$tmp/doc") parameters as loom-paper params, $(wc -l < "$tmp/quoted") quoted --set names known"
exit "$status"
