#!/bin/bash
# A campaign on a Slurm cluster with the MPI driver (docs/SCALING.md):
#
#   sbatch scripts/slurm/campaign.sbatch SPEC DB [extra `shc campaign run` options]
#   sbatch --nodes=8 --ntasks-per-node=32 --time=04:00:00 scripts/slurm/campaign.sbatch \
#       campaigns/paper-7-1.toml /scratch/$USER/paper-7-1.sqlite
#
# One MPI rank per core, one flight at a time per rank; rank 0 hands out (flight, arm) tasks and is
# the only process that writes DB (put it on a node-local or parallel filesystem that supports
# POSIX locks; rank 0's node writes it). The job is restartable: if it is preempted, times out or
# a node fails, submit the same command again — --resume skips every committed row, on any number
# of ranks. Exit codes are those of `shc campaign run` (0 done, 1 error rows, 2 bad input,
# 130 interrupted) as reported by srun for rank 0.
#
#SBATCH --job-name=shc-campaign
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=shc-campaign-%j.out
#SBATCH --requeue
#SBATCH --signal=B:TERM@120

set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch $0 SPEC DB [shc campaign run options...]" >&2
  exit 2
fi
SPEC=$1
DB=$2
shift 2
SHC=${SHC:-$(command -v shc || echo build/engine/cli/shc)}

# One thread per rank: the ranks are the parallelism (TBB and BLAS must not oversubscribe).
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

# --resume always: the first run creates DB, a resubmitted or requeued job continues it.
# Slurm's PMIx starts the ranks (Debian's OpenMPI is built with PMIx; use --mpi=pmi2 if the site
# has no PMIx plugin). Outside Slurm the same command is
#   mpirun -np N "$SHC" campaign run "$SPEC" --db "$DB" --mpi --resume
exec srun --mpi=pmix --kill-on-bad-exit=1 "$SHC" campaign run "$SPEC" --db "$DB" --mpi --resume --progress "$@"
