#!/usr/bin/env bash
# tests/slurm/slurm_test.sh CASE SHC SOURCE_DIR — the shipped scripts/slurm/*.sbatch on a real,
# private one-node Slurm cluster (tests/slurm/cluster.sh), one CASE per ctest test:
#
#   sbatch    campaign.sbatch on a small campaign: content hash = single-process `shc campaign run`
#   requeue   `scontrol requeue` once rows are committed: the job runs again by itself, resumes, and
#             ends with the single-process hash, every (flight, arm) row exactly once
#   preempt   `scancel --signal=TERM --batch` (what --signal=B:TERM@120 delivers): exit 130, the
#             flown rows committed; the resubmitted job completes with the single-process hash
#   badinput  a missing spec: the job exits 2 and writes no database
#   array     `sbatch --array=1-4 shards.sbatch SPEC OUTDIR`, then `shc campaign merge`: merged hash
#             = single-process hash
#
# Every wait polls an observable state (row count, job state) with a bound and fails when the state
# never comes. The cluster is stopped by pid on every exit (trap). Exit 0 when every check passed.
set -uo pipefail

CASE=$1
SHC=$(realpath "$2")
SRC=$(realpath "$3")
export SHC  # the sbatch scripts run this binary (SHC=...)
CAMPAIGN_SBATCH=$SRC/scripts/slurm/campaign.sbatch
SHARDS_SBATCH=$SRC/scripts/slurm/shards.sbatch
JOB_TIMEOUT_S=${JOB_TIMEOUT_S:-240}

WORK=$(mktemp -d "${TMPDIR:-/tmp}/shc_slurm_${CASE}.XXXXXX")
# shellcheck source=tests/slurm/cluster.sh
source "$SRC/tests/slurm/cluster.sh"

FAILURES=0
fail() {
  echo "[${SECONDS}s] FAIL: $*" >&2
  FAILURES=$((FAILURES + 1))
}
pass() { echo "[${SECONDS}s] ok: $*" >&2; }
# check_eq WHAT EXPECTED ACTUAL
check_eq() {
  if [ "$2" = "$3" ]; then pass "$1 ($3)"; else fail "$1: expected '$2', got '$3'"; fi
}
# check WHAT COMMAND...: the command must succeed.
check() {
  local what=$1
  shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}

finish() {
  local code=$?
  cluster_stop
  if [ "$FAILURES" -eq 0 ] && [ "$code" -eq 0 ] && [ -z "${KEEP:-}" ]; then
    rm -rf "$WORK"
    echo "slurm_test $CASE: passed" >&2
    exit 0
  fi
  for f in "$WORK"/*.out; do
    [ -f "$f" ] || continue
    echo "---- $f" >&2
    tail -n 20 "$f" >&2
  done
  echo "slurm_test $CASE: $FAILURES check(s) failed (exit $code); files kept in $WORK" >&2
  exit 1
}
trap finish EXIT
trap 'exit 1' INT TERM

# 5 s flights with the LQR controller (no LMI solve, ~10 ms each), two arms, traces of failures.
write_spec() {
  local path=$1 flights=$2
  cat >"$path" <<EOF
[campaign]
name = "slurm"
seed = 1818
flights = $flights
design = "lhs"
arms = ["shc", "no_ftc"]
duration_s = 5.0
model = "$SRC/campaigns/models/xcell60.toml"
[controller]
mode = "lqr"
[fault]
fault_free_share = 0.2
actuator = { dist = "choice", values = ["left", "right", "back", "tail"] }
time_s = { dist = "uniform", min = 0.5, max = 4.0 }
lambda = { dist = "uniform", min = 0.0, max = 1.0 }
bias = { dist = "uniform", min = -0.1, max = 0.1 }
[traces]
policy = "failures"
EOF
}

hash_of() { "$SHC" campaign hash "$1"; }

# The reference: one process, no Slurm.
single_process_hash() {
  local spec=$1 db=$WORK/single.sqlite
  if ! "$SHC" campaign run "$spec" --db "$db" >"$WORK/single.log" 2>&1; then
    fail "single-process run of $spec: $(tail -n 3 "$WORK/single.log")"
    exit 1
  fi
  hash_of "$db"
}

rows() {
  [ -f "$1" ] || { echo 0; return; }
  sqlite3 -readonly "$1" "SELECT COUNT(*) FROM flight" 2>/dev/null || echo 0
}

# submit SCRIPT ARGS...: sbatch from WORK, output in WORK/JOBNAME-JOBID.out; prints the job id.
submit() {
  sbatch --parsable --chdir="$WORK" --output="$WORK/%x-%j.out" "$@"
}

# job_field JOBID FIELD: FIELD's value in `scontrol show job` (one line per array task).
job_field() {
  scontrol show job -o "$1" 2>/dev/null | grep -o " $2=[^ ]*" | cut -d= -f2-
}

job_done() {
  local state
  state=$(job_field "$1" JobState)
  [ -n "$state" ] || return 1
  ! grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$' \
    <<<"$state"
}

job_state_is() { [ "$(job_field "$1" JobState)" = "$2" ]; }

# wait_until WHAT COMMAND...: poll every 0.2 s, at most JOB_TIMEOUT_S; fail the test if never.
wait_until() {
  local what=$1
  shift
  local deadline=$((SECONDS + JOB_TIMEOUT_S))
  until "$@"; do
    if [ $SECONDS -ge "$deadline" ]; then
      fail "no $what after $JOB_TIMEOUT_S s"
      exit 1
    fi
    sleep 0.2
  done
}

# wait_rows DB N JOBID: until DB holds at least N rows while JOBID still runs.
wait_rows() {
  local db=$1 n=$2 job=$3 deadline=$((SECONDS + JOB_TIMEOUT_S))
  until [ "$(rows "$db")" -ge "$n" ]; do
    if job_done "$job"; then
      fail "job $job ended before $db held $n rows (it holds $(rows "$db"))"
      exit 1
    fi
    if [ $SECONDS -ge "$deadline" ]; then
      fail "$db holds $(rows "$db") rows, not $n, after $JOB_TIMEOUT_S s"
      exit 1
    fi
    sleep 0.2
  done
}

# The "X of Y tasks flown in ... (Z already committed)" summary of `shc campaign run`.
summary_lines() { grep -h 'tasks flown in' "$@"; }
flown_of() { sed -n 's/.*: \([0-9]*\) of [0-9]* tasks flown.*/\1/p' <<<"$1"; }
committed_of() { sed -n 's/.*(\([0-9]*\) already committed).*/\1/p' <<<"$1"; }

distinct_rows() { sqlite3 -readonly "$1" "SELECT COUNT(*) FROM (SELECT DISTINCT flight_index, arm FROM flight)"; }

# ---- cases ------------------------------------------------------------------------------------

case_sbatch() {
  local spec=$WORK/spec.toml db=$WORK/sbatch.sqlite job
  write_spec "$spec" 40
  local want
  want=$(single_process_hash "$spec") || exit 1
  job=$(submit "$CAMPAIGN_SBATCH" "$spec" "$db") || { fail "sbatch refused the job"; exit 1; }
  wait_until "end of job $job" job_done "$job"
  check_eq "job state" COMPLETED "$(job_field "$job" JobState)"
  check_eq "job exit code" 0:0 "$(job_field "$job" ExitCode)"
  check_eq "rows" 80 "$(rows "$db")"
  check_eq "content hash vs single process" "$want" "$(hash_of "$db")"
  # Two tasks, one MPI world: a single rank 0 prints the run's summary (ranks that PMIx failed to
  # wire would each run the campaign alone and print one).
  check_eq "tasks of the job" 2 "$(job_field "$job" NumTasks)"
  check_eq "summary lines (one rank 0)" 1 "$(summary_lines "$WORK/shc-campaign-$job.out" | wc -l)"
}

# A 400-flight (800-task) campaign.sbatch job committing every 16 rows, returned once it has
# committed 64 (so that it is mid-run); sets SPEC, WANT (the single-process hash) and JOB.
start_midrun_job() {
  local db=$1
  SPEC=$WORK/spec.toml
  write_spec "$SPEC" 400
  WANT=$(single_process_hash "$SPEC") || exit 1
  JOB=$(submit "$CAMPAIGN_SBATCH" "$SPEC" "$db" --batch-rows 16) || { fail "sbatch refused the job"; exit 1; }
  wait_rows "$db" 64 "$JOB"
}

# Every (flight, arm) row of the 800 exactly once, and the single-process hash.
check_complete() {
  local db=$1
  check_eq "rows" 800 "$(rows "$db")"
  check_eq "distinct (flight, arm) rows" 800 "$(distinct_rows "$db")"
  check_eq "content hash vs single process" "$WANT" "$(hash_of "$db")"
}

case_requeue() {
  local db=$WORK/requeue.sqlite total=800
  start_midrun_job "$db"
  local job=$JOB
  scontrol requeue "$job" || { fail "scontrol requeue $job"; exit 1; }
  echo "[${SECONDS}s] requeued $job" >&2
  local at_requeue
  at_requeue=$(rows "$db")
  # A requeued job is held until its BeginTime (now + the requeue delay); release it as soon as it
  # is pending again instead of waiting out the delay.
  wait_until "job $job pending after the requeue" job_state_is "$job" PENDING
  echo "[${SECONDS}s] $job pending: $(scontrol show job -o "$job" | grep -o 'Reason=[^ ]*\|StartTime=[^ ]*' | xargs)" >&2
  scontrol update JobId="$job" StartTime=now || fail "scontrol update StartTime=now"
  wait_until "end of the requeued job $job" job_done "$job"
  check_eq "restarts" 1 "$(job_field "$job" Restarts)"
  check_eq "job state" COMPLETED "$(job_field "$job" JobState)"
  check_eq "job exit code" 0:0 "$(job_field "$job" ExitCode)"
  local summaries last committed
  summaries=$(summary_lines "$WORK"/shc-campaign-"$job".out)
  last=$(tail -n 1 <<<"$summaries")
  committed=$(committed_of "$last")
  check "the requeue came mid-run ($at_requeue of $total rows at requeue)" test "$at_requeue" -lt "$total"
  check "the second run resumed ($committed already committed, 0 < n < $total)" \
    test "${committed:-0}" -gt 0 -a "${committed:-0}" -lt "$total"
  check_complete "$db"
}

case_preempt() {
  local db=$WORK/preempt.sqlite total=800
  start_midrun_job "$db"
  local job=$JOB
  scancel --signal=TERM --batch "$job" || { fail "scancel --signal=TERM --batch $job"; exit 1; }
  wait_until "end of job $job" job_done "$job"
  check_eq "exit code of the signalled job" 130:0 "$(job_field "$job" ExitCode)"
  local out=$WORK/shc-campaign-$job.out summary flown
  check "the job says it was interrupted" grep -q '^interrupted: every finished flight is committed' "$out"
  summary=$(summary_lines "$out")
  flown=$(flown_of "$summary")
  local kept
  kept=$(rows "$db")
  check "some but not all rows committed ($kept of $total)" test "$kept" -gt 0 -a "$kept" -lt "$total"
  check_eq "committed rows = flights the job reported flown" "${flown:-none}" "$kept"
  local again
  again=$(submit "$CAMPAIGN_SBATCH" "$SPEC" "$db") || { fail "sbatch refused the resubmission"; exit 1; }
  wait_until "end of job $again" job_done "$again"
  check_eq "exit code of the resubmitted job" 0:0 "$(job_field "$again" ExitCode)"
  check_eq "resubmission resumed from the committed rows" "$kept" \
    "$(committed_of "$(summary_lines "$WORK/shc-campaign-$again.out")")"
  check_complete "$db"
}

case_badinput() {
  local db=$WORK/bad.sqlite job
  job=$(submit "$CAMPAIGN_SBATCH" "$WORK/missing.toml" "$db") || { fail "sbatch refused the job"; exit 1; }
  wait_until "end of job $job" job_done "$job"
  check_eq "job exit code" 2:0 "$(job_field "$job" ExitCode)"
  check "no database written" test ! -e "$db" -a ! -e "$db-wal" -a ! -e "$db-journal"
  check "the error names the missing spec" grep -q "missing.toml" "$WORK/shc-campaign-$job.out"
}

case_array() {
  local spec=$WORK/spec.toml out=$WORK/shards job
  write_spec "$spec" 60
  local want
  want=$(single_process_hash "$spec") || exit 1
  job=$(submit --array=1-4 "$SHARDS_SBATCH" "$spec" "$out") || { fail "sbatch refused the array"; exit 1; }
  wait_until "end of every task of array $job" job_done "$job"
  check_eq "array task states" "COMPLETED COMPLETED COMPLETED COMPLETED" "$(job_field "$job" JobState | xargs)"
  check_eq "array task exit codes" "0:0 0:0 0:0 0:0" "$(job_field "$job" ExitCode | xargs)"
  local k sum=0 n
  for k in 1 2 3 4; do
    n=$(rows "$out/shard-$k-of-4.sqlite")
    check_eq "rows of shard $k (flights $((k - 1)), $((k + 3)), ... x 2 arms)" 30 "$n"
    sum=$((sum + n))
  done
  check_eq "rows over all shards" 120 "$sum"
  if ! "$SHC" campaign merge "$out"/shard-{1,2,3,4}-of-4.sqlite -o "$WORK/merged.sqlite" >"$WORK/merge.log" 2>&1; then
    fail "shc campaign merge: $(cat "$WORK/merge.log")"
    exit 1
  fi
  check_eq "merged rows" 120 "$(rows "$WORK/merged.sqlite")"
  check_eq "merged content hash vs single process" "$want" "$(hash_of "$WORK/merged.sqlite")"
}

case $CASE in
  sbatch | requeue | preempt | badinput | array) ;;
  *)
    echo "usage: $0 sbatch|requeue|preempt|badinput|array SHC SOURCE_DIR" >&2
    exit 2
    ;;
esac
cluster_start "$WORK/cluster" || { fail "the private Slurm cluster did not start"; exit 1; }
"case_$CASE"
