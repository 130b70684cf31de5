#!/bin/bash
# The oracle_fdd experiment of docs/oracle.md. Usage (from the repository root, with the patched
# build: `git apply analysis/experiments/oracle_fdd/variants.patch` and build `shc`):
#   analysis/experiments/oracle_fdd/run.sh OUT_DIR [VARIANT...]
# Flies the first 300 envelope flights in all arms into OUT_DIR/base.sqlite (stderr, with one
# "EXP ..." line per reconfiguration request, in OUT_DIR/base.log), then per variant (eff nobias
# fallback late up effup) re-flies only the oracle_fdd arm into OUT_DIR/VARIANT.sqlite: a copy of
# base.sqlite without its oracle_fdd rows (the synthesis table kept, so designs are not solved
# again), resumed with SHC_ORACLE_EXP=VARIANT. Variant shcup re-flies the shc arm instead, with
# SHC_SHC_EXP=up. Creates only files in OUT_DIR.
set -euo pipefail
out=$1; shift
shc=build/engine/cli/shc
spec=campaigns/envelope.toml
mkdir -p "$out"
if [ ! -e "$out/base.sqlite" ]; then
  "$shc" campaign run "$spec" --db "$out/base.sqlite" --limit 300 --threads 2 2> "$out/base.log"
fi
for v in "$@"; do
  arm=oracle_fdd oracle_exp=$v shc_exp=
  if [ "$v" = shcup ]; then arm=shc oracle_exp= shc_exp=up; fi
  cp "$out/base.sqlite" "$out/$v.sqlite"
  sqlite3 "$out/$v.sqlite" "delete from trace where arm='$arm'; delete from flight where arm='$arm'; vacuum;"
  SHC_ORACLE_EXP=$oracle_exp SHC_SHC_EXP=$shc_exp "$shc" campaign run "$spec" --db "$out/$v.sqlite" --limit 300 \
    --threads 2 --resume 2> "$out/$v.log"
done
"$shc" model trim --model campaigns/models/xcell60.toml --json > "$out/trim.json"
