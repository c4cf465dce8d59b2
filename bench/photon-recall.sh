#!/usr/bin/env bash
# Recall of photon-traced tuples: per shipped scene, the caustic
# alone (`--max-depth 0 --no-direct-light`) rendered with photon tuples at
# 10^4..10^7 photons and three gather radii (the default, about 64 photons
# per gather at each count; r1 = the default radius at 10^6 photons; r2 =
# 2 r1), against the image of a complete finder:
#   pool (from under the water): the hybrid (photons union path cuts), also
#     rendered with plain path cuts for the time per shading point;
#   ring: photons at 10^7 with r2 (its folds put two solutions in one tuple,
#     which path cuts' single start misses), with the hybrid and path cuts
#     rendered as checks;
#   slab, sphere: path cuts cost 0.5-1.4 s per shading point here, so the
#     reference is photons at 10^7 with r2, itself checked against the hybrid
#     and path cuts on a 12x12, 1 spp image;
#   plates (T^30): path cuts are unaffordable; the reference is photons at
#     10^7 with r2.
# Energy found = 1 + bias of `pathcuts compare --threshold 0` (sum of
# luminance against the reference's); solutions found = accepted solutions
# against the reference's (`--stats`). Prints markdown tables; writes the
# missed-energy picture (`pathcuts compare --out`, blue: missing) of each
# scene below 99.9% at its operating point (the most photons traced in under
# a second, default radius) to bench/results/photon-missed-SCENE.png.
# Photon counts are rounded up to batches of 4096 per light and chain.
#
#   bash bench/photon-recall.sh            # images and stats in a temp folder
#   KEEP=/tmp/recall bash bench/photon-recall.sh
#   REPORT_ONLY=1 KEEP=/tmp/recall bash bench/photon-recall.sh   # tables again
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
P=$PWD/target/release/pathcuts
SIZE=${SIZE:-128x128}
export SIZE
SPP=${SPP:-4}
COUNTS=${COUNTS:-"10000 100000 1000000 10000000"}
SMALL=${SMALL:-12x12}
export SMALL
LAST=${COUNTS##* }
D=${KEEP:-$(mktemp -d)}
mkdir -p "$D" bench/results
C="--max-depth 0 --no-direct-light"

# render NAME SCENE TAG SIZE SPP ARGS...: the caustic, its EXR and stats.
render() {
  local name=$1 scene=$2 tag=$3 size=$4 spp=$5; shift 5
  $P render "$scene" --size "$size" --spp "$spp" $C --exr "$D/$name-$tag.exr" \
    --stats "$D/$name-$tag.json" "$@" 2>/dev/null
}
# cmp NAME TAG REFTAG: compare an image with the reference.
cmp() {
  $P compare "$D/$1-$2.exr" "$D/$1-$3.exr" --threshold 0 --json > "$D/$1-$2.vs.$3.json"
}
radius() { python3 -c "import json; print('%.3g' % json.load(open('$1'))['photons']['radius'])"; }

SCENES="slab:scenes/slab.toml pool:bench/scenes/pool-underwater.toml ring:scenes/ring.toml sphere:scenes/sphere.toml plates:scenes/plates.toml"
if [ -n "${REPORT_ONLY:-}" ]; then SCENES=""; else : > "$D/runs.txt"; : > "$D/refs.txt"; fi
for entry in $SCENES; do
  name=${entry%%:*}; scene=${entry#*:}
  echo "[$(date -u +%H:%M:%S)] $name" >&2
  render "$name" "$scene" probe "$SIZE" "$SPP" --photons 1000000
  r1=$(radius "$D/$name-probe.json")
  r2=$(python3 -c "print('%.3g' % (2 * $r1))")
  for n in $COUNTS; do
    render "$name" "$scene" "n$n-auto" "$SIZE" "$SPP" --photons "$n"
    render "$name" "$scene" "n$n-r1" "$SIZE" "$SPP" --photons "$n" --radius "$r1"
    render "$name" "$scene" "n$n-r2" "$SIZE" "$SPP" --photons "$n" --radius "$r2"
    printf '%s n%s-auto auto\n%s n%s-r1 %s\n%s n%s-r2 %s\n' "$name" "$n" "$name" "$n" "$r1" "$name" "$n" "$r2" >> "$D/runs.txt"
  done
  case $name in
    pool|ring)
      render "$name" "$scene" hybrid "$SIZE" "$SPP" --tuples hybrid --photons 1000000
      render "$name" "$scene" pathcuts "$SIZE" "$SPP" --tuples pathcuts
      echo "$name pathcuts -" >> "$D/runs.txt"
      # The ring's caustic has folds, where two solutions share a tuple: path
      # cuts (one start per tuple) miss the second, photons' second starts
      # find it; its reference is the largest photon run, the hybrid a check.
      if [ "$name" = ring ]; then ref=n$LAST-r2; echo "$name hybrid -" >> "$D/runs.txt"; else ref=hybrid; fi ;;
    slab|sphere)
      ref=n$LAST-r2
      render "$name" "$scene" small-hybrid "$SMALL" 1 --tuples hybrid --photons 1000000
      render "$name" "$scene" small-pathcuts "$SMALL" 1 --tuples pathcuts
      render "$name" "$scene" small-ref "$SMALL" 1 --photons "$LAST" --radius "$r2"
      render "$name" "$scene" small-default "$SMALL" 1 --photons 1000000
      for t in small-pathcuts small-ref small-default; do cmp "$name" "$t" small-hybrid; done ;;
    plates)
      ref=n$LAST-r2
      s=$(date +%s.%N)
      if timeout 20 $P tuples "$scene" --chain 'T^30' --pixel 64,80 --size 128x128 \
          --method pathcuts > "$D/plates-pathcuts-point.json" 2>/dev/null; then
        echo "plates path cuts at one point: finished" >&2
      else
        echo "plates path cuts at one point: not finished after $(python3 -c "print(round($(date +%s.%N) - $s, 1))") s" > "$D/plates-pathcuts-point.txt"
      fi ;;
  esac
  echo "$name $ref" >> "$D/refs.txt"
  while read -r nm tag _; do
    [ "$nm" = "$name" ] && [ "$tag" != "$ref" ] && cmp "$name" "$tag" "$ref"
  done < "$D/runs.txt"
done

python3 - "$D" <<'EOF'
import json, os, sys
d = sys.argv[1]
refs = dict(l.split() for l in open(f"{d}/refs.txt"))
runs = [l.split() for l in open(f"{d}/runs.txt")]
def st(name, tag): return json.load(open(f"{d}/{name}-{tag}.json"))
def energy(name, tag, ref):
    if tag == ref: return 1.0
    return 1.0 + json.load(open(f"{d}/{name}-{tag}.vs.{ref}.json"))["bias"]
def per_point_us(s):
    p = s["photons"]
    return 1e6 * (s["seconds"] - p["trace_seconds"]) / max(1, s["shading_points"])
print("| scene | reference | photons | radius | stored | trace s | bytes (records + grid) | tuples / point | energy found | solutions found | us / point |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
oper = {}
for name, tag, radius in runs:
    if tag in ("pathcuts", "hybrid"): continue
    ref = refs[name]
    s, r = st(name, tag), st(name, ref)
    p = s["photons"]
    e = energy(name, tag, ref)
    sol = s["accepted"] / max(1, r["accepted"])
    n = int(tag[1:].split("-")[0])
    rad = "%.3g (default)" % p["radius"] if radius == "auto" else radius
    mark = " (ref)" if tag == ref else ""
    print(f"| {name} | {ref} | {n:.0e} | {rad}{mark} | {p['stored']:,} | {p['trace_seconds']:.2f} | "
          f"{p['bytes']/1e6:.1f} + {p['index_bytes']/1e6:.1f} MB | {p['tuples']/max(1,p['gathers']):.2f} | "
          f"{100*e:.3f}% | {100*sol:.3f}% | {per_point_us(s):.1f} |")
    if radius == "auto" and p["trace_seconds"] < 1.0:
        if name not in oper or oper[name][0] < n: oper[name] = (n, tag, e, sol, per_point_us(s))
print()
print("| scene | complete finder | us / point | photons at the operating point | energy | solutions | us / point | speed-up |")
print("|---|---|---|---|---|---|---|---|")
for name in refs:
    n, tag, e, sol, us = oper.get(name, (0, "-", 0, 0, 0))
    if os.path.exists(f"{d}/{name}-pathcuts.json"):
        pc = st(name, "pathcuts"); base = 1e6 * pc["seconds"] / pc["shading_points"]; what = f"path cuts {os.environ.get('SIZE','128x128')}"
    elif os.path.exists(f"{d}/{name}-small-pathcuts.json"):
        pc = st(name, "small-pathcuts"); base = 1e6 * pc["seconds"] / pc["shading_points"]; what = "path cuts " + os.environ.get("SMALL", "12x12")
    else:
        base = None; what = "path cuts, one point"
        t = f"{d}/plates-pathcuts-point.txt"
        if os.path.exists(t):
            secs = float(open(t).read().split("after ")[1].split(" s")[0])
            base = 1e6 * secs; what += f": not finished in {secs:.0f} s"
    if base is None:
        print(f"| {name} | {what} | - | {n:.0e} ({tag}) | {100*e:.3f}% | {100*sol:.3f}% | {us:.1f} | - |")
        continue
    lb = "> " if what.startswith("path cuts, one") else ""
    print(f"| {name} | {what} | {lb}{base:,.0f} | {n:.0e} ({tag}) | {100*e:.3f}% | {100*sol:.3f}% | {us:.1f} | {lb}{base/us:,.0f}x |")
print()
print(f"Checks of the references ({os.environ.get('SMALL', '12x12')}, 1 spp, against the hybrid):")
for name in refs:
    for t in ["small-pathcuts", "small-ref", "small-default"]:
        f = f"{d}/{name}-{t}.vs.small-hybrid.json"
        if os.path.exists(f):
            a, h = st(name, t), st(name, "small-hybrid")
            print(f"- {name} {t}: energy {100*(1+json.load(open(f))['bias']):.3f}%, solutions {a['accepted']}/{h['accepted']}, "
                  f"{per_point_us(a):,.0f} us / point after tracing (hybrid {per_point_us(h):,.0f})")
if os.path.exists(f"{d}/ring-hybrid.vs.{refs.get('ring')}.json"):
    a, r = st("ring", "hybrid"), st("ring", refs["ring"])
    print(f"- ring hybrid (photons union path cuts, one start per tuple) vs {refs['ring']}: energy "
          f"{100*energy('ring', 'hybrid', refs['ring']):.4f}%, solutions {a['accepted']}/{r['accepted']}")
for name in ["pool", "ring"]:
    if os.path.exists(f"{d}/{name}-pathcuts.vs.hybrid.json"):
        a, h = st(name, "pathcuts"), st(name, "hybrid")
        print(f"- {name} path cuts vs hybrid: energy {100*(1+json.load(open(f'{d}/{name}-pathcuts.vs.hybrid.json'))['bias']):.4f}%, "
              f"solutions {a['accepted']}/{h['accepted']}; hybrid: {h['hybrid']}")
worst = min(oper, key=lambda k: oper[k][2])
print(f"\nworst at the operating point: {worst} {oper[worst][1]} ({100*oper[worst][2]:.3f}%)")
with open(f"{d}/missed.txt", "w") as f:
    for k, (n, tag, e, sol, us) in oper.items():
        if e < 0.999 or k == worst:
            f.write(f"{k} {tag} {refs[k]}\n")
EOF
while read -r w tag ref; do
  $P compare "$D/$w-$tag.exr" "$D/$w-$ref.exr" --threshold 0 --scale 0.25 \
    --out "bench/results/photon-missed-$w.png" >&2
  echo "missed-energy picture: bench/results/photon-missed-$w.png ($w, $tag against $ref)" >&2
done < "$D/missed.txt"
echo "images and stats in $D" >&2
