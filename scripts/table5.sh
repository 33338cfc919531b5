#!/usr/bin/env bash
# Table 5 (imperfect grounding) on Pickup, one configuration per process, each writing its own
# report under assets/reports/table5/: grounding accuracy A in {1, 0.9, 0.75, 0.5}, noise kind
# `reading` or `code` (errors in learning and acting), acting `greedy` or `filter`, repeats
# `repeat` (the authors' argmax) or `avoid`; ABIL-BC and ABIL-DT on seeds 0-2. BC and DT need no
# perception, so their columns come from one run per repeats setting at A = 1. A report already
# there is kept (delete it to rerun), so a stopped run picks up where it was.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --locked
# A copy, so that rebuilding while the table runs does not change the program under it.
# TABLE5_BIN names another copy, for a second run beside (e.g. REPEATS=avoid beside REPEATS=repeat).
BIN="${TABLE5_BIN:-/tmp/abil-table5}"
cp "${CARGO_TARGET_DIR:-target}/debug/abil" "$BIN"
OUT=assets/reports/table5
mkdir -p "$OUT"
run() { # name, args...
  local name=$1; shift
  [ -f "$OUT/$name/table.json" ] && return 0
  "$BIN" table babyai --tasks pickup --seeds 0,1,2 "$@" --out-dir "$OUT/$name" -q
  echo "$name: $(grep -c '' "$OUT/$name/table.csv") rows"
}
for repeats in avoid repeat; do
  run "baselines-$repeats" --methods bc,dt --repeats "$repeats"
done
# REPEATS="repeat avoid" runs the authors' protocol first.
for repeats in ${REPEATS:-avoid repeat}; do
  for acting in filter greedy; do
    [ "${ONLY_ACTING:-}" ] && [ "$acting" != "$ONLY_ACTING" ] && continue
    run "a1-$acting-$repeats" --methods abil-bc,abil-dt --acting "$acting" --repeats "$repeats"
    for noise in reading code; do
      for a in 0.9 0.75 0.5; do
        run "$noise-$a-$acting-$repeats" --methods abil-bc,abil-dt --acting "$acting" \
          --repeats "$repeats" --grounding-acc "$a" --grounding-noise "$noise"
      done
    done
  done
done
