#!/usr/bin/env bash
# Table 2 (household), one task and seed per process, each writing its own report under
# assets/reports/table-minibehavior/runs/<task>-seed<S>/ (a finished one is skipped, so a stopped
# run resumes where it was), then all of them merged into assets/reports/table-minibehavior/.
#
# Demos per task: 1000, the paper's for Installing a printer, Opening packages and Moving boxes
# and a third of its 3000 for the other ten (what fits this 2-core machine); DEMOS overrides it.
# The DT heads warm up as the manifest's `[training]` says. One seed is about 6.6 hours here
# (the summed wall times of the runs in assets/reports/table-minibehavior/{avx512,dt-warmup,
# warmup-1000}/runs, made two or three at a time on the two cores).
# Usage: scripts/minibehavior-table.sh [SEEDS, default "0"] [extra abil flags]
# ABIL acts greedily (`--acting greedy`, the paper's get_op), as the committed reports did; acting
# on a belief, the default since, has its own scripts (acting-filter.sh, table5.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:-0}"
shift || true
n="${DEMOS:-1000}"
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
# A copy, so that rebuilding while the table runs does not change the program under it.
cp "$bin" /tmp/abil-minibehavior-table
bin=/tmp/abil-minibehavior-table
dir=assets/reports/table-minibehavior
mkdir -p "$dir/runs"
tasks="installing-a-printer opening-packages making-tea moving-boxes-to-storage cleaning-a-car
throwing-away-leftovers putting-away-dishes sorting-books laying-wood-floors watering-houseplants
cleaning-shoes collect-misplaced-items organizing-file-cabinet"
for s in $seeds; do
  for t in $tasks; do
    out="$dir/runs/$t-seed$s"
    [ -f "$out/table.json" ] && continue
    "$bin" table minibehavior --tasks "$t" --seeds "$s" --demos "$n" --acting greedy --out-dir "$out" -q "$@" \
      > "$out.log" 2>&1 || { mkdir -p "$out"; cat "$out.log"; exit 1; }
    mv "$out.log" "$out/log.txt"
  done
done
"$bin" table minibehavior --merge "$dir"/runs/*/table.json --out-dir "$dir"
