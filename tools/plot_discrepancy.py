#!/usr/bin/env python3
"""Plots like Figures 3-4 of Penzov et al.: one panel per generator, log-log D(N) vs N for every
method, plus the iid expectation 1/(2 sqrt(pi N)); dashed grey markers are the paper's values.
Input: the CSV written by `discrepancy table --csv` (method,rng,N,D,paper_D). Writes OUT (PNG) and
the same name with .svg."""
import argparse
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--csv", required=True)
    ap.add_argument("--out", required=True, help="PNG path; an SVG is written beside it")
    a = ap.parse_args()
    rows = []
    with open(a.csv, newline="") as f:
        for k, r in enumerate(csv.DictReader(f), start=2):
            try:
                rows.append((r["method"], r["rng"], int(r["N"]), float(r["D"]),
                             float(r["paper_D"]) if r.get("paper_D") else None))
            except (KeyError, ValueError) as e:
                sys.exit(f"plot_discrepancy: {a.csv}:{k}: bad row ({e})")
    if not rows:
        sys.exit(f"plot_discrepancy: {a.csv}: no data")
    rngs = list(dict.fromkeys(r[1] for r in rows))
    methods = list(dict.fromkeys(r[0] for r in rows))
    cols = 2 if len(rngs) > 1 else 1
    nrows = math.ceil(len(rngs) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(6.2 * cols, 4.6 * nrows), squeeze=False)
    ns_all = sorted({r[2] for r in rows})
    for idx, g in enumerate(rngs):
        ax = axes[idx // cols][idx % cols]
        for k, m in enumerate(methods):
            pts = sorted((r[2], r[3], r[4]) for r in rows if r[0] == m and r[1] == g)
            if not pts:
                continue
            line, = ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3, label=f"{k + 1}: {m}")
            pp = [(p[0], p[2]) for p in pts if p[2] is not None]
            if pp:
                ax.loglog([p[0] for p in pp], [p[1] for p in pp], "x--", ms=4, lw=0.8, color=line.get_color(),
                          alpha=0.6)
        ax.loglog(ns_all, [0.5 / math.sqrt(math.pi * n) for n in ns_all], "k:", lw=1.2, label="iid 1/(2√(πN))")
        ax.set_title(f"generator: {g}")
        ax.set_xlabel("N")
        ax.set_ylabel("D(N)")
        ax.grid(True, which="both", alpha=0.3)
        if idx == 0:
            ax.legend(fontsize=7, loc="lower left")
    for idx in range(len(rngs), nrows * cols):
        axes[idx // cols][idx % cols].axis("off")
    fig.suptitle("Generalized discrepancy (ours: solid o; paper's Figure 2: dashed x)", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    fig.savefig(os.path.splitext(a.out)[0] + ".svg")


if __name__ == "__main__":
    main()
