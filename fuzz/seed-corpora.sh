#!/usr/bin/env bash
# Seeds the fuzz corpora fuzz/corpus/<target>/ from the shipped scenes, the
# shared scenes (when present) and a few hand-written inputs.
#
#   fuzz/seed-corpora.sh
#
# Environment: PATHCUTS (the pathcuts binary, default target/release/pathcuts,
# built when missing), PATHCUTS_SHARED_SCENES (default ../shared/scenes
# relative to the repository, then ../../shared/scenes; skipped when absent).
#
# Mesh and include names in the seed scenes are rewritten to the files of
# the fuzz targets' fixture directory (quad.obj, tri.obj, tet.ply,
# tet_bin.ply, inc.xml: see fuzz/src/lib.rs), so that seeds load fully.
# Big OBJ meshes are cut to their first $MAX_VERTICES vertices and the faces
# that only use those. The corpora are generated: fuzz/corpus is gitignored.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
corpus=$here/corpus
MAX_VERTICES=${MAX_VERTICES:-150}
MAX_PLY_BYTES=${MAX_PLY_BYTES:-16384}

pathcuts=${PATHCUTS:-$root/target/release/pathcuts}
if [[ ! -x $pathcuts ]]; then
    (cd "$root" && cargo build --release --bin pathcuts)
fi

shared=${PATHCUTS_SHARED_SCENES:-}
if [[ -z $shared ]]; then
    for d in "$root/../shared/scenes" "$root/../../shared/scenes"; do
        if [[ -d $d ]]; then shared=$(cd "$d" && pwd); break; fi
    done
fi

for t in scene_toml mitsuba_xml obj ply solve_json; do
    mkdir -p "$corpus/$t"
done

# A file name for a seed: its path below its root, '/' -> '_'.
seed_name() { echo "${1//\//_}"; }

# OBJ text cut to its first MAX_VERTICES v / vn / vt and the faces using only those.
cut_obj() {
    awk -v max="$MAX_VERTICES" '
        /^v /  { if (nv < max) { nv++; print }; next }
        /^vn / { if (nn < max) { nn++; print }; next }
        /^vt / { if (nt < max) { nt++; print }; next }
        /^f /  {
            ok = 1
            for (i = 2; i <= NF; i++) {
                n = split($i, a, "/")
                if (a[1] + 0 > nv || (n >= 2 && a[2] != "" && a[2] + 0 > nt) ||
                    (n >= 3 && a[3] != "" && a[3] + 0 > nn)) ok = 0
            }
            if (ok) print
            next
        }
        { print }' "$1"
}

# --- scene_toml: shipped scenes, mesh files -> fixture meshes.
k=0
for f in "$root"/scenes/*.toml; do
    meshes=(quad.obj tet.ply tri.obj tet_bin.ply)
    m=${meshes[$((k % 4))]}
    k=$((k + 1))
    sed -E "s#^file = \"[^\"]*\"#file = \"$m\"#" "$f" > "$corpus/scene_toml/$(basename "$f")"
done
cat > "$corpus/scene_toml/all-keys.toml" <<'TOML'
version = 1
[camera]
origin = [0.0, 2.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 40.0
fov_axis = "diagonal"
resolution = [64, 48]
[render]
chains = ["TT", "R", "T^3"]
spp = 2
max_depth = 4
[materials.floor]
type = "diffuse"
albedo = 0.8
[materials.glass]
type = "dielectric"
int_ior = 1.5
ext_ior = 1.0
[materials.gold]
type = "conductor"
metal = "Au"
[materials.custom]
type = "conductor"
eta = [0.2, 0.4, 1.4]
k = [3.6, 2.4, 1.8]
[materials.mirror]
type = "mirror"
[[light]]
position = [0.0, 5.0, 0.0]
intensity = [100.0, 90.0, 80.0]
[[mesh]]
file = "quad.obj"
material = "floor"
[[mesh]]
file = "tet.ply"
material = "glass"
name = "tet"
flip_normals = true
transform = [
  { scale = 2.0 },
  { scale = [1.0, 2.0, 3.0] },
  { rotate = { axis = [0.0, 1.0, 0.0], angle = 30.0 } },
  { translate = [0.0, 1.0, 0.0] },
  { matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]] },
]
[[mesh]]
file = "tet_bin.ply"
material = "gold"
face_normals = true
[[mesh]]
file = "tri.obj"
material = "mirror"
TOML

# --- obj: the shipped and shared scenes' meshes, cut.
for f in "$root"/scenes/*/*.obj; do
    cut_obj "$f" > "$corpus/obj/$(seed_name "${f#"$root"/scenes/}")"
done
if [[ -n $shared ]]; then
    while IFS= read -r -d '' f; do
        cut_obj "$f" > "$corpus/obj/shared_$(seed_name "${f#"$shared"/}" | tr -c 'A-Za-z0-9._\n-' '_')"
    done < <(find "$shared" -name '*.obj' -print0)
fi

# --- ply (and Mitsuba 3 XML): `pathcuts export` of the shipped scenes,
# binary and ASCII PLY; PLY files above MAX_PLY_BYTES are skipped.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in "$root"/scenes/*.toml; do
    name=$(basename "$f" .toml)
    for fmt in bin ascii; do
        out=$tmp/$name-$fmt
        mkdir -p "$out"
        flags=()
        [[ $fmt == ascii ]] && flags=(--ascii-ply)
        if ! "$pathcuts" export "$f" --mitsuba "$out/scene.xml" "${flags[@]}" > /dev/null 2>&1; then
            echo "seed-corpora: export of $f failed, skipped" >&2
            continue
        fi
        while IFS= read -r -d '' p; do
            if (( $(stat -c %s "$p") <= MAX_PLY_BYTES )); then
                cp "$p" "$corpus/ply/$name-$fmt-$(basename "$p")"
            fi
        done < <(find "$out" -name '*.ply' -print0)
        if [[ $fmt == bin ]]; then m=tet_bin.ply; else m=tet.ply; fi
        sed -E "s#value=\"[^\"]*\\.ply\"#value=\"$m\"#g" "$out/scene.xml" \
            > "$corpus/mitsuba_xml/export-$name-$fmt.xml"
    done
done

# --- mitsuba_xml: the shared Mitsuba 0.6 scenes, meshes and includes -> fixture.
if [[ -n $shared ]]; then
    while IFS= read -r -d '' f; do
        sed -E -e 's#value="[^"]*\.(obj|ply|serialized)"#value="quad.obj"#g' \
            -e 's#filename="[^"]*\.xml"#filename="inc.xml"#g' "$f" \
            > "$corpus/mitsuba_xml/shared_$(seed_name "${f#"$shared"/}" | tr -c 'A-Za-z0-9._\n-' '_')"
    done < <(find "$shared" -name '*.xml' -print0)
else
    echo "seed-corpora: no shared scenes found (set PATHCUTS_SHARED_SCENES), skipped" >&2
fi

# --- solve_json: hand-written problems in the format of src/solve/json.rs.
s=$corpus/solve_json
cat > "$s/refract.json" <<'JSON'
{"start": [0, 1, 0], "end": [0.5, -1, 0.2], "vertices": [{"kind": "T", "eta": 1.5,
 "positions": [[-2,0,-2],[-2,0,2],[2,0,0]], "normals": [[0,1,0],[0,1,0],[0,1,0]]}]}
JSON
cat > "$s/refract-pathcuts-banded.json" <<'JSON'
{"start": [0, 0, 1], "end": [1, 0, -1],
 "vertices": [{"kind": "T", "eta": 1.5,
   "positions": [[-10,-10,0],[10,-10,0],[0,10,0]], "normals": [[0,0,1],[0,0,1],[0,0,1]]}],
 "cost": "path-cuts", "solver": "banded", "seed_grid": 2}
JSON
cat > "$s/reflect-svd-init.json" <<'JSON'
{"start": [0, 1, 1], "end": [0, 1, -1],
 "vertices": [{"kind": "R", "positions": [[-1,0,-1],[1,0,-1],[0,0,1]],
   "normals": [[0.1,1,0],[-0.1,1,0],[0,1,0.1]]}],
 "solver": "svd", "init": [[0.3, 0.3]]}
JSON
cat > "$s/slab-tt-normal-equations.json" <<'JSON'
{"start": [0, 2, 0], "end": [0.3, -2, 0.1],
 "vertices": [
  {"kind": "T", "eta": 1.5, "positions": [[-2,0.5,-2],[-2,0.5,2],[2,0.5,0]],
   "normals": [[0,1,0],[0,1,0],[0,1,0]]},
  {"kind": "T", "eta": 0.6666666666666666, "positions": [[-2,-0.5,-2],[-2,-0.5,2],[2,-0.5,0]],
   "normals": [[0,1,0],[0,1,0],[0,1,0]]}],
 "cost": "normalization-free", "solver": "normal-equations", "seed_grid": 3}
JSON
cat > "$s/curved-rt-qr.json" <<'JSON'
{"start": [0.2, 3, 0], "end": [-0.4, -1, 0.3],
 "vertices": [
  {"kind": "R", "positions": [[-1,1,-1],[1,1.2,-1],[0,1.1,1]],
   "normals": [[0.2,1,0],[-0.2,1,0.1],[0,1,-0.2]]},
  {"kind": "T", "eta": 1.33, "positions": [[-3,0,-3],[3,0,-3],[0,0,3]],
   "normals": [[0.05,1,0],[-0.05,1,0],[0,1,0.05]]}],
 "solver": "qr", "init": [[0.2, 0.3], [0.4, 0.4]], "seed_grid": 1}
JSON

for t in scene_toml mitsuba_xml obj ply solve_json; do
    echo "seed-corpora: $t: $(find "$corpus/$t" -type f | wc -l) inputs"
done
