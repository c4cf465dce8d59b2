#!/usr/bin/env bash
# Parts of a render (`render --part i/n` + `merge`) on this machine: what
# the setup every part repeats costs, how n local processes at once compare
# with one process on all cores, and the per-part times a projection to a
# farm frame rests on. Default render (no --seconds) of generated wavy
# glass slabs over a floor (field-like scenes, seeds not used for tuning),
# every part with --threads 2 unless said.
#
#   bash bench/parts.sh > bench/results/parts.md
#
# Per scene and size: the whole render's wall time; n = 1 and 4 parts
# run one after another (sum and largest part); the setup per part from
# the fit t(n) = S + W / n over the parts' mean times; and n = 2 parts run
# at once with --threads 1 each against the whole with --threads 2. Every
# merge is checked against the whole render (bit for bit).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
P=target/release/pathcuts
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
secs() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -1; }

echo "| scene | size | whole (s) | n | parts, sum (s) | largest part (s) | mean part (s) | merged = whole |"
echo "|---|---|---|---|---|---|---|---|"
for spec in "10000 128x128" "10000 256x256" "20000 256x256"; do
  set -- $spec
  tri=$1 size=$2
  dir="$D/slab-$tri"
  [ -d "$dir" ] || $P generate wavy-slab --triangles "$tri" --seed 71 --out "$dir" >/dev/null 2>&1
  scene=$(ls "$dir"/*.toml | head -1)
  whole=$(secs $P render "$scene" --size "$size" --threads 2 --exr "$D/whole.exr")
  fit=""
  for n in 1 4; do
    sum=0 max=0
    for ((i = 0; i < n; i++)); do
      t=$(secs $P render "$scene" --size "$size" --threads 2 --part "$i/$n" --exr "$D/p$i.exr")
      sum=$(python3 -c "print(round($sum + $t, 2))")
      max=$(python3 -c "print(max($max, $t))")
    done
    $P merge "$D"/p?.exr --exr "$D/m.exr" 2>/dev/null
    same=$($P compare "$D/m.exr" "$D/whole.exr" --json | python3 -c "import json,sys; print('yes' if json.load(sys.stdin)['rmse'] == 0 else 'NO')")
    rm -f "$D"/p?.exr
    mean=$(python3 -c "print(round($sum / $n, 2))")
    fit+="$n $mean "
    echo "| slab ${tri} | $size | $whole | $n | $sum | $max | $mean | $same |"
  done
  python3 - $fit <<'EOF' >&2
import sys
v = list(map(float, sys.argv[1:]))
ns, ts = v[0::2], v[1::2]
# least squares t = S + W / n
xs = [1 / n for n in ns]
mx, mt = sum(xs) / len(xs), sum(ts) / len(ts)
W = sum((x - mx) * (t - mt) for x, t in zip(xs, ts)) / sum((x - mx) ** 2 for x in xs)
S = mt - W * mx
print(f"fit: setup per part S = {S:.2f} s, work W = {W:.2f} s (t(n) = S + W / n)")
EOF
  # Two parts at once, one thread each, against the whole on two threads.
  start=$(date +%s.%N)
  $P render "$scene" --size "$size" --threads 1 --part 0/2 --exr "$D/p0.exr" 2>/dev/null &
  $P render "$scene" --size "$size" --threads 1 --part 1/2 --exr "$D/p1.exr" 2>/dev/null &
  wait
  both=$(python3 -c "import time; print(round(time.time() - $start, 2))")
  echo "two processes at once (1 thread each): $both s; whole (2 threads): $whole s" >&2
  rm -f "$D"/p?.exr
done
