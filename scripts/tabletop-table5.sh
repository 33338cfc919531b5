#!/usr/bin/env bash
# Table 5's blocks-in-bowls rows (imperfect grounding): ABIL-BC and ABIL-DT with the perception's
# accuracy forced to 0.9, 0.75 and 0.5 (`reading` noise: each atom in each state wrong with
# probability 1 − A, in learning and acting), one process per accuracy and seed, each writing
# assets/reports/table5-tabletop/acc<A>-seed<S>/ (a finished one is skipped). The baselines read no
# perception: their column is Table 3's (scripts/tabletop-table.sh).
# ACTING=filter acts on a belief over the KB's state (`--acting filter`; reports in
# acc<A>-seed<S>-filter/); NOISE=code makes whole perception table entries wrong instead
# (`--grounding-noise code`, errors that stay put; reports in acc<A>-seed<S>-code[-filter]/).
# Each run keeps its checkpoints under runs/table5-tabletop/<report>/ and, acting on a belief,
# writes greedy-same-weights.md beside its report: the same weights acting greedily under the same
# forced errors (`abil bench --policies DIR --grounding-acc A --greedy`), so the two compare one to one.
# Usage: scripts/tabletop-table5.sh [SEEDS, default "0"] [extra abil flags]
set -euo pipefail
cd "$(dirname "$0")/.."
seeds="${1:-0}"
shift || true
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
# A copy, so that rebuilding while the runs go does not change the program under them (one per
# process: two of these scripts may run side by side, NOISE and ACTING apart).
cp "$bin" "/tmp/abil-tabletop-table5-$$"
bin="/tmp/abil-tabletop-table5-$$"
dir=assets/reports/table5-tabletop
for s in $seeds; do
  for a in 0.75 0.9 0.5; do
    out="$dir/acc$a-seed$s${NOISE:+-$NOISE}${ACTING:+-$ACTING}"
    [ -f "$out/table.json" ] && continue
    mkdir -p "$dir"
    "$bin" table tabletop --tasks blocks-in-bowls --methods abil-bc,abil-dt --grounding-acc "$a" \
      ${NOISE:+--grounding-noise "$NOISE"} --acting "${ACTING:-greedy}" --seeds "$s" --out-dir "$out" \
      --checkpoints -q "$@" > "$out.log" 2>&1 || { cat "$out.log"; exit 1; }
    mkdir -p "$out" && mv "$out.log" "$out/log.txt"
    # The checkpoints (megabytes of weights) are kept out of the reports, under runs/.
    ck="runs/table5-tabletop/$(basename "$out")"
    rm -rf "$ck" && mkdir -p "$(dirname "$ck")" && mv "$out/checkpoints" "$ck"
    if [ "${ACTING:-}" = filter ]; then
      "$bin" bench --policies "$ck" --grounding-acc "$a" --grounding-noise "${NOISE:-reading}" --greedy \
        > "$out/greedy-same-weights.md"
    fi
  done
done
for f in "$dir"/*/table.md; do echo "== $f"; grep '^| blocks' "$f"; done
