#!/bin/bash
# The merge of a pathcuts frame's parts, run by submit.sh after every task
# of the array succeeded (afterok).
#SBATCH --job-name=pathcuts-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=pathcuts-merge-%j.log
set -euo pipefail
: "${OUT:?set OUT to the shared directory of the parts}"
exec "${PATHCUTS:-pathcuts}" merge "$OUT"/part_*.exr --exr "$OUT/${FRAME:-frame.exr}"
