#!/usr/bin/env bash
# bench/world_baseline.sh — the FDD baseline of issue 11: campaigns/demo.toml (same seeds, same
# nominal FDD and designs) flown in still air, in light and in moderate Dryden turbulence (W20 7.7
# and 15.4 m/s at 10 m, no mean wind), and the detection and false-alarm rates of each from
# `shc report --format json`. The variants replace demo.toml's last section ([environment]).
# Usage: bench/world_baseline.sh [OUT_DIR]   (SHC=path/to/shc, THREADS=2)
set -euo pipefail
cd "$(dirname "$0")/.."
SHC=${SHC:-build/engine/cli/shc}
THREADS=${THREADS:-2}
OUT=${1:-$(mktemp -d)}
mkdir -p "$OUT"
base=$(sed '/^\[environment\]/,$d' campaigns/demo.toml)
declare -A world=(
  [still]=""
  [light]=$'[environment]\nturbulence = "dryden"\nw20_m_s = 7.7\naltitude_m = 10.0\n'
  [moderate]=$'[environment]\nturbulence = "dryden"\nw20_m_s = 15.4\naltitude_m = 10.0\n'
)
for name in still light moderate; do
  spec="campaigns/.world-baseline-$name.toml"   # beside demo.toml: its relative model paths resolve
  printf '%s\n%s' "$base" "${world[$name]}" > "$spec"
  "$SHC" campaign run "$spec" --db "$OUT/$name.sqlite" --threads "$THREADS" >&2
  rm -f "$spec"
  "$SHC" report "$OUT/$name.sqlite" -o "$OUT/$name.json" --format json >&2
  echo "$name content hash $("$SHC" campaign hash "$OUT/$name.sqlite")"
  python3 - "$name" "$OUT/$name.json" <<'PY'
import json, sys
name, path = sys.argv[1], sys.argv[2]
for arm in json.load(open(path))["campaigns"][0]["arms"]:
    d, f, h = arm["p_detect"], arm["p_false_alarm"], arm["pre_onset_alarms_all_flights"]["flights"]
    print(f"{name:9s} {arm['name']:7s} P(detect) {d['k']}/{d['n']} = {d['p']:.3f}  "
          f"P(false alarm) {f['k']}/{f['n']} = {f['p']:.3f}  pre-onset alarms {h['k']}/{h['n']}")
PY
done
