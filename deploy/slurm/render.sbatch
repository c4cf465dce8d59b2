#!/bin/bash
# One part of a pathcuts frame, as one task of a Slurm job array: task k
# renders part k of PARTS. Submitted by submit.sh; a failed task is rerun
# alone with `sbatch --array=k render.sbatch` (PARTS stays the frame's).
#SBATCH --job-name=pathcuts-part
#SBATCH --cpus-per-task=16
#SBATCH --output=pathcuts-part-%A_%a.log
set -euo pipefail
: "${SCENE:?set SCENE to the scene file}"
: "${OUT:?set OUT to the shared directory of the parts}"
: "${PARTS:?set PARTS to the number of parts of the frame}"
exec "${PATHCUTS:-pathcuts}" render "$SCENE" \
    --part "$SLURM_ARRAY_TASK_ID/$PARTS" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --exr "$OUT/part_$SLURM_ARRAY_TASK_ID.exr"
