#!/usr/bin/env python3
"""Aggregate RUN lines (stdin or files): mean +- std/sqrt(runs) for each numeric key."""
import sys, math
rows = []
src = [open(f) for f in sys.argv[1:]] or [sys.stdin]
for f in src:
    for line in f:
        if line.startswith("RUN "):
            rows.append(dict(kv.split("=", 1) for kv in line.split()[1:]))
n = len(rows)
print(f"runs={n}")
keys = ["Tmean", "a2mean", "nu_ratio", "diss_over_inj", "haff_slope_ratio", "acc_frac", "viol", "raise_coll",
        "wall", "coll_per_s", "cand_per_s", "nsnap", "tend"]
for k in keys:
    x = [float(r[k]) for r in rows]
    m = sum(x) / n
    s = math.sqrt(sum((y - m) ** 2 for y in x) / (n - 1)) if n > 1 else float("nan")
    print(f"{k:18s} {m:.6g} +- {s/math.sqrt(n):.2g}   (std {s:.3g})")
print(f"total_wall         {sum(float(r['wall']) for r in rows):.1f} s")
