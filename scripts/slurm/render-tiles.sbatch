#!/bin/bash
# One image rendered by a Slurm job array, a horizontal band per task, then merged:
#
#   jid=$(sbatch --parsable --array=1-8 scripts/slurm/render-tiles.sbatch MODEL parts/ [OPTIONS])
#   sbatch --dependency=afterok:$jid --wrap "sprig merge parts/tile-*.exr -o plant.png --exr plant.exr"
#
# Each task writes parts/tile-K.exr (`sprig render --tile K/N`, N the array's size);
# `sprig merge` joins them into exactly the image one machine renders. OPTIONS go to
# `sprig render` (--size, --spp, --sun, …); every task must get the same ones.
#SBATCH --job-name=sprig-tiles
#SBATCH --output=sprig-tiles-%A_%a.out
set -euo pipefail
model=${1:?usage: sbatch --array=1-N render-tiles.sbatch MODEL PARTS_DIR [OPTIONS]}
dir=${2:?usage: sbatch --array=1-N render-tiles.sbatch MODEL PARTS_DIR [OPTIONS]}
shift 2
k=${SLURM_ARRAY_TASK_ID:?not a job array task (submit with sbatch --array=1-N)}
n=${SLURM_ARRAY_TASK_COUNT:?not a job array task}
mkdir -p "$dir"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "${SPRIG:-sprig}" render "$model" -o "$dir/tile-$k.exr" --tile "$k/$n" "$@" 2>&1
