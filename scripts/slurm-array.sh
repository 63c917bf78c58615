#!/bin/bash
# Run a wetjam sweep as a Slurm job array: one task per share of the (Gamma_s, seed) units,
# all writing into one output folder; then join the shares with `wetjam merge`.
#   sbatch --array=1-4 scripts/slurm-array.sh scenes/paper.toml /scratch/$USER/wetjam-paper
#   # after all tasks finished:
#   wetjam merge /scratch/$USER/wetjam-paper
# A task that is killed (time limit, node failure) is simply resubmitted: --resume skips
# every finished state and continues an interrupted compression from its last saved state.
# With WETJAM_ENGINE=lammps each unit is compressed by LAMMPS on the task's $SLURM_NTASKS
# ranks (srun -n; WETLMP names the wet/capillary build) and measured by wetjam on the
# task's CPUs; validation/SCALING.md gives ranks and times per N, e.g. for N = 1e6:
#   WETJAM_ENGINE=lammps sbatch --array=1-30 --ntasks=20 --cpus-per-task=1 \
#       scripts/slurm-array.sh scenes/my-1e6.toml /scratch/$USER/wetjam-1e6
# A compression step longer than the time limit never reaches a saved state; with
# WETJAM_CHECKPOINT_EVERY=K (LAMMPS engine, FIRE relaxation) each step is a chain of
# checkpointed chunks of at most K FIRE iterations, and a resubmitted task continues from
# the last chunk (`wetjam run --checkpoint-every K`; FIRE restarts from rest at each chunk,
# so keep K the same for the whole study and large against a step's iterations).
#SBATCH --job-name=wetjam
#SBATCH --cpus-per-task=8
#SBATCH --time=7-00:00:00
set -euo pipefail
SCENE=${1:?scene file}
OUT=${2:?output folder}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
I=${SLURM_ARRAY_TASK_ID:?run as a job array}
ENGINE=${WETJAM_ENGINE:-wetjam}
case "$ENGINE" in
  wetjam) EXTRA=() ;;
  lammps) export MPIRUN=${MPIRUN:-srun}
          EXTRA=(--engine lammps --np "${SLURM_NTASKS:-1}")
          if [ -n "${WETJAM_CHECKPOINT_EVERY:-}" ]; then
            EXTRA+=(--checkpoint-every "$WETJAM_CHECKPOINT_EVERY")
          fi ;;
  *) echo "slurm-array.sh: WETJAM_ENGINE=$ENGINE: allowed values are wetjam and lammps" >&2
     exit 2 ;;
esac
if [ -n "${WETJAM_CHECKPOINT_EVERY:-}" ] && [ "$ENGINE" != lammps ]; then
  echo "slurm-array.sh: WETJAM_CHECKPOINT_EVERY is for WETJAM_ENGINE=lammps only" >&2
  exit 2
fi
wetjam --threads "${SLURM_CPUS_PER_TASK:-1}" run "$SCENE" --out "$OUT" --shard "$I/$N" \
  --resume --quiet ${EXTRA[@]+"${EXTRA[@]}"}
