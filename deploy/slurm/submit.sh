#!/bin/bash
# Renders one frame on a Slurm cluster: an array of PARTS tasks, each one
# part, and a merge that starts when all of them have succeeded.
#   SCENE=scene.xml OUT=/shared/frame1 PARTS=64 deploy/slurm/submit.sh
set -euo pipefail
cd "$(dirname "$0")"
: "${SCENE:?set SCENE to the scene file}"
: "${OUT:?set OUT to a directory every node sees}"
PARTS="${PARTS:-64}"
export SCENE OUT PARTS
mkdir -p "$OUT"
parts=$(sbatch --parsable --export=ALL --array="0-$((PARTS - 1))" render.sbatch)
sbatch --parsable --export=ALL --dependency="afterok:${parts%%;*}" merge.sbatch
