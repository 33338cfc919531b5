#!/usr/bin/env bash
# Table 2 (household) and Table 3 (tabletop) with ABIL acting on a belief (`--acting filter`):
# ABIL-BC and ABIL-DT, seed 0, each table's protocol (1000 demos, the piles 200 as in
# scripts/tabletop-table.sh), one task per process, each writing its own report under
# assets/reports/table-<domain>-filter/<task>-seed0/ (a finished one is skipped, so a stopped run
# resumes where it was), then each domain merged into assets/reports/table-<domain>-filter/.
# Training does not depend on how the agent acts: where the greedy table's row was made by
# today's build the weights are the same (fingerprints in table.json) and the cells compare one to
# one; scripts/acting-compare.py sets them side by side and says which rows share their weights.
# Each run keeps its checkpoints under runs/acting-filter/<domain>/checkpoints/ and writes
# greedy-same-weights.md beside its report: the same weights acting greedily (`abil bench
# --policies`), so every row compares one to one.
# JOBS processes at a time (default 1; 2 uses both cores of this machine).
# Usage: JOBS=2 scripts/acting-filter.sh [extra abil flags]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
# A copy, so that rebuilding while the runs go does not change the program under them.
cp "$bin" /tmp/abil-acting-filter
export ABIL_BIN=/tmp/abil-acting-filter
export ABIL_EXTRA="$*"
one() { # domain task demos
  local out="assets/reports/table-$1-filter/$2-seed0"
  [ -f "$out/table.json" ] && return 0
  mkdir -p "$(dirname "$out")"
  # shellcheck disable=SC2086
  /usr/bin/time -v "$ABIL_BIN" table "$1" --tasks "$2" --seeds 0 --demos "$3" \
    --methods abil-bc,abil-dt --acting filter --checkpoints --out-dir "$out" -q $ABIL_EXTRA \
    > "$out.log" 2>&1 || { cat "$out.log"; return 1; }
  mkdir -p "$out"
  mv "$out.log" "$out/log.txt"
  # The same weights acting greedily, evaluated on the table's protocol: a one-to-one comparison
  # whatever build made the greedy table. The checkpoints (megabytes of weights) are kept out of
  # the reports, under runs/, where `abil bench --policies DIR [--filter]` evaluates them again.
  local ck="runs/acting-filter/$1/checkpoints"
  mkdir -p "$ck"
  rm -rf "${ck:?}/$2-seed0"
  mv "$out/checkpoints/$2-seed0" "$ck/"
  rmdir "$out/checkpoints" 2>/dev/null || true
  mkdir -p "runs/acting-filter/$1/one/$2"
  ln -sfn "$PWD/$ck/$2-seed0" "runs/acting-filter/$1/one/$2/$2-seed0"
  "$ABIL_BIN" bench --policies "runs/acting-filter/$1/one/$2" --greedy > "$out/greedy-same-weights.md"
}
export -f one
# The household's short rows first (a quick one-to-one check), then the longest first, so that
# the two lanes end together.
xargs -P "${JOBS:-1}" -L 1 bash -c 'one "$@"' _ <<'EOF'
minibehavior installing-a-printer 1000
minibehavior opening-packages 1000
minibehavior moving-boxes-to-storage 1000
minibehavior putting-away-dishes 1000
tabletop assembling-kits 1000
minibehavior collect-misplaced-items 1000
minibehavior sorting-books 1000
minibehavior organizing-file-cabinet 1000
minibehavior watering-houseplants 1000
minibehavior throwing-away-leftovers 1000
tabletop separating-20piles 200
tabletop place-red-in-green 1000
tabletop blocks-in-bowls 1000
minibehavior cleaning-shoes 1000
minibehavior cleaning-a-car 1000
minibehavior making-tea 1000
minibehavior laying-wood-floors 1000
tabletop packing-20shapes 1000
tabletop packing-5shapes 1000
EOF
for d in minibehavior tabletop; do
  "$ABIL_BIN" table "$d" --merge assets/reports/table-"$d"-filter/*-seed0/table.json \
    --out-dir assets/reports/table-"$d"-filter
done
