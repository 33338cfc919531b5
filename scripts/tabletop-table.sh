#!/usr/bin/env bash
# Table 3 (the tabletop) and the novel-combination zero-shot (Table 4's tabletop column), one task
# and seed per process, each writing its own report under assets/reports/table-tabletop/runs/
# <task>-seed<S>/ (a finished one is skipped, so a stopped run resumes where it was), then merged
# into assets/reports/table-tabletop/ and assets/reports/table-tabletop-zeroshot/.
#
# Demos per task: the paper's 1000, but PILES_DEMOS (default 200) for Separating 20 piles, whose
# seven pushes per demo and 22 objects per state make 1000 demos at the authors' 300 epochs about
# two hours per method on this 2-core machine. Usage: scripts/tabletop-table.sh [SEEDS, default
# "0"] [extra abil flags]
# ABIL acts greedily (`--acting greedy`, the paper's get_op), as the committed reports did; acting
# on a belief, the default since, has its own scripts (acting-filter.sh, table5.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:-0}"
shift || true
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
# A copy, so that rebuilding while the table runs does not change the program under it.
cp "$bin" /tmp/abil-tabletop-table
bin=/tmp/abil-tabletop-table
run() { # experiment, task (or "" for a study's one job), seed, out, demos
  local out="$4"
  [ -f "$out/table.json" ] && return 0
  mkdir -p "$(dirname "$out")"
  local tasks=()
  [ -n "$2" ] && tasks=(--tasks "$2")
  "$bin" table "$1" "${tasks[@]}" --seeds "$3" --demos "$5" --acting greedy --out-dir "$out" -q "${extra[@]}" \
    > "$out.log" 2>&1 || { mkdir -p "$out"; cat "$out.log"; exit 1; }
  mv "$out.log" "$out/log.txt"
}
extra=("$@")
dir=assets/reports/table-tabletop
zdir=assets/reports/table-tabletop-zeroshot
for s in $seeds; do
  for t in packing-5shapes packing-20shapes place-red-in-green blocks-in-bowls; do
    run tabletop "$t" "$s" "$dir/runs/$t-seed$s" 1000
  done
  run tabletop-zeroshot "" "$s" "$zdir/runs/seed$s" 1000
  run tabletop assembling-kits "$s" "$dir/runs/assembling-kits-seed$s" 1000
  run tabletop separating-20piles "$s" "$dir/runs/separating-20piles-seed$s" "${PILES_DEMOS:-200}"
done
"$bin" table tabletop --merge "$dir"/runs/*/table.json --out-dir "$dir"
"$bin" table tabletop-zeroshot --merge "$zdir"/runs/*/table.json --out-dir "$zdir"
