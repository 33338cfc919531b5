#!/usr/bin/env python3
"""Prints, per task and variant, ABIL-BC and ABIL-DT greedy (the table's report) against the same
methods acting on a belief (scripts/acting-filter.sh's report), with the reading errors the filter
assumed and whether the perception's weights are the same (fingerprints).
Usage: scripts/acting-compare.py GREEDY_TABLE_JSON FILTER_TABLE_JSON"""
import json
import sys


def cells(path):
    doc = json.load(open(path))
    out = {}
    for run in doc["runs"]:
        for rep in run["reports"]:
            for c in rep["cells"]:
                out[(rep["task"], c["variant"], c["method"])] = c["mean"]
            out[(rep["task"], "weights")] = [w[0] for w in rep["weights"]]
            out[(rep["task"], "errors")] = (rep.get("reading_error"), rep.get("persistent_error"))
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    g, f = cells(sys.argv[1]), cells(sys.argv[2])
    tasks = sorted({k[0] for k in f if len(k) == 3}, key=lambda t: list(k[0] for k in f).index(t))
    print("| task | eval | ABIL-BC greedy → filter | ABIL-DT greedy → filter | reading error / staying put | same perception |")
    print("|---|---|---|---|---|---|")
    worse = 0
    for t in tasks:
        for v in ("basic", "gen"):
            row = []
            for m in ("ABIL-BC", "ABIL-DT"):
                a, b = g.get((t, v, m)), f.get((t, v, m))
                if b is None:
                    row = None
                    break
                mark = "" if a is None or b >= a else " **↓**"
                worse += a is not None and b < a
                row.append(f"{'–' if a is None else f'{a:.3f}'} → {b:.3f}{mark}")
            if row is None:
                continue
            re, pe = f[(t, "errors")]
            errs = f"{max(re or [0]):.3g} / {max(pe or [0]):.3g}"
            same = g.get((t, "weights")) == f.get((t, "weights"))
            print(f"| {t} | {v} | {row[0]} | {row[1]} | {errs} | {'yes' if same else 'no'} |")
    print(f"\ncells below greedy: {worse}")


main()
