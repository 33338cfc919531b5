#!/usr/bin/env python3
"""Prints, per task and variant, ABIL-BC and ABIL-DT greedy (the table's report) against the same
methods acting on a belief (scripts/acting-filter.sh's report), with the reading errors the filter
assumed and whether the perception's weights are the same (fingerprints: where they differ, the greedy row was trained by an older build).
Each side is a table.json or a glob of them (quoted), e.g.
  scripts/acting-compare.py 'assets/reports/table-tabletop/runs/*-seed0/table.json' \
    'assets/reports/table-tabletop-filter/*-seed0/table.json'
With SAME in place of GREEDY, each filter report's greedy side is the greedy-same-weights.md
beside it (scripts/acting-filter.sh writes it: the run's own checkpoints acting greedily, `abil
bench --policies`), so every row compares the same weights.
Usage: scripts/acting-compare.py GREEDY|SAME FILTER"""
import glob
import json
import sys


def cells(pattern):
    out = {}
    paths = sorted(glob.glob(pattern))
    if not paths:
        sys.exit(f"no report matches {pattern}")
    for path in paths:
        read(json.load(open(path)), out)
    return out


def read(doc, out):
    for run in doc["runs"]:
        for rep in run["reports"]:
            for c in rep["cells"]:
                out[(rep["task"], c["variant"], c["method"])] = c["mean"]
            out[(rep["task"], "weights")] = rep["weights"]
            out[(rep["task"], "errors")] = (rep.get("reading_error"), rep.get("persistent_error"))


def same_weights(pattern):
    """The greedy cells of greedy-same-weights.md beside each filter report (bench rows such as
    `| task basic ABIL-BC (trained on task, seed 0) | 3.1 | ms/episode | success 99/100, mean score
    0.990 |`; the mean score is the table's cell, the tabletop's partial reward included)."""
    import os
    import re

    out = {}
    for path in sorted(glob.glob(pattern)):
        md = os.path.join(os.path.dirname(path), "greedy-same-weights.md")
        if not os.path.exists(md):
            continue
        for line in open(md):
            m = re.match(
                r"\| (\S+) (\S+) (ABIL-BC|ABIL-DT) \(.*success (\d+)/(\d+)(?:, mean score ([\d.]+))? \|",
                line,
            )
            if m:
                out[(m[1], m[2], m[3])] = float(m[6]) if m[6] else int(m[4]) / int(m[5])
                f = json.load(open(path))
                for run in f["runs"]:
                    for rep in run["reports"]:
                        out[(rep["task"], "weights")] = rep["weights"]
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    f = cells(sys.argv[2])
    g = same_weights(sys.argv[2]) if sys.argv[1] == "SAME" else cells(sys.argv[1])
    tasks = list(dict.fromkeys(k[0] for k in f if len(k) == 3))
    print("| task | eval | ABIL-BC greedy → filter | ABIL-DT greedy → filter | reading error / staying put | same weights |")
    print("|---|---|---|---|---|---|")
    worse = {True: 0, False: 0}
    for t in tasks:
        gw, fw = g.get((t, "weights"), []), f.get((t, "weights"), [])
        # Per seed: the perception, then each method's networks in the config's order, ABIL's
        # last in both: the filter run's are the greedy run's tail where the weights agree.
        same = len(gw) == len(fw) and all(
            a[0] == b[0] and a[len(a) - len(b) + 1 :] == b[1:] for a, b in zip(gw, fw)
        )
        for v in ("basic", "gen"):
            row = []
            for m in ("ABIL-BC", "ABIL-DT"):
                a, b = g.get((t, v, m)), f.get((t, v, m))
                if b is None:
                    row = None
                    break
                mark = "" if a is None or b >= a else " **↓**"
                worse[same] += a is not None and b < a
                row.append(f"{'–' if a is None else f'{a:.3f}'} → {b:.3f}{mark}")
            if row is None:
                continue
            re, pe = f[(t, "errors")]
            errs = f"{max(re or [0]):.3g} / {max(pe or [0]):.3g}"
            print(f"| {t} | {v} | {row[0]} | {row[1]} | {errs} | {'yes' if same else 'no'} |")
    print(f"\ncells below greedy: {worse[True]} on the same weights, {worse[False]} on other weights")


main()
