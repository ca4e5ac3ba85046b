#!/usr/bin/env bash
# A recovery study as a Slurm job array: task K of N runs shard K/N of the study's matrix into
# $OUT/shard-K; `dynasim sweep merge $OUT/shard-* --out $OUT/merged` then writes exactly what
# one unsharded `dynasim sweep` writes (runs.csv, cells.csv, the plots).
#
#   STUDY=assets/studies/recovery-matrix.toml OUT=$PWD/matrix \
#     sbatch --array=1-8 assets/studies/slurm-sweep.sh
#   sbatch --dependency=afterok:JOBID --wrap "dynasim sweep merge $PWD/matrix/shard-* --out $PWD/matrix/merged"
#
# Give the array as 1-N (the shard count is the array's task count). DYNASIM names the binary
# (default: `dynasim` on the PATH); each task uses the CPUs Slurm gives it.
#SBATCH --job-name=dynasim-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=1
#SBATCH --output=dynasim-sweep-%A_%a.out
set -euo pipefail
: "${STUDY:?set STUDY to the study file}"
: "${OUT:?set OUT to the results directory}"
: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array=1-N}"
DYNASIM="${DYNASIM:-dynasim}"
K="$SLURM_ARRAY_TASK_ID"
N="${SLURM_ARRAY_TASK_COUNT:?}"
exec "$DYNASIM" sweep "$STUDY" --shard "$K/$N" --out "$OUT/shard-$K" --threads "${SLURM_CPUS_PER_TASK:-1}"
