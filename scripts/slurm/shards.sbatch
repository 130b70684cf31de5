#!/bin/bash
# A campaign split into K independent shards, one per task of a Slurm job array (docs/SCALING.md,
# "Beyond one job"), then merged once:
#
#   sbatch --array=1-K scripts/slurm/shards.sbatch SPEC OUTDIR [extra `shc campaign run` options]
#   shc campaign merge OUTDIR/shard-*-of-K.sqlite -o merged.sqlite
#   sbatch --array=1-64 --ntasks=32 --time=04:00:00 scripts/slurm/shards.sbatch \
#       campaigns/paper-7-1.toml /scratch/$USER/paper-7-1
#
# Array task k of K runs `shc campaign run SPEC --db OUTDIR/shard-k-of-K.sqlite --shard k/K --mpi
# --resume` over its own ranks (--ntasks, default 1): no file is shared between array tasks. A
# failed, preempted or timed-out task continues its shard when it is requeued (by Slurm, or by
# `scontrol requeue JOBID_k`, which keeps the array), or when the whole array is submitted again
# (finished shards then fly nothing). Merge when every task has exited 0; the merged content hash
# is that of a single-process run of SPEC.
# Exit codes are those of `shc campaign run` (0, 1 error rows, 2 bad input, 130 interrupted).
#
#SBATCH --job-name=shc-shards
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=shc-shards-%A_%a.out
#SBATCH --requeue
#SBATCH --signal=B:TERM@120

set -euo pipefail
if [[ $# -lt 2 || -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
  echo "usage: sbatch --array=1-K $0 SPEC OUTDIR [shc campaign run options...]" >&2
  exit 2
fi
SPEC=$1
OUTDIR=$2
shift 2
SHC=${SHC:-$(command -v shc || echo build/engine/cli/shc)}

# Shard k of K from the array: --array=1-K (or 0-(K-1)); a range with gaps or steps is refused.
K=$SLURM_ARRAY_TASK_COUNT
k=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))
if [[ $((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1)) -ne $K ]]; then
  echo "shards.sbatch: --array must be a contiguous range such as 1-$K (got min $SLURM_ARRAY_TASK_MIN," \
    "max $SLURM_ARRAY_TASK_MAX, $K tasks)" >&2
  exit 2
fi
mkdir -p "$OUTDIR"
DB=$OUTDIR/shard-$k-of-$K.sqlite
echo "shards.sbatch: array task $SLURM_ARRAY_TASK_ID is shard $k/$K -> $DB" >&2

export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

# Signals as in campaign.sbatch: srun would SIGKILL the ranks on SIGTERM, so the shell forwards it
# to the job's steps and waits for rank 0 to commit and exit 130.
srun --mpi=pmix --kill-on-bad-exit=1 "$SHC" campaign run "$SPEC" --db "$DB" --shard "$k/$K" --mpi --resume \
  --progress "$@" &
step=$!
forwarded=0
trap 'forwarded=1; timeout 10 scancel --signal=TERM "$SLURM_JOB_ID" || true' TERM
trap 'forwarded=1; timeout 10 scancel --signal=INT "$SLURM_JOB_ID" || true' INT
status=0
wait "$step" || status=$?
while [[ $status -gt 128 && $forwarded -eq 1 ]]; do
  forwarded=0
  status=0
  wait "$step" || status=$?
done
exit "$status"
