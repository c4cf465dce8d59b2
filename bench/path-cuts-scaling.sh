#!/usr/bin/env bash
# Path cuts at scale: admissible tuples per shading point and per
# true solution, microseconds per shading point, per variant, on the slab at
# about 1k, 4k and 16k specular triangles (TT), the pool seen from under
# the water (T), and a glass slab over the pool's water (TTT: light -> slab
# top -> slab bottom -> water -> pool floor); then per-pixel against
# per-tile traversal (`pathcuts tuples --tile N`). Slow finders are run at
# fewer pixels, or skipped, on the big meshes (see the tables).
#
#   bash bench/path-cuts-scaling.sh > bench/results/path-cuts-raw.md
#
# With `critical [BASE]` only the rows of the critical-cone comparison are
# run (TT slab 1k/4k/16k, pool T, TTT; the per-tile TT rows), each also with
# the binary BASE (a build from before the cut) when given, and the columns
# `cut_critical` and `refine_cut_critical` (per point) are added:
#
#   bash bench/path-cuts-scaling.sh critical /tmp/pathcuts-before
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
P=target/release/pathcuts
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
tris() { $P info "$1" 2>/dev/null | sed -n 's/^triangles: \([0-9]*\).*/\1/p'; }
row() { # label scene-file chain method variant pixels...
  local label=$1 f=$2 chain=$3 method=$4 variant=$5; shift 5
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
per = f'{a / w:,.0f}' if w > 0 else '-'
print(f'| $label | $chain | $method | $variant | {n} | {a:,.1f} | {w:.2f} | {per} | {t:,.0f} |')"
}
tile() { # label scene-file chain variant n pixel
  $P tuples "$2" --chain "$3" --variant "$4" --tile "$5" --pixel "$6" --size 64x64 2>/dev/null | python3 -c "
import json, sys
r = json.loads(sys.stdin.read()); n = max(r['pixels'], 1); p = r['per_pixel']; t = r['per_tile']
print(f\"| $1 | $3 | $4 | {r['tile']}x{r['tile']} ({n} px) | {p['tested']/n:,.0f} | {p['admissible']/n:,.1f} | {p['microseconds']/n:,.0f} | {t['tile_tuples']:,} | {t['tested']/n:,.0f} | {t['admissible']/n:,.1f} | {t['microseconds']/n:,.0f} | {p['microseconds']/max(t['microseconds'],1):.1f}x | {r['superset']} |\")"
}
for res in 21 42 86; do
  $P generate slab --out "$D/slab$res" --resolution $res >/dev/null 2>&1
done
mkdir -p "$D/ttt"
$P generate slab --out "$D/ttt8" --resolution 8 >/dev/null 2>&1
cp -r "$D/ttt8/slab" "$D/ttt/slab8"
cp scenes/pool/floor.obj scenes/pool/walls.obj scenes/pool/water.obj "$D/ttt/"
sed -e 's#file = "\.\./\.\./scenes/pool/#file = "#' -e 's/chains = \["T"\]/chains = ["TTT"]/' \
  bench/scenes/pool-underwater.toml > "$D/ttt/ttt.toml"
cat >> "$D/ttt/ttt.toml" <<'TOML'

[materials.glass]
type = "dielectric"
int_ior = 1.5
ext_ior = 1.0

[[mesh]]
file = "slab8/slab.obj"
material = "glass"
transform = [{ translate = [0.0, 0.6, 0.0] }]
TOML
if [ "${1:-}" = critical ]; then
  BASE=${2:-}
  crow() { # binary label scene-file chain variant pixels...
    local b=$1 label=$2 f=$3 chain=$4 variant=$5; shift 5
    for px in "$@"; do
      $b tuples "$f" --chain "$chain" --pixel "$px" --size 64x64 --variant "$variant" 2>/dev/null; echo
    done | python3 -c "
import json, sys
rows = [json.loads(l) for l in sys.stdin if l.strip()]
n = len(rows); a = sum(r['admissible'] for r in rows) / n; w = sum(r['with_solution'] for r in rows) / n
t = sum(r['microseconds'] for r in rows) / n
cc = sum(r['path_cuts'].get('cut_critical', 0) for r in rows) / n
rc = sum(r['path_cuts'].get('refine_cut_critical', 0) for r in rows) / n
print(f'| $label | $chain | $variant | {n} | {a:,.1f} | {w:.2f} | {t:,.0f} | {cc:,.0f} | {rc:,.0f} |')"
  }
  both() { # label scene-file chain variant pixels...
    local label=$1; shift
    if [ -n "$BASE" ]; then crow "$BASE" "before: $label" "$@"; fi
    crow "$P" "after: $label" "$@"
  }
  printf '| scene | chain | variant | pixels | admissible / point | with solution / point | us / point | cut_critical / point | refine_cut_critical / point |\n|---|---|---|---|---|---|---|---|---|\n'
  for res in 21 42; do
    for v in plain specialized refined; do both "slab res $res" "$D/slab$res/slab.toml" TT $v 32,45 36,48 40,40; done
  done
  f=bench/scenes/pool-underwater.toml
  for v in plain specialized refined; do both pool "$f" T $v 32,32 20,40 44,28; done
  for v in plain specialized refined; do crow "$P" "after: slab res 86" "$D/slab86/slab.toml" TT $v 32,45; done
  for v in plain refined; do crow "$P" "after: slab res 8 over pool water" "$D/ttt/ttt.toml" TTT $v 32,32; done
  echo
  printf '| scene | chain | variant | tile | per pixel: tested / px | admissible / px | us / px | per tile: tile tuples | tested / px | admissible / px | us / px | speed-up | tile ⊇ pixel |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
  tile "slab res 21" "$D/slab21/slab.toml" TT refined 4 30,44
  tile "slab res 42" "$D/slab42/slab.toml" TT refined 2 32,45
  tile "slab res 21" "$D/slab21/slab.toml" TT specialized 4 30,44
  tile "slab res 42" "$D/slab42/slab.toml" TT plain 4 30,44
  exit 0
fi
echo "## Per shading point"
echo
printf '| scene (triangles) | chain | method | variant | pixels | admissible / point | with solution / point | admissible / solution | us / point |\n|---|---|---|---|---|---|---|---|---|\n'
for res in 21 42; do
  f="$D/slab$res/slab.toml"; l="slab res $res ($(tris "$f"))"
  row "$l" "$f" TT brute plain 32,45 36,48
  for v in plain specialized affine combined refined; do row "$l" "$f" TT pathcuts $v 32,45 36,48; done
done
f="$D/slab86/slab.toml"; l="slab res 86 ($(tris "$f"))"
for v in plain specialized refined; do row "$l" "$f" TT pathcuts $v 32,45; done
f=bench/scenes/pool-underwater.toml; l="pool under water ($(tris "$f"))"
row "$l" "$f" T brute plain 32,32 20,40 44,28
for v in plain specialized affine combined refined; do row "$l" "$f" T pathcuts $v 32,32 20,40 44,28; done
f="$D/ttt/ttt.toml"; l="slab res 8 over pool water ($(tris "$f"))"
for v in plain refined; do row "$l" "$f" TTT pathcuts $v 32,32; done
echo
echo "## Per pixel against per tile"
echo
printf '| scene (triangles) | chain | variant | tile | per pixel: tested / px | admissible / px | us / px | per tile: tile tuples | tested / px | admissible / px | us / px | speed-up | tile ⊇ pixel |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for res in 21 42; do
  f="$D/slab$res/slab.toml"; l="slab res $res ($(tris "$f"))"
  tile "$l" "$f" TT plain 4 30,44
done
tile "slab res 21 ($(tris "$D/slab21/slab.toml"))" "$D/slab21/slab.toml" TT refined 4 30,44
tile "slab res 42 ($(tris "$D/slab42/slab.toml"))" "$D/slab42/slab.toml" TT refined 2 32,45
tile "slab res 86 ($(tris "$D/slab86/slab.toml"))" "$D/slab86/slab.toml" TT plain 2 32,45
tile "pool under water ($(tris bench/scenes/pool-underwater.toml))" bench/scenes/pool-underwater.toml T plain 8 28,28
tile "pool under water ($(tris bench/scenes/pool-underwater.toml))" bench/scenes/pool-underwater.toml T refined 8 28,28
