#!/usr/bin/env bash
# Grounding accuracy of the tabletop's crop perception against the number of training demos (the
# paper's Figure 6 tasks: Putting blocks in bowls and Packing 20 shapes), trained by abduction
# alone and graded on 100 held-out demos of seed 99. Writes
# assets/reports/tabletop-grounding/<task>-<demos>.md, the summary table.md and its plot
# grounding.svg (scripts/plot-budget.py).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${BIN:-}" ]; then
  cargo build --quiet
  BIN=${CARGO_TARGET_DIR:-target}/debug/abil
fi
OUT=assets/reports/tabletop-grounding
DATA=runs/demos-tabletop
mkdir -p "$OUT" "$DATA"
TASKS=${TASKS:-"blocks-in-bowls packing-20shapes"}
BUDGETS=${BUDGETS:-"50 100 200 500 1000"}
for t in $TASKS; do
  "$BIN" demos --domain tabletop --task "$t" --variant basic --count 100 --seed 99 -o "$DATA/$t-heldout.abd" -q >/dev/null
  for n in $BUDGETS; do
    # Demos are seeded one by one, so the first n of any larger set are these n.
    "$BIN" demos --domain tabletop --task "$t" --variant basic --count "$n" -o "$DATA/$t-basic-$n.abd" -q >/dev/null
    "$BIN" ground --demos "$DATA/$t-basic-$n.abd" --held-out "$DATA/$t-heldout.abd" -q > "$OUT/$t-$n.md"
  done
done
{
  echo "| task | demos | all heads | time |"
  echo "|---|---:|---:|---:|"
  for t in $TASKS; do
    for n in $BUDGETS; do
      f="$OUT/$t-$n.md"
      all=$(grep '^| all' "$f" | awk -F'|' '{print $3}' | tr -d ' ')
      secs=$(head -1 "$f" | grep -o '[0-9.]* s$')
      echo "| $t | $n | $all | $secs |"
    done
  done
} > "$OUT/table.md"
cat "$OUT/table.md"
scripts/plot-budget.py "$OUT/table.md" "$OUT/grounding.svg" "all heads" \
  "Tabletop: grounding of the crop perception against the number of demos (Figure 6 tasks)"
