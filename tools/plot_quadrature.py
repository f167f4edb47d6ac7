#!/usr/bin/env python3
"""Plots and summary tables of the quadrature study (`quadrature study --csv`).

Writes into OUT (a directory):
  error_vs_n_<rule>.png   log-log error vs N per method (geometric mean over generators), slope in
                          the legend, one panel per discrepancy / test integrand
  scatter_<rule>.png      error vs each discrepancy (D_sphere, D_mu of the rule, D_cap), every set,
                          Spearman rank correlation in each panel title
  identities.png          GP RMS error vs wce_L (line y = x) and cap RMS error vs D_cap / sqrt 2
  summary.md              Spearman tables (pooled over N and within N), slopes, identity ratios
A rule is domain / measure / weights, e.g. hemisphere-cosine-pdf."""
import argparse
import csv
import math
import os
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker as mticker  # noqa: E402
import numpy as np  # noqa: E402

DISC = [("D_sphere", "D_sphere (paper)"), ("D", "D_mu (this rule)"), ("D_cap", "D_cap (this rule)")]


def log_ticks(ax):
    """Log axes with a few short labels (1, 2, 5 per decade, two significant digits) and no minor
    labels: a range inside one decade otherwise gets one long label per minor tick, overlapping."""
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(mticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0), numticks=6))
        axis.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:.2g}"))
        axis.set_minor_formatter(mticker.NullFormatter())


def ranks(x):
    x = np.asarray(x, float)
    order = np.argsort(x, kind="mergesort")
    r = np.empty(len(x))
    r[order] = np.arange(len(x))
    # average ties
    vals, inv, counts = np.unique(x, return_inverse=True, return_counts=True)
    sums = np.bincount(inv, weights=r)
    return (sums / counts)[inv]


def spearman(x, y):
    if len(x) < 3:
        return float("nan")
    rx, ry = ranks(x), ranks(y)
    if rx.std() == 0 or ry.std() == 0:
        return float("nan")
    return float(np.corrcoef(rx, ry)[0, 1])


def slope(ns, ys):
    ok = [(n, y) for n, y in zip(ns, ys) if y > 0]
    if len(ok) < 2:
        return float("nan")
    lx = np.log([n for n, _ in ok])
    ly = np.log([y for _, y in ok])
    return float(np.polyfit(lx, ly, 1)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv", required=True)
    ap.add_argument("--out", required=True, help="output directory")
    a = ap.parse_args()
    if not os.path.isdir(a.out):
        sys.exit(f"plot_quadrature: --out '{a.out}' is not a directory")
    with open(a.csv, newline="") as f:
        reader = csv.DictReader(f)
        cols = reader.fieldnames or []
        rows = []
        for k, r in enumerate(reader, start=2):
            try:
                for c in cols[6:]:
                    r[c] = float(r[c])
                r["N"] = int(r["N"])
            except (KeyError, ValueError) as e:
                sys.exit(f"plot_quadrature: {a.csv}:{k}: bad row ({e})")
            rows.append(r)
    if not rows:
        sys.exit(f"plot_quadrature: {a.csv}: no rows")
    errs = [c for c in cols if c.startswith("err_")]
    families = ["gp_rms", "cap_rms"] + errs
    panels = ["wce", "D_cap"] + families
    rules = []
    for r in rows:
        key = (r["domain"], r["measure"], r["weights"])
        if key not in rules:
            rules.append(key)
    by_rule = defaultdict(list)
    for r in rows:
        by_rule[(r["domain"], r["measure"], r["weights"])].append(r)

    md = ["# Quadrature study summary", "", f"Source: {os.path.basename(a.csv)}, {len(rows)} rows.", ""]
    md += ["Spearman rank correlation between each error (RMS over random rotations of the integrand) and "
           "each discrepancy. *pooled*: all sets of the rule (all N); *within N*: median over N of the "
           "correlation across methods x generators at that N.", ""]
    md += ["| rule | error | " + " | ".join(f"{lab} pooled / within N" for _, lab in DISC) + " |",
           "|---|---|" + "---|" * len(DISC)]
    slopes_md = ["", "## Slopes of log error vs log N (geometric mean over generators)", "",
                 "| rule | method | " + " | ".join(panels) + " |", "|---|---|" + "---|" * len(panels)]
    for rule in rules:
        rr = by_rule[rule]
        name = "-".join(rule)
        # Spearman table
        by_n = defaultdict(list)
        for r in rr:
            by_n[r["N"]].append(r)
        for fam in families:
            cells = []
            for dcol, _ in DISC:
                pooled = spearman([r[dcol] for r in rr], [r[fam] for r in rr])
                within = []
                for n, sub in sorted(by_n.items()):
                    s = spearman([r[dcol] for r in sub], [r[fam] for r in sub])
                    if not math.isnan(s):
                        within.append(s)
                w = float(np.median(within)) if within else float("nan")
                cells.append(f"{pooled:+.2f} / {w:+.2f}")
            md.append(f"| {name} | {fam} | " + " | ".join(cells) + " |")
        # error vs N: geometric mean over generators per (method, N)
        methods = sorted({r["method"] for r in rr})
        cell = defaultdict(list)
        for r in rr:
            cell[(r["method"], r["N"])].append(r)

        def curve(m, col):
            ns = sorted(n for (mm, n) in cell if mm == m)
            ys = []
            for n in ns:
                v = [r[col] for r in cell[(m, n)] if r[col] > 0]
                ys.append(math.exp(sum(math.log(x) for x in v) / len(v)) if v else float("nan"))
            return ns, ys
        ncols = 4
        nrows = math.ceil(len(panels) / ncols)
        fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.4 * nrows), squeeze=False)
        cmap = plt.get_cmap("tab20")
        for pi, col in enumerate(panels):
            ax = axes[pi // ncols][pi % ncols]
            for mi, m in enumerate(methods):
                ns, ys = curve(m, col)
                s = slope(ns, ys)
                ax.loglog(ns, ys, marker="o", ms=2.5, lw=1, color=cmap(mi % 20), label=f"{m} ({s:+.2f})")
            ax.set_title(col, fontsize=9)
            ax.set_xlabel("N", fontsize=8)
            log_ticks(ax)
            ax.tick_params(labelsize=7)
            ax.legend(fontsize=5, ncol=1, loc="lower left")
        for pi in range(len(panels), nrows * ncols):
            axes[pi // ncols][pi % ncols].axis("off")
        fig.suptitle(f"{name}: error vs N (legend: log-log slope)", fontsize=11)
        fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))  # room for the suptitle
        fig.savefig(os.path.join(a.out, f"error_vs_n_{name}.png"), dpi=110)
        plt.close(fig)
        for m in methods:
            cells = []
            for col in panels:
                ns, ys = curve(m, col)
                cells.append(f"{slope(ns, ys):+.2f}")
            slopes_md.append(f"| {name} | {m} | " + " | ".join(cells) + " |")
        # scatter
        fig, axes = plt.subplots(len(families), len(DISC), figsize=(3.6 * len(DISC), 2.6 * len(families)), squeeze=False)
        for fi, fam in enumerate(families):
            for di, (dcol, lab) in enumerate(DISC):
                ax = axes[fi][di]
                x = np.array([r[dcol] for r in rr])
                y = np.array([r[fam] for r in rr])
                c = np.log2(np.array([r["N"] for r in rr]))
                ax.scatter(x, y, c=c, s=4, cmap="viridis")
                ax.set_xscale("log")
                ax.set_yscale("log")
                if fam == "cap_rms" and dcol == "D_cap":
                    lo, hi = x[x > 0].min(), x.max()
                    ax.plot([lo, hi], [lo / math.sqrt(2), hi / math.sqrt(2)], "r-", lw=1, label="identity D_cap/sqrt2")
                    ax.legend(fontsize=6)
                ax.set_title(f"{fam} vs {dcol}: rho={spearman(x, y):+.2f}", fontsize=8)
                log_ticks(ax)
                ax.tick_params(labelsize=6)
        fig.suptitle(f"{name}: error vs discrepancy (colour: log2 N)", fontsize=11)
        fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / fig.get_figheight()))  # room for the suptitle
        fig.savefig(os.path.join(a.out, f"scatter_{name}.png"), dpi=100)
        plt.close(fig)

    # identities
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4))
    md_id = ["", "## Identities (ratio of RMS error to its predicted value, over all sets of a rule)", "",
             "| rule | GP: gp_rms / gp_wce median [5%, 95%] | caps: cap_rms / (D_cap / sqrt 2) median [5%, 95%] |",
             "|---|---|---|"]
    for ri, rule in enumerate(rules):
        rr = by_rule[rule]
        name = "-".join(rule)
        gx = np.array([r["gp_wce"] for r in rr])
        gy = np.array([r["gp_rms"] for r in rr])
        cx = np.array([r["D_cap"] / math.sqrt(2) for r in rr])
        cy = np.array([r["cap_rms"] for r in rr])
        axes[0].scatter(gx, gy, s=3, label=name)
        axes[1].scatter(cx, cy, s=3, label=name)
        gr = gy[gx > 0] / gx[gx > 0]
        cr = cy[cx > 0] / cx[cx > 0]
        q = lambda v: f"{np.median(v):.3f} [{np.percentile(v, 5):.3f}, {np.percentile(v, 95):.3f}]"
        md_id.append(f"| {name} | {q(gr)} | {q(cr)} |")
    for ax, t, xl in ((axes[0], "GP functions: RMS error vs wce_L", "wce_L (truncated kernel)"),
                      (axes[1], "random caps: RMS error vs D_cap / sqrt 2", "D_cap / sqrt 2")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        lo, hi = ax.get_xlim()
        ax.plot([lo, hi], [lo, hi], "k-", lw=1, label="identity y = x")
        ax.set_title(t, fontsize=10)
        ax.set_xlabel(xl)
        ax.set_ylabel("RMS error")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "identities.png"), dpi=110)
    plt.close(fig)
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write("\n".join(md + md_id + slopes_md) + "\n")


if __name__ == "__main__":
    main()
