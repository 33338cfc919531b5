#!/usr/bin/env bash
# Screenshots of each workbench panel in a real window under Xvfb, and of the Rerun viewer showing
# a recording, into assets/screenshots/. Needs scripts/setup.sh (Xvfb, Mesa, ImageMagick) and, for
# the Rerun ones, the viewer (`ABIL_SETUP_VIEWER=1 scripts/setup.sh` installs rerun-sdk 0.36.3).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet
BIN=${CARGO_TARGET_DIR:-target}/debug/abil
OUT=assets/screenshots
mkdir -p "$OUT"
export DISPLAY=:97
Xvfb "$DISPLAY" -screen 0 1400x900x24 >/dev/null 2>&1 &
XVFB=$!
trap 'kill $XVFB 2>/dev/null || true' EXIT
sleep 1
export XDG_RUNTIME_DIR=$(mktemp -d)
export ABIL_WORKBENCH_STATE=$(mktemp -d)
export LIBGL_ALWAYS_SOFTWARE=1
for tab in kb demos rollouts dashboard; do
  KB=(); [ "$tab" = kb ] && KB=(--kb kbs/babyai/put.kb)
  # The dashboard on the committed reports (Table 1 first), not on whatever runs/ holds here.
  [ "$tab" = dashboard ] && KB=(--runs assets/reports)
  "$BIN" gui --tab "$tab" "${KB[@]}" >/dev/null 2>&1 &
  APP=$!
  sleep "${WAIT:-6}"
  import -window root "$OUT/$tab.png"
  kill "$APP" 2>/dev/null || true
  wait "$APP" 2>/dev/null || true
done
# A long household KB in the editor.
"$BIN" gui --tab kb --kb kbs/minibehavior/cleaning-a-car.kb >/dev/null 2>&1 &
APP=$!
sleep "${WAIT:-6}"
import -window root "$OUT/kb-household.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
# The household inspector on 100-step demos (the file cabinet's KB opens its task's demos).
"$BIN" gui --tab demos --kb kbs/minibehavior/organizing-file-cabinet.kb >/dev/null 2>&1 &
APP=$!
sleep "${WAIT_HOUSEHOLD:-30}"
import -window root "$OUT/demos-household.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
# A household rollout: ABIL-BC on Sorting books when `abil table minibehavior --checkpoints` has
# left its weights under runs/table-minibehavior/checkpoints/, else the expert.
"$BIN" gui --tab rollouts --kb kbs/minibehavior/sorting-books.kb >/dev/null 2>&1 &
APP=$!
sleep "${WAIT:-6}"
sleep 8
import -window root "$OUT/rollouts-household.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
# The tabletop: the inspector on Assembling kits (a pick → place arrow over the table), and the
# oracle's rollout of Placing red in green.
"$BIN" gui --tab demos --kb kbs/tabletop/assembling-kits.kb >/dev/null 2>&1 &
APP=$!
sleep "${WAIT_TABLETOP:-15}"
import -window root "$OUT/demos-tabletop.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
"$BIN" gui --tab rollouts --kb kbs/tabletop/place-red-in-green.kb >/dev/null 2>&1 &
APP=$!
sleep "${WAIT_TABLETOP:-15}"
import -window root "$OUT/rollouts-tabletop.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
# A trained ABIL-BC agent on Placing red in green, where `abil table tabletop --tasks
# place-red-in-green --methods abil-bc,bc --checkpoints --out-dir runs/table-tabletop` left it.
CK=runs/table-tabletop/checkpoints/place-red-in-green-seed0
if [ -d "$CK" ]; then
  "$BIN" gui --tab rollouts --kb kbs/tabletop/place-red-in-green.kb --checkpoint "$CK" >/dev/null 2>&1 &
  APP=$!
  sleep "${WAIT_TABLETOP:-15}"
  import -window root "$OUT/rollouts-tabletop-trained.png"
  kill "$APP" 2>/dev/null || true
  wait "$APP" 2>/dev/null || true
fi
# The household data budgets (success and grounding against demos) on the dashboard.
if [ -d assets/reports/budgets-minibehavior ]; then
  "$BIN" gui --tab dashboard --runs assets/reports/budgets-minibehavior >/dev/null 2>&1 &
  APP=$!
  sleep "${WAIT:-6}"
  import -window root "$OUT/budgets-household.png"
  kill "$APP" 2>/dev/null || true
  wait "$APP" 2>/dev/null || true
fi
# Two quick Pickup runs (100 and 300 demos) compared on the dashboard, with their loss curves;
# then the Train section mid-run (a frame a few seconds after it starts).
rm -rf runs/compare
"$BIN" table babyai --quick --tasks pickup --demos 100 --out-dir runs/compare/pickup-100-demos -q
"$BIN" table babyai --quick --tasks pickup --demos 300 --out-dir runs/compare/pickup-300-demos -q --checkpoints
"$BIN" gui --tab dashboard --runs runs/compare --compare runs/compare/pickup-300-demos >/dev/null 2>&1 &
APP=$!
sleep "${WAIT:-6}"
import -window root "$OUT/dashboard-compare.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
"$BIN" gui --tab dashboard --runs runs/compare --train >/dev/null 2>&1 &
APP=$!
sleep "${WAIT_TRAIN:-2}"
import -window root "$OUT/train-running.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
# That run's ABIL-BC agent acting on its belief: the belief on the KB graph and as a lane.
"$BIN" gui --tab rollouts --filter --checkpoint runs/compare/pickup-300-demos/checkpoints/pickup-seed0 >/dev/null 2>&1 &
APP=$!
sleep "${WAIT:-6}"
sleep 4
import -window root "$OUT/rollouts-belief.png"
kill "$APP" 2>/dev/null || true
wait "$APP" 2>/dev/null || true
if command -v rerun >/dev/null 2>&1; then
  "$BIN" record demo --demos runs/workbench/babyai/pickup-basic-100.abd --demo 0 -o recordings/screenshot-demo.rrd
  rerun --bind 127.0.0.1 --window-size 1400x900 --screenshot-to "$OUT/rerun.png" recordings/screenshot-demo.rrd >/dev/null 2>&1 || true
  test -s "$OUT/rerun.png" && echo "wrote $OUT/rerun.png"
  # A 100-step household demo (the file cabinet) with its abduction.
  "$BIN" demos --domain minibehavior --task organizing-file-cabinet --variant basic --count 10 -o runs/workbench/file-cabinet-10.abd -q >/dev/null
  "$BIN" record demo --demos runs/workbench/file-cabinet-10.abd --demo 3 -o recordings/screenshot-household.rrd
  rerun --bind 127.0.0.1 --window-size 1400x900 --screenshot-to "$OUT/rerun-household.png" recordings/screenshot-household.rrd >/dev/null 2>&1 || true
  test -s "$OUT/rerun-household.png" && echo "wrote $OUT/rerun-household.png"
  # A tabletop demo (Assembling kits): the table with each pick → place as an arrow.
  "$BIN" demos --domain tabletop --task assembling-kits --count 4 -o runs/workbench/kits-4.abd -q >/dev/null
  "$BIN" record demo --demos runs/workbench/kits-4.abd --demo 1 -o recordings/screenshot-tabletop.rrd
  rerun --bind 127.0.0.1 --window-size 1400x900 --screenshot-to "$OUT/rerun-tabletop.png" recordings/screenshot-tabletop.rrd >/dev/null 2>&1 || true
  test -s "$OUT/rerun-tabletop.png" && echo "wrote $OUT/rerun-tabletop.png"
fi
ls -la "$OUT"
