#!/usr/bin/env bash
# Table 5's blocks-in-bowls rows, greedy against acting on a belief, on one set of weights and more
# episodes than the table's 100 (EPISODES, default 1000): the forced errors change only the
# segmentation abduction starts from, and abduction recovers the same one, so every accuracy and
# noise kind trains the same weights (equal fingerprints in the reports of
# scripts/tabletop-table5.sh). The belief's reading error and share staying put are the ones each
# ACTING=filter report estimated. Run scripts/tabletop-table5.sh first (ACTING=filter, with and
# without NOISE=code); rows whose report is missing are skipped.
# Writes assets/reports/table5-tabletop/same-weights/<noise>-<A>-{greedy,filter}.md and
# summary.md. Usage: scripts/tabletop-table5-same-weights.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
episodes="${EPISODES:-1000}"
dir=assets/reports/table5-tabletop
ck=runs/table5-tabletop/acc0.75-seed0-filter
[ -d "$ck" ] || { echo "no checkpoints in $ck: run ACTING=filter scripts/tabletop-table5.sh 0 first" >&2; exit 1; }
out="$dir/same-weights"
mkdir -p "$out"
score() { # report.md method -> mean score
  grep "basic $2[ ,]" "$1" | sed -E 's/.*mean score ([0-9.]+).*/\1/'
}
summary="| noise | A | ABIL-BC greedy | ABIL-BC filter | ABIL-DT greedy | ABIL-DT filter | reading error / staying put |
|---|---|---:|---:|---:|---:|---|"
for noise in reading code; do
  for a in 0.9 0.75 0.5; do
    suffix=""
    if [ "$noise" = code ]; then suffix=-code; fi
    rep="$dir/acc$a-seed0$suffix-filter/table.json"
    [ -f "$rep" ] || continue
    # The estimates, and whether that run trained the checkpoint's weights.
    read -r err stay same < <(python3 -c "
import json, sys
r, c = (json.load(open(p))['runs'][0]['reports'][0] for p in sys.argv[1:])
print(r['reading_error'][0], r['persistent_error'][0], r['weights'] == c['weights'])" \
      "$rep" "$dir/acc0.75-seed0-filter/table.json")
    if [ "$same" != True ]; then
      echo "$rep: other weights than $ck's (an older build?); skipped" >&2
      continue
    fi
    g="$out/$noise-$a-greedy.md"
    f="$out/$noise-$a-filter.md"
    "$bin" bench --policies "$ck" --episodes "$episodes" --grounding-acc "$a" --grounding-noise "$noise" --greedy > "$g"
    "$bin" bench --policies "$ck" --episodes "$episodes" --grounding-acc "$a" --grounding-noise "$noise" \
      --filter --reading-error "$err" --persistent-error "$stay" > "$f"
    summary+="
| $noise | $a | $(score "$g" ABIL-BC) | $(score "$f" ABIL-BC) | $(score "$g" ABIL-DT) | $(score "$f" ABIL-DT) | $err / $stay |"
  done
done
{
  echo "Blocks-in-bowls (basic), seed 0's weights, mean total reward over $episodes episodes; \`scripts/tabletop-table5-same-weights.sh\`."
  echo
  echo "$summary"
} > "$out/summary.md"
cat "$out/summary.md"
