#!/usr/bin/env bash
# Table 2 (household), one task and seed per process, each writing its own report under
# assets/reports/table-minibehavior/runs/<task>-seed<S>/ (a finished one is skipped, so a stopped
# run resumes where it was), then all of them merged into assets/reports/table-minibehavior/.
#
# Demos per task: the paper's 1000 for Installing a printer, Opening packages and Moving boxes,
# and 1000 (a third of the paper's 3000) for Putting away dishes, Throwing away leftovers,
# Sorting books, Collect misplaced items, Organizing the file cabinet, Making tea and Watering
# houseplants, the 200-demo rows furthest below the paper; LONG_DEMOS (default 200: what fits
# this 2-core machine; the paper uses 3000) for the other three.
# The DT heads warm up as the manifest's `[training]` says. One seed is about 4.9 hours here
# (the summed wall times of the runs in assets/reports/table-minibehavior/{avx512,warmup-1000}/runs).
# Usage: scripts/minibehavior-table.sh [SEEDS, default "0"] [extra abil flags]
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:-0}"
shift || true
long="${LONG_DEMOS:-200}"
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
    case "$t" in
      installing-a-printer|opening-packages|moving-boxes-to-storage) n=1000 ;;
      putting-away-dishes|throwing-away-leftovers|sorting-books|collect-misplaced-items) n=1000 ;;
      organizing-file-cabinet|making-tea|watering-houseplants) n=1000 ;;
      *) n="$long" ;;
    esac
    "$bin" table minibehavior --tasks "$t" --seeds "$s" --demos "$n" --out-dir "$out" -q "$@" \
      > "$out.log" 2>&1 || { mkdir -p "$out"; cat "$out.log"; exit 1; }
    mv "$out.log" "$out/log.txt"
  done
done
"$bin" table minibehavior --merge "$dir"/runs/*/table.json --out-dir "$dir"
