#!/usr/bin/env python3
"""Prints Table 5 (imperfect grounding, Pickup) as Markdown from the reports scripts/table5.sh
writes under assets/reports/table5/: per repeats setting, per noise kind and accuracy, ABIL-BC and
ABIL-DT acting on a belief (filter) and greedily, beside BC and DT (which read no perception) and
the paper's numbers. Cells are success basic / gen, mean over seeds 0-2."""
import json, os, sys

root = sys.argv[1] if len(sys.argv) > 1 else "assets/reports/table5"

def report(name):
    p = os.path.join(root, name, "table.json")
    if not os.path.exists(p):
        return None
    return json.load(open(p))["runs"][0]["reports"][0]

def cell(r, method):
    if r is None:
        return "–", None
    vals = {c["variant"]: c for c in r["cells"] if c["method"] == method}
    if not vals:
        return "–", None
    b, g = vals.get("basic"), vals.get("gen")
    paper = (b["paper"], g["paper"]) if b and g and b["paper"] is not None else None
    return f'{b["mean"]:.3f} / {g["mean"]:.3f}', paper

for repeats in ["avoid", "repeat"]:
    base = report(f"baselines-{repeats}")
    print(f"\n**repeats: {repeats}** (BC {cell(base, 'BC')[0]}, DT {cell(base, 'DT')[0]} at every A: they read no perception)\n")
    print("| noise | A | grounding | reading error (filter) | staying put (filter) | ABIL-BC filter | ABIL-BC greedy | ABIL-DT filter | ABIL-DT greedy | paper ABIL-BC | paper ABIL-DT |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    rows = [("none", "1", "a1")] + [(n, a, f"{n}-{a}") for n in ["reading", "code"] for a in ["0.9", "0.75", "0.5"]]
    for noise, a, stem in rows:
        f, g = report(f"{stem}-filter-{repeats}"), report(f"{stem}-greedy-{repeats}")
        r = f or g
        if r is None:
            continue
        ground = sum(r["grounding"]) / len(r["grounding"])
        err = " / ".join(f"{e:.3f}" for e in (f or {}).get("reading_error", [])) or "–"
        put = " / ".join(f"{e:.3f}" for e in (f or {}).get("persistent_error", [])) or "–"
        fb, pb = cell(f, "ABIL-BC")
        gb, pb2 = cell(g, "ABIL-BC")
        fd, pd = cell(f, "ABIL-DT")
        gd, pd2 = cell(g, "ABIL-DT")
        pb, pd = pb or pb2, pd or pd2
        paper = lambda p: f"{p[0]:.3f} / {p[1]:.3f}" if p else "–"
        print(f"| {noise} | {a} | {ground:.3f} | {err} | {put} | {fb} | {gb} | {fd} | {gd} | {paper(pb)} | {paper(pd)} |")
