#!/bin/bash
# A growth animation as a Slurm job array: each array task draws the frames of the
# derivation steps it is given (its SLURM_ARRAY_TASK_ID, or a block of steps of
# STEPS_PER_TASK from it), independently of the others; `sprig animate` frames are
# deterministic, so the frames are those one machine draws.
#
#   sbatch --array=1-120 scripts/slurm/animate.sbatch MODEL 'frames/frame%04d.png' [OPTIONS]
#   STEPS_PER_TASK=10 sbatch --array=0-11 scripts/slurm/animate.sbatch MODEL 'frames/f%04d.png'
#
# OPTIONS go to `sprig animate` (e.g. --engine render --spp 256 --size 1920x1080).
# SPRIG names the sprig binary (default: `sprig` on PATH).
#SBATCH --job-name=sprig-animate
#SBATCH --cpus-per-task=1
#SBATCH --output=sprig-animate-%A_%a.out
set -euo pipefail
model=${1:?usage: sbatch --array=A-B animate.sbatch MODEL OUT_PATTERN [OPTIONS]}
pattern=${2:?usage: sbatch --array=A-B animate.sbatch MODEL OUT_PATTERN [OPTIONS]}
shift 2
task=${SLURM_ARRAY_TASK_ID:?not a job array task (submit with sbatch --array=A-B)}
per=${STEPS_PER_TASK:-1}
first=$((task * per))
if [ "$per" = 1 ]; then first=$task; fi
last=$((first + per - 1))
# As many worker threads as Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "${SPRIG:-sprig}" animate "$model" -o "$pattern" --frames "$first..$last" "$@" 2>&1
