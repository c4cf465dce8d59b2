#!/usr/bin/env bash
# Makes the small Mitsuba 3 references that tests/mitsuba_references.rs
# compares the default render against (tests/mitsuba_refs/NAME/: the
# scene as `pathcuts export --mitsuba` writes it, at 64x64, Mitsuba's
# `ptracer` image of it as the mean of two halves, and its noise).
#
#     bash bench/mitsuba/references.sh [SECONDS_PER_HALF [NAME...]]
#
# SECONDS_PER_HALF defaults to 150; NAMEs (box, slab, pool) pick
# references (default: all).
#
# `pool` is the shipped pool seen from above with every chain to its
# depth, its point light made a sphere of radius 0.5 of the same
# intensity (radiance I / (pi r^2)), judged by Mitsuba's `path` (`ptracer`
# cannot see the floor through the water).
#
# PC=path/to/pathcuts uses that binary instead of building one.
#
# The scenes are made by `pathcuts generate`; the indirect light's
# estimators were chosen looking at these two (BENCHMARKS.md reports
# others). Re-run it when the exporter or a scene changes.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
seconds="${1:-150}"
[ -x bench/.venv/bin/python ] || bash bench/mitsuba/setup.sh
[ -n "${PC:-}" ] || cargo build --release --quiet
pc="${PC:-$root/target/release/pathcuts}"
make_ref() {
  local name="$1"; shift
  local tmp dir
  tmp="$(mktemp -d)"
  "$pc" generate "$@" --out "$tmp" > /dev/null
  dir="tests/mitsuba_refs/$name"
  rm -rf "$dir"
  mkdir -p "$dir"
  # Every chain to the depth, not the shipped scene's own.
  sed -i '/^chains = /d' "$tmp"/*.toml
  # Mitsuba's max_depth 8: the scenes' six specular vertices, the diffuse
  # one and the camera.
  "$pc" export "$tmp"/*.toml --mitsuba "$dir/scene.xml" --mitsuba-max-depth 8 > /dev/null
  if [ "$name" = pool ]; then
    python3 - "$dir/scene.xml" <<'PY'
import math, re, sys
path = sys.argv[1]
s = open(path).read()
m = re.search(r'<emitter type="point">\s*<point name="position" value="([^"]*)"/>\s*'
              r'<rgb name="intensity" value="([^,"]*)[^"]*"/>\s*</emitter>', s)
r = 0.5
radiance = float(m.group(2)) / (math.pi * r * r)
sphere = (f'<shape type="sphere"><point name="center" value="{m.group(1)}"/>'
          f'<float name="radius" value="{r}"/><emitter type="area">'
          f'<rgb name="radiance" value="{radiance}"/></emitter></shape>')
s = s.replace(m.group(0), sphere).replace('type="ptracer"', 'type="path"')
open(path, "w").write(s)
PY
  fi
  sed -i 's/name="width" value="[0-9]*"/name="width" value="64"/; s/name="height" value="[0-9]*"/name="height" value="64"/' "$dir/scene.xml"
  (cd bench/mitsuba && ../.venv/bin/python references.py "$root/$dir/scene.xml" \
    --seconds "$seconds" --out "$root/$dir/reference.exr" --json "$root/$dir/reference.json")
  rm -rf "$tmp"
}
shift || true
names="${*:-box slab pool}"
for name in $names; do
  case "$name" in
    box) make_ref box box --resolution 12 ;;
    slab) make_ref slab wavy-slab --triangles 2000 --seed 7 ;;
    pool) make_ref pool pool --resolution 16 ;;
    *) echo "unknown reference '$name' (box, slab, pool)" >&2; exit 2 ;;
  esac
done
