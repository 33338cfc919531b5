#!/usr/bin/env bash
# The household abduction table: 1000 expert demos of every task and variant, abduced with the env's
# truth (oracle) and with noisy:0.3 perception, one thread each, with the KB the manifest gives
# each task; the Markdown table goes to
# assets/reports/minibehavior-abduction.md (and stdout). Usage: scripts/minibehavior-abduction.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/minibehavior-demos
cargo build --quiet
bin="${CARGO_TARGET_DIR:-target}/debug/abil"
"$bin" demos --domain minibehavior --count 1000 --out-dir "$out" -q > /dev/null
report=assets/reports/minibehavior-abduction.md
tmp="$report.tmp"
{
  echo "# Household abduction: 1000 expert demos per task and variant, one thread"
  echo
  echo "Made by \`scripts/minibehavior-abduction.sh\` on $(date -u +%Y-%m-%d)."
  echo
  echo "| task | variant | perception | segmentation acc | pseudo-label acc | perception acc (same atoms) | labels | misfits | seconds |"
  echo "|---|---|---|---:|---:|---:|---:|---:|---:|"
  for f in "$out"/*.abd; do
    name=$(basename "$f" .abd)
    t=${name%-*}
    v=${name##*-}
    for p in oracle noisy:0.3; do
      start=$(date +%s.%N)
      json=$(RAYON_NUM_THREADS=1 "$bin" abduce --demos "$f" --perception "$p" --json -q)
      secs=$(echo "$(date +%s.%N) - $start" | bc)
      echo "$json" | python3 -c "import json,sys; s=json.load(sys.stdin); print(f\"| $t | $v | $p | {s['segmentation_accuracy']:.4f} | {s['label_accuracy']:.4f} | {s['perception_accuracy']:.4f} | {s['labels']} | {s['misfits']} | {float('$secs'):.2f} |\")"
    done
  done
} > "$tmp"
mv "$tmp" "$report"
cat "$report"
