#!/bin/bash
# A campaign on a Slurm cluster with the MPI driver (docs/SCALING.md):
#
#   sbatch scripts/slurm/campaign.sbatch SPEC DB [extra `shc campaign run` options]
#   sbatch --nodes=8 --ntasks-per-node=32 --time=04:00:00 scripts/slurm/campaign.sbatch \
#       campaigns/paper-7-1.toml /scratch/$USER/paper-7-1.sqlite
#
# One MPI rank per core, one flight at a time per rank; rank 0 hands out (flight, arm) tasks and is
# the only process that writes DB (put it on a node-local or parallel filesystem that supports
# POSIX locks; rank 0's node writes it). The job is restartable: if it is preempted, requeued,
# times out or a node fails, submit the same command again (a requeued job does it by itself) —
# --resume skips every committed row, on any number of ranks. Exit codes are those of
# `shc campaign run` (0 done, 1 error rows, 2 bad input, 130 interrupted by SIGTERM/SIGINT) as
# reported by srun for rank 0. tests/slurm/ runs this script on a private Slurm cluster.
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

# Signals. `--signal=B:TERM@120` (time limit in 2 min), `scancel --signal=TERM --batch` and a
# preemption's grace time signal this shell. srun must not receive them: srun answers SIGTERM by
# SIGKILLing every rank ("forcing job termination"), which loses the open batch of rows. So srun
# runs in the background and the shell forwards the signal to the job's steps (`scancel
# --signal=SIG JOBID` signals every rank, not this shell); rank 0 stops handing out flights,
# commits what was flown, stops the workers (which ignore the signal) and exits 130. When the job
# is already being requeued or cancelled, Slurm signals every rank itself and refuses the scancel
# ("try again later"); scancel would retry for half a minute (and, left in the background, signal
# the requeued run), hence the timeout.
# --resume always: the first run creates DB, a resubmitted or requeued job continues it.
# Slurm's PMIx starts the ranks (Debian's OpenMPI is built with PMIx; use --mpi=pmi2 if the site
# has no PMIx plugin). Outside Slurm the same command is
#   mpirun -np N "$SHC" campaign run "$SPEC" --db "$DB" --mpi --resume
srun --mpi=pmix --kill-on-bad-exit=1 "$SHC" campaign run "$SPEC" --db "$DB" --mpi --resume --progress "$@" &
step=$!
forwarded=0
trap 'forwarded=1; timeout 10 scancel --signal=TERM "$SLURM_JOB_ID" || true' TERM
trap 'forwarded=1; timeout 10 scancel --signal=INT "$SLURM_JOB_ID" || true' INT
status=0
wait "$step" || status=$?
# A trapped signal cuts `wait` short (status > 128) while srun still runs: wait again for its code.
while [[ $status -gt 128 && $forwarded -eq 1 ]]; do
  forwarded=0
  status=0
  wait "$step" || status=$?
done
exit "$status"
