#!/usr/bin/env python3
"""Draws a data-budget curve as SVG (no dependencies): a Markdown table with columns `task`,
`demos` and a value column (default `all heads`), one line per task, demos on a log axis.

Usage: scripts/plot-budget.py TABLE.md OUT.svg [VALUE_COLUMN] [TITLE]
(scripts/tabletop-grounding.sh draws assets/reports/tabletop-grounding/grounding.svg with it.)"""
import math, sys

def rows(path, col):
    lines = [l.strip() for l in open(path) if l.strip().startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    out = {}
    for l in lines[2:]:
        cells = [c.strip() for c in l.strip("|").split("|")]
        r = dict(zip(head, cells))
        out.setdefault(r["task"], []).append((int(r["demos"]), float(r[col])))
    for v in out.values():
        v.sort()
    return out

def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    col = sys.argv[3] if len(sys.argv) > 3 else "all heads"
    title = sys.argv[4] if len(sys.argv) > 4 else f"{col} against the number of demos"
    try:
        data = rows(src, col)
    except (KeyError, ValueError, IndexError) as e:
        sys.exit(f"{src}: not a table with task, demos and `{col}` columns ({e})")
    W, H, L, R, T, B = 640, 400, 70, 170, 40, 50
    xs = [d for v in data.values() for d, _ in v]
    lo, hi = math.log10(min(xs)), math.log10(max(xs))
    y0, y1 = 0.5, 1.0
    ys = [y for v in data.values() for _, y in v]
    y0 = min(y0, math.floor(min(ys) * 10) / 10)
    px = lambda d: L + (math.log10(d) - lo) / max(hi - lo, 1e-9) * (W - L - R)
    py = lambda y: T + (y1 - y) / (y1 - y0) * (H - T - B)
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{L}" y="22" font-size="14">{title}</text>']
    k = y0
    while k <= y1 + 1e-9:
        s.append(f'<line x1="{L}" x2="{W-R}" y1="{py(k):.1f}" y2="{py(k):.1f}" stroke="#ddd"/>')
        s.append(f'<text x="{L-8}" y="{py(k)+4:.1f}" text-anchor="end">{k:.1f}</text>')
        k += 0.1
    for d in sorted(set(xs)):
        s.append(f'<line x1="{px(d):.1f}" x2="{px(d):.1f}" y1="{T}" y2="{H-B}" stroke="#eee"/>')
        s.append(f'<text x="{px(d):.1f}" y="{H-B+16}" text-anchor="middle">{d}</text>')
    s.append(f'<text x="{(L+W-R)/2:.0f}" y="{H-10}" text-anchor="middle">demos (log scale)</text>')
    s.append(f'<text x="16" y="{(T+H-B)/2:.0f}" transform="rotate(-90 16 {(T+H-B)/2:.0f})" text-anchor="middle">{col}</text>')
    s.append(f'<rect x="{L}" y="{T}" width="{W-L-R}" height="{H-T-B}" fill="none" stroke="#444"/>')
    for i, (task, v) in enumerate(sorted(data.items())):
        c = colours[i % len(colours)]
        pts = " ".join(f"{px(d):.1f},{py(y):.1f}" for d, y in v)
        s.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="2"/>')
        for d, y in v:
            s.append(f'<circle cx="{px(d):.1f}" cy="{py(y):.1f}" r="3.5" fill="{c}"><title>{task}, {d} demos: {y:.3f}</title></circle>')
        ly = T + 16 + 20 * i
        s.append(f'<line x1="{W-R+12}" x2="{W-R+32}" y1="{ly-4}" y2="{ly-4}" stroke="{c}" stroke-width="2"/>')
        s.append(f'<text x="{W-R+38}" y="{ly}">{task}</text>')
    s.append("</svg>")
    tmp = dst + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(s) + "\n")
    import os
    os.replace(tmp, dst)

main()
