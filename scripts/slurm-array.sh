#!/bin/bash
# Run a wetjam sweep as a Slurm job array: one task per share of the (Gamma_s, seed) units,
# all writing into one output folder; then join the shares with `wetjam merge`.
#   sbatch --array=1-4 scripts/slurm-array.sh scenes/paper.toml /scratch/$USER/wetjam-paper
#   # after all tasks finished:
#   wetjam merge /scratch/$USER/wetjam-paper
# A task that is killed (time limit, node failure) is simply resubmitted: --resume skips
# every finished state and continues an interrupted compression from its last saved state.
#SBATCH --job-name=wetjam
#SBATCH --cpus-per-task=8
#SBATCH --time=7-00:00:00
set -euo pipefail
SCENE=${1:?scene file}
OUT=${2:?output folder}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
I=${SLURM_ARRAY_TASK_ID:?run as a job array}
wetjam --threads "${SLURM_CPUS_PER_TASK:-1}" run "$SCENE" --out "$OUT" --shard "$I/$N" --resume --quiet
