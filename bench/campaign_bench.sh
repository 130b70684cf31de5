#!/usr/bin/env bash
# bench/campaign_bench.sh — campaign runner throughput at 1 and 2 threads (docs/PERFORMANCE.md).
#
#   bench/campaign_bench.sh SPEC [LIMIT] [THREADS...]     e.g. bench/campaign_bench.sh campaigns/demo.toml
#
# Runs `shc campaign run SPEC --limit LIMIT --threads T` into a fresh database for each T (default
# 1 2) under /usr/bin/time -v and prints one Markdown row per run: tasks, wall s, user s, tasks/s,
# CPU ms per task, speed-up and parallel efficiency against the first T, peak RSS, the content
# hash (equal across T: the runs flew the same flights) and the number of LMI designs solved.
# Every run starts with a cold controller library (a new database). Environment: SHC (the shc
# binary, default build/engine/cli/shc), OUT (scratch directory, default a fresh mktemp -d),
# WARM=1 (one more run with every design loaded from the database, see below).
set -euo pipefail

if [ $# -lt 1 ]; then
  echo "usage: $0 SPEC [LIMIT] [THREADS...]" >&2
  exit 2
fi
spec=$1
limit=${2:-0}
shift $(( $# >= 2 ? 2 : 1 ))
threads=("$@")
[ ${#threads[@]} -eq 0 ] && threads=(1 2)
shc=${SHC:-build/engine/cli/shc}
out=${OUT:-$(mktemp -d)}
[ -x "$shc" ] || { echo "$0: no shc binary at $shc (set SHC)" >&2; exit 2; }
[ -f "$spec" ] || { echo "$0: no spec $spec" >&2; exit 2; }

limit_args=()
[ "$limit" != "0" ] && limit_args=(--limit "$limit")

echo "spec $spec, limit ${limit}, $(nproc) CPUs, $(date -u +%Y-%m-%dT%H:%MZ), load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| threads | tasks | wall s | user s | tasks/s | CPU ms/task | speed-up | efficiency | peak RSS MB | content hash | designs solved |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
base_rate=""
# One run under /usr/bin/time into `db` (which may hold stored designs), one Markdown row.
measure() {
  local label=$1 t=$2 db=$3
  shift 3
  local designs_before
  designs_before=$( [ -f "$db" ] && sqlite3 "$db" 'select count(*) from synthesis' || echo 0)
  "/usr/bin/time" -v "$shc" campaign run "$spec" --db "$db" --threads "$t" "${limit_args[@]}" "$@" \
    > "$db.out" 2> "$db.err" || { cat "$db.err" >&2; exit 1; }
  local wall user rss_kb tasks designs hash rate speedup efficiency cpu_ms rss_mb
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + p[i]; print s}' "$db.err")
  user=$(awk -F': ' '/User time/ {print $2}' "$db.err")
  rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$db.err")
  tasks=$(sqlite3 "$db" 'select count(*) from flight')
  designs=$(( $(sqlite3 "$db" 'select count(*) from synthesis') - designs_before ))
  hash=$("$shc" campaign hash "$db")
  rate=$(awk -v n="$tasks" -v w="$wall" 'BEGIN {printf "%.2f", n / w}')
  [ -z "$base_rate" ] && base_rate=$rate
  speedup=$(awk -v r="$rate" -v b="$base_rate" 'BEGIN {printf "%.2f", r / b}')
  efficiency=$(awk -v s="$speedup" -v t="$t" -v t0="${threads[0]}" 'BEGIN {printf "%.0f %%", 100 * s * t0 / t}')
  cpu_ms=$(awk -v u="$user" -v n="$tasks" 'BEGIN {printf "%.0f", 1000 * u / n}')
  rss_mb=$(awk -v k="$rss_kb" 'BEGIN {printf "%.1f", k / 1024}')
  if [ -n "$label" ]; then  # not comparable with the cold runs
    speedup="–"
    efficiency=$(awk -v u="$user" -v w="$wall" 'BEGIN {printf "%.0f %% of %d CPUs busy", 100 * u / w / '"$t"', '"$t"'}')
  fi
  echo "| $label$t | $tasks | $wall | $user | $rate | $cpu_ms | $speedup | $efficiency | $rss_mb | $hash | $designs |"
}

for t in "${threads[@]}"; do
  db="$out/bench-t$t.sqlite"
  rm -f "$db" "$db-wal" "$db-shm"
  measure "" "$t" "$db"
done

# WARM=1: the same flights again at the last thread count with every design stored: a copy of
# the first run's database without its flights, flown with --resume (0 designs solved; the same
# content hash if stored designs fly exactly as solved ones).
if [ "${WARM:-0}" = "1" ]; then
  t=${threads[$(( ${#threads[@]} - 1 ))]}
  warm="$out/bench-warm.sqlite"
  rm -f "$warm" "$warm-wal" "$warm-shm"
  sqlite3 "$out/bench-t${threads[0]}.sqlite" "VACUUM INTO '$warm'"
  sqlite3 "$warm" 'DELETE FROM trace; DELETE FROM flight;'
  measure "warm, " "$t" "$warm" --resume
fi
