#!/usr/bin/env bash
# The README's gallery: every shipped scene rendered by the default
# `pathcuts render`, nothing else, to docs/gallery/NAME.png (256 x 256; the
# first image, glass, at its own 512 x 512), with the wall time of each.
#
#   bash docs/gallery.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
mkdir -p docs/gallery
for name in glass slab pool ring sphere plates; do
  size=()
  [ "$name" = glass ] || size=(--size 256x256)
  start=$(date +%s%N)
  target/release/pathcuts render "scenes/$name.toml" "${size[@]}" \
    -o "docs/gallery/$name.png" 2>/dev/null
  end=$(date +%s%N)
  echo "$name: $(( (end - start) / 1000000 )) ms"
done
