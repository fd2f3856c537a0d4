#!/bin/bash
# A vts sweep as a Slurm job array: each array task runs one shard of the sweep's runs and
# writes its part into $OUT/shard-IIII-of-NNNN. vts reads SLURM_ARRAY_TASK_ID,
# SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_STEP and SLURM_ARRAY_TASK_COUNT itself, so the
# array may start at any index and take any step.
#
#   sbatch --export=ALL,SWEEP=sweeps/default.toml,OUT=$PWD/vts-sweep-parts examples/slurm/sweep.sbatch
#
# When every task has finished, join the parts (byte for byte what one machine would write):
#
#   sbatch --dependency=afterok:JOBID --wrap "vts sweep merge $PWD/vts-sweep-parts --out $PWD/vts-sweep"
#
# $OUT must be on a file system every node sees. A task that fails can be run again alone
# (sbatch --array=3 ...): its part is replaced, the others are kept.
#SBATCH --job-name=vts-sweep
#SBATCH --array=0-9
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=vts-sweep-%A_%a.log
set -euo pipefail
SWEEP=${SWEEP:-sweeps/default.toml}
OUT=${OUT:-vts-sweep-parts}
VTS=${VTS:-vts}
exec "$VTS" sweep "$SWEEP" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-0}" --quiet
