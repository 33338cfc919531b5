#!/usr/bin/env bash
# Table 1's Pickup, Put and Unlock rows with both perceptions: each predicate reading only the
# part of an object's code it is about (`parts`, ours) or one embedding of the whole (type,
# colour, state) code (`whole`, the authors'). ABIL-BC and ABIL-DT, seeds 0-2, one process per
# task and variant, reports under assets/reports/perception-code/ (an existing one is kept).
# ABIL acts greedily (`--acting greedy`, the paper's get_op), as the committed reports did; acting
# on a belief, the default since, has its own scripts (acting-filter.sh, table5.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --locked
BIN=${CARGO_TARGET_DIR:-target}/debug/abil
OUT=assets/reports/perception-code
mkdir -p "$OUT"
for task in pickup put unlock; do
  for code in whole parts; do
    [ -f "$OUT/$task-$code/table.json" ] && continue
    "$BIN" table babyai --tasks "$task" --seeds 0,1,2 --methods abil-bc,abil-dt \
      --perception-code "$code" --acting greedy --out-dir "$OUT/$task-$code" -q
    echo "$task-$code done"
  done
done
