#!/usr/bin/env bash
# The talk's comparison of the two costs from the start (1/3, 1/3) on the
# chain of 30 refractions (scenes/plates.toml): the image with each cost,
# the accepted solutions per sample with the path-cuts cost, and where it
# loses energy against the normalization-free cost (blue: missing).
# Writes bench/results/cost-*.png and prints the counts.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
P=target/release/pathcuts
T=$(mktemp -d)
for c in normalization-free path-cuts; do
  $P render scenes/plates.toml --size 128x128 --newton-start grid --cost "$c" \
    -o "bench/results/cost-$c.png" --stats "$T/$c.json" 2>&1 | grep caustics | sed "s/^/$c: /"
  $P render scenes/plates.toml --size 128x128 --newton-start grid --cost "$c" \
    --max-depth 0 --no-direct-light --exr "$T/$c.exr" 2>/dev/null
done
$P render scenes/plates.toml --size 128x128 --newton-start grid --cost path-cuts \
  --false-color solutions -o bench/results/cost-path-cuts-solutions.png 2>/dev/null
$P compare "$T/path-cuts.exr" "$T/normalization-free.exr" --threshold 0.01 \
  --out bench/results/cost-path-cuts-missed.png
rm -rf "$T"
