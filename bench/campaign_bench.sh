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
# binary, default build/engine/cli/shc), OUT (scratch directory, default a fresh mktemp -d).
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
for t in "${threads[@]}"; do
  db="$out/bench-t$t.sqlite"
  rm -f "$db" "$db-wal" "$db-shm"
  "/usr/bin/time" -v "$shc" campaign run "$spec" --db "$db" --threads "$t" "${limit_args[@]}" \
    > "$out/run-t$t.out" 2> "$out/run-t$t.err" || { cat "$out/run-t$t.err" >&2; exit 1; }
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + p[i]; print s}' "$out/run-t$t.err")
  user=$(awk -F': ' '/User time/ {print $2}' "$out/run-t$t.err")
  rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$out/run-t$t.err")
  tasks=$(sqlite3 "$db" 'select count(*) from flight')
  designs=$(sqlite3 "$db" 'select count(*) from synthesis')
  hash=$("$shc" campaign hash "$db")
  rate=$(awk -v n="$tasks" -v w="$wall" 'BEGIN {printf "%.2f", n / w}')
  [ -z "$base_rate" ] && base_rate=$rate
  speedup=$(awk -v r="$rate" -v b="$base_rate" 'BEGIN {printf "%.2f", r / b}')
  efficiency=$(awk -v s="$speedup" -v t="$t" -v t0="${threads[0]}" 'BEGIN {printf "%.0f %%", 100 * s * t0 / t}')
  cpu_ms=$(awk -v u="$user" -v n="$tasks" 'BEGIN {printf "%.0f", 1000 * u / n}')
  rss_mb=$(awk -v k="$rss_kb" 'BEGIN {printf "%.1f", k / 1024}')
  echo "| $t | $tasks | $wall | $user | $rate | $cpu_ms | $speedup | $efficiency | $rss_mb | $hash | $designs |"
done
