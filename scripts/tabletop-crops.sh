#!/usr/bin/env bash
# Table 3 with the perception reading image crops (`--perception crops`: a CNN on each object's
# 24 × 24 crop, trained by abduction, answers the colours and shapes for abduction and acting),
# one task and seed per process, each writing assets/reports/table-tabletop-crops/runs/
# <task>-seed<S>/ (a finished one is skipped), then merged into assets/reports/table-tabletop-crops/.
# Usage: scripts/tabletop-crops.sh [SEEDS, default "0"] [TASKS, default the four pick-and-place
# tasks with colours or shapes to read] [extra abil flags]
# ABIL acts greedily (`--acting greedy`, the paper's get_op), as the committed reports did; acting
# on a belief, the default since, has its own scripts (acting-filter.sh, table5.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:-0}"
tasks="${2:-packing-5shapes packing-20shapes place-red-in-green blocks-in-bowls}"
shift 2 || shift $# || true
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
cp "$bin" /tmp/abil-tabletop-crops
bin=/tmp/abil-tabletop-crops
dir=assets/reports/table-tabletop-crops
for s in $seeds; do
  for t in $tasks; do
    out="$dir/runs/$t-seed$s"
    [ -f "$out/table.json" ] && continue
    mkdir -p "$dir/runs"
    "$bin" table tabletop --tasks "$t" --seeds "$s" --demos 1000 --perception crops \
      --acting greedy --out-dir "$out" -q "$@" > "$out.log" 2>&1 || { mkdir -p "$out"; cat "$out.log"; exit 1; }
    mv "$out.log" "$out/log.txt"
  done
done
"$bin" table tabletop --merge "$dir"/runs/*/table.json --out-dir "$dir"
