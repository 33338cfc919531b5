#!/usr/bin/env bash
# Table 2 (household) on the protocol with the DT heads' warm-up (`[training] dt_warmup` in
# kbs/minibehavior/manifest.toml), seed 0, merged from one run per task (or per head) into
# assets/reports/table-minibehavior/warmup-1000/. Each row's sources:
# - 1000 demos, all four methods with the warm-up (warmup-1000/runs/<task>-seed0): the
#   200-demo tasks rerun at 1000 demos, `abil table minibehavior --tasks T --seeds 0 --demos 1000
#   --dt-warmup 2000 [--checkpoints] --out-dir .../runs/T-seed0`;
# - otherwise BC and ABIL-BC from the AVX-512 rerun (avx512/runs: the warm-up touches no BC head),
#   and DT and ABIL-DT from the warm-up runs (dt-warmup/runs, and warmup-1000/runs/<task>-abil-dt
#   for the three tasks whose ABIL-DT had not been run with it: `--methods abil-dt --dt-warmup
#   2000`). `--merge` checks that the pieces of a row share their perception.
# Usage: scripts/minibehavior-table-warmup.sh (after `cargo build`).
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
r=assets/reports/table-minibehavior
out=$r/warmup-1000
files=()
for t in installing-a-printer opening-packages moving-boxes-to-storage making-tea cleaning-a-car \
  throwing-away-leftovers putting-away-dishes sorting-books laying-wood-floors watering-houseplants \
  cleaning-shoes collect-misplaced-items organizing-file-cabinet; do
  if [ -f "$out/runs/$t-seed0/table.json" ]; then
    files+=("$out/runs/$t-seed0/table.json")
    continue
  fi
  files+=("$r/avx512/runs/$t-seed0/table.json:bc,abil-bc")
  case "$t" in
    moving-boxes-to-storage)
      files+=("$r/dt-warmup/runs/$t/table.json" "$r/dt-warmup/runs/$t-abil-dt/table.json") ;;
    organizing-file-cabinet|sorting-books)
      files+=("$r/dt-warmup/runs/$t-dt/table.json" "$r/dt-warmup/runs/$t/table.json") ;;
    making-tea|cleaning-a-car|laying-wood-floors)
      files+=("$r/dt-warmup/runs/$t/table.json" "$out/runs/$t-abil-dt/table.json") ;;
    *)
      files+=("$r/dt-warmup/runs/$t/table.json") ;;
  esac
done
"$bin" table minibehavior --merge "${files[@]}" --out-dir "$out"
