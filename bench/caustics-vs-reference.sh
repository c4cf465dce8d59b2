#!/usr/bin/env bash
# The deterministic caustic of each shipped scene against the light tracer
# restricted to the same chain (the record), at 256x256.
#
#   bash bench/caustics-vs-reference.sh [TARGET_NOISE] [SPP]
#
# For each scene: pathcuts' caustic (camera specular depth 0, no direct
# light, SPP samples per pixel, default 64), and a reference traced as two
# independent halves (`reference --halves`), whose mean's noise is
# relMSE(A, B) / 4. A calibration run of 2^24 photons sets the photon count
# that brings the noise to TARGET_NOISE (default 7e-5, to land below 1e-4).
# Results go to bench/out/ and are printed as a Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET=${1:-7e-5}
SPP=${2:-64}
cargo build --release -q
P=target/release/pathcuts
OUT=bench/out
mkdir -p "$OUT"
printf '| scene | chain | pathcuts s | photons | reference s | noise of reference | relMSE | relMSE - noise | bias |\n|---|---|---|---|---|---|---|---|---|\n'
for s in slab bench/scenes/pool-floor ring sphere plates; do
  case $s in bench/*) f=$s.toml; n=pool ;; *) f=scenes/$s.toml; n=$s ;; esac
  chain=$(grep '^chains' "$f" | cut -d'"' -f2)
  t0=$(date +%s.%N)
  $P render "$f" --size 256x256 --spp "$SPP" --max-depth 0 --no-direct-light --exr "$OUT/$n-det.exr" 2>/dev/null
  t1=$(date +%s.%N)
  ref() { $P reference "$f" --size 256x256 --chains "$chain" --max-depth 64 --halves --json --photons "$1" --seed 1 --exr "$OUT/$n-ref.exr" 2>/dev/null; }
  cal=$(ref 16777216)
  photons=$(python3 -c "import json,sys,math; n=json.loads(sys.argv[1])['noise']; print(max(16777216, 4096*math.ceil(16777216*n/float(sys.argv[2])/4096)))" "$cal" "$TARGET")
  if [ "$photons" -gt 16777216 ]; then r=$(ref "$photons"); else r=$cal; fi
  dc=$($P compare "$OUT/$n-det.exr" "$OUT/$n-ref.exr" --json --threshold 0.01 --out "$OUT/$n-error.png")
  python3 - "$n" "$chain" "$t0" "$t1" "$r" "$dc" <<'PY'
import json, sys
n, chain, t0, t1, r, dc = sys.argv[1:]
r, dc = json.loads(r), json.loads(dc)
print(f"| {n} | {chain} | {float(t1)-float(t0):.1f} | {r['photons']:,} | {r['seconds']:.0f} | {r['noise']:.2e} "
      f"| {dc['relmse']:.2e} | {dc['relmse']-r['noise']:.2e} | {100*dc['bias']:+.2f}% |")
PY
done
