#!/usr/bin/env bash
# The zero-shot tables (Table 4's parts, Table 6) with ABIL acting on a belief (`--acting filter`):
# ABIL-BC and ABIL-DT on each experiment's protocol as README gives it (BabyAI's mix on seeds 0, 1,
# 2; the household's and the tabletop's on seed 0, the household's with 1000 training demos), one
# experiment per process, each writing assets/reports/zeroshot-filter/<experiment>/ (a finished
# one is skipped), with greedy-same-weights.md beside its report: the same checkpoints acting
# greedily (`abil bench --policies DIR --greedy`), so the two compare one to one. The checkpoints are kept
# under runs/zeroshot-filter/<experiment>/; scripts/zeroshot-summary.py then writes
# assets/reports/zeroshot-filter/summary.md (greedy → filter per evaluation).
# JOBS processes at a time (default 1; 2 uses both cores of this machine).
# Usage: JOBS=2 scripts/zeroshot-filter.sh [EXPERIMENTS, default all four]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
# A copy, so that rebuilding while the runs go does not change the program under them (one per
# process: two of these scripts may run side by side).
cp "$bin" "/tmp/abil-zeroshot-filter-$$"
export ABIL_BIN="/tmp/abil-zeroshot-filter-$$"
one() { # experiment
  local out="assets/reports/zeroshot-filter/$1"
  [ -f "$out/table.json" ] && return 0
  local flags=(--seeds 0)
  case "$1" in
    babyai-zeroshot) flags=(--seeds 0,1,2) ;;
    minibehavior-*) flags=(--seeds 0 --demos 1000) ;;
  esac
  mkdir -p "$(dirname "$out")"
  "$ABIL_BIN" table "$1" "${flags[@]}" --methods abil-bc,abil-dt --acting filter --checkpoints \
    --out-dir "$out" -q > "$out.log" 2>&1 || { cat "$out.log"; return 1; }
  mkdir -p "$out"
  mv "$out.log" "$out/log.txt"
  local ck="runs/zeroshot-filter/$1"
  rm -rf "$ck" && mkdir -p "$(dirname "$ck")" && mv "$out/checkpoints" "$ck"
  "$ABIL_BIN" bench --policies "$ck" --greedy > "$out/greedy-same-weights.md"
}
export -f one
exps="${1:-babyai-zeroshot minibehavior-zeroshot minibehavior-packages-zeroshot tabletop-zeroshot}"
# shellcheck disable=SC2086
printf '%s\n' $exps | xargs -P "${JOBS:-1}" -I{} bash -c 'one {}'
python3 scripts/zeroshot-summary.py > assets/reports/zeroshot-filter/summary.md
