#!/usr/bin/env bash
# Path cuts per shading point on the slab at 1.1k, 4.1k and 15.7k specular
# triangles (res 21, 42, 84), TT, each variant: admitted tuples, tuples with
# a solution, node tuples visited and microseconds, the mean of 3 pixels of
# a 64x64 image, for two builds side by side (before and after a change):
#
#   bash bench/path-cuts-medium.sh OLD_BINARY NEW_BINARY
#
# Rows: | res | variant | build | admitted | with solution | visited | us |
set -euo pipefail
OLD=$1; NEW=$2
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
for res in 21 42 84; do
  "$NEW" generate slab --resolution $res --out "$D/s$res" >/dev/null 2>&1
done
for res in 21 42 84; do
  for v in plain specialized refined; do
    for bin in OLD NEW; do
      B=${!bin}
      out=""
      for px in 32,45 36,48 40,40; do
        out+=$($B tuples $D/s$res/slab.toml --chain TT --pixel $px --size 64x64 --method pathcuts --variant $v 2>/dev/null)$'\n'
      done
      printf '%s' "$out" | python3 -c "
import json,sys
rows=[json.loads(l) for l in sys.stdin if l.strip()]
n=len(rows)
print(f\"| $res | $v | $bin | {sum(r['admissible'] for r in rows)/n:,.0f} | {sum(r['with_solution'] for r in rows)/n:.2f} | {sum(r['nodes_visited'] for r in rows)/n:,.0f} | {sum(r['microseconds'] for r in rows)/n:,.0f} |\")"
    done
  done
done
