#!/usr/bin/env bash
# Admissible tuples and time per shading point of each tuple finder:
# TT on the slab at three tessellations, T on the pool (seen from under the
# water, so the pixels see the floor directly), at a few pixels.
#
#   bash bench/path-cuts.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
P=target/release/pathcuts
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
printf '| scene | triangles | chain | method | variant | admissible / point | with solution / point | us / point |\n|---|---|---|---|---|---|---|---|\n'
run() { # scene-file chain method variant pixels...
  local f=$1 chain=$2 method=$3 variant=$4; shift 4
  local tris; tris=$($P info "$f" 2>/dev/null | sed -n 's/^triangles: \([0-9]*\).*/\1/p')
  local out=""
  for px in "$@"; do
    out+=$($P tuples "$f" --chain "$chain" --pixel "$px" --size 64x64 --method "$method" --variant "$variant" 2>/dev/null)$'\n'
  done
  printf '%s' "$out" | python3 -c "
import json, sys
rows = [json.loads(l) for l in sys.stdin if l.strip()]
n = len(rows)
a = sum(r['admissible'] for r in rows) / n
w = sum(r['with_solution'] for r in rows) / n
t = sum(r['microseconds'] for r in rows) / n
print(f'| $(basename "$f" .toml) | $tris | $chain | $method | $variant | {a:.1f} | {w:.2f} | {t:.0f} |')"
}
for res in 8 16 32; do
  $P generate slab --out "$D/slab$res" --resolution $res >/dev/null 2>&1
  f="$D/slab$res/slab.toml"
  run "$f" TT brute plain 32,45 28,50 36,48
  for v in plain specialized affine combined; do run "$f" TT pathcuts $v 32,45 28,50 36,48; done
  run "$f" TT photons plain 32,45 28,50 36,48
done
for v in plain specialized affine combined; do run bench/scenes/pool-underwater.toml T pathcuts $v 32,32 20,40 44,28; done
run bench/scenes/pool-underwater.toml T brute plain 32,32 20,40 44,28
run bench/scenes/pool-underwater.toml T photons plain 32,32 20,40 44,28
