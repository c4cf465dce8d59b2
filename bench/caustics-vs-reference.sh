#!/usr/bin/env bash
# The deterministic caustic of each shipped scene against the light tracer
# restricted to the same chain (issue 4's record), at 256x256.
#
#   bash bench/caustics-vs-reference.sh [PHOTONS_PER_HALF]
#
# For each scene: pathcuts' caustic (camera specular depth 0, no direct
# light, 16 spp), two independent reference halves A and B, and a full
# reference C with the photons of both. The noise of C is estimated as
# relMSE(A, B) / 4. Results go to bench/out/ and are printed as a table.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-16777216}
cargo build --release -q
P=target/release/pathcuts
OUT=bench/out
mkdir -p "$OUT"
printf '| scene | chain | pathcuts s | relMSE vs C | noise of C | bias |\n|---|---|---|---|---|---|\n'
for s in slab bench/scenes/pool-underwater ring sphere plates; do
  case $s in bench/*) f=$s.toml; n=pool ;; *) f=scenes/$s.toml; n=$s ;; esac
  chain=$(grep '^chains' "$f" | cut -d'"' -f2)
  t0=$(date +%s.%N)
  $P render "$f" --size 256x256 --spp 16 --max-depth 0 --no-direct-light --exr "$OUT/$n-det.exr" 2>/dev/null
  t1=$(date +%s.%N)
  for seed in 1 2; do
    $P reference "$f" --size 256x256 --chains "$chain" --max-depth 64 --photons "$N" --seed $seed --exr "$OUT/$n-ref$seed.exr" 2>/dev/null
  done
  $P reference "$f" --size 256x256 --chains "$chain" --max-depth 64 --photons $((2 * N)) --seed 3 --exr "$OUT/$n-ref.exr" 2>/dev/null
  ab=$($P compare "$OUT/$n-ref1.exr" "$OUT/$n-ref2.exr" --json)
  dc=$($P compare "$OUT/$n-det.exr" "$OUT/$n-ref.exr" --json --threshold 0.01 --out "$OUT/$n-error.png")
  python3 - "$n" "$chain" "$t0" "$t1" "$ab" "$dc" <<'PY'
import json, sys
n, chain, t0, t1, ab, dc = sys.argv[1:]
ab, dc = json.loads(ab), json.loads(dc)
print(f"| {n} | {chain} | {float(t1)-float(t0):.1f} | {dc['relmse']:.2e} | {ab['relmse']/4:.2e} | {100*dc['bias']:+.2f}% |")
PY
done
