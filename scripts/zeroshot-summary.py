import json, os, re, sys
#!/usr/bin/env python3
"""Prints the zero-shot studies greedy against acting on a belief, on the same weights: per
experiment of scripts/zeroshot-filter.sh (those given, else all four; a missing one is skipped),
each evaluation's ABIL-BC and ABIL-DT, greedy (greedy-same-weights.md: mean score per seed,
averaged over the seeds) → on a belief (table.json: the mean over the seeds).
Usage: scripts/zeroshot-summary.py [EXPERIMENT ...]"""
rows = []
for exp in sys.argv[1:] or ["babyai-zeroshot", "minibehavior-zeroshot", "minibehavior-packages-zeroshot", "tabletop-zeroshot"]:
    base = f"assets/reports/zeroshot-filter/{exp}"
    if not (os.path.exists(f"{base}/table.json") and os.path.exists(f"{base}/greedy-same-weights.md")):
        continue
    d = json.load(open(f"{base}/table.json"))
    filt = {}
    for run in d["runs"]:
        for r in run["reports"]:
            for c in r["cells"]:
                filt[(c["task"], c["variant"], c["method"])] = c["mean"]
    greedy = {}
    for line in open(f"{base}/greedy-same-weights.md"):
        m = re.match(r"\| (\S+) (\S+) (ABIL-BC|ABIL-DT) \(trained on (\S+), seed (\d+)\) \|.*mean score ([0-9.]+)", line)
        if m:
            greedy.setdefault((m[1], m[2], m[3]), []).append(float(m[6]))
    keys = sorted({(t, v) for (t, v, _) in filt})
    for t, v in keys:
        cell = lambda meth: f"{sum(greedy[(t,v,meth)])/len(greedy[(t,v,meth)]):.3f} → {filt[(t,v,meth)]:.3f}" if (t,v,meth) in greedy else f"? → {filt[(t,v,meth)]:.3f}"
        rows.append(f"| {exp} | {t} | {v} | {cell('ABIL-BC')} | {cell('ABIL-DT')} |")
print("| experiment | task | eval | ABIL-BC greedy → filter | ABIL-DT greedy → filter |")
print("|---|---|---|---|---|")
print("\n".join(rows))
