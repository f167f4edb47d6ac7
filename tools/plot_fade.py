#!/usr/bin/env python3
"""Plots of the fade study (`fade --out DIR`: DIR/fade.csv and DIR/fade-steps.csv).

Writes into OUT (a directory):
  fade-spearman.png  Spearman rank correlation over the samplers of image MSE with each
                     discrepancy (and of the direction sets' part of the MSE with D_cos), against
                     the max depth, one panel per scene and integrator / pixel sample, one line
                     style per N; black: the MSE ranking of one half of the direction seeds
                     against the other's (how reproducible the ranking itself is)
  fade-share.png     the share of the variance from the dimensions the direction sets do not
                     control (median over the samplers, bars: min to max), same panels
  fade-scatter.png   image MSE against D_cos for every sampler at four steps, from one quadrature
                     per pixel to full path tracing"""
import argparse
import csv
import math
import os
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DISC = ["D_sphere", "D_hemi", "D_cos", "D_cap"]
COLOURS = {"D_sphere": "tab:red", "D_hemi": "tab:orange", "D_cos": "tab:blue", "D_cap": "tab:green"}
COLUMNS = [("bsdf", "center"), ("bsdf", "jitter"), ("mis", "center"), ("mis", "jitter")]


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        return float(s)
    except ValueError:
        return math.nan


def panels(steps):
    scenes = list(dict.fromkeys(r["scene"] for r in steps))
    cols = [c for c in COLUMNS if any((r["integrator"], r["pixel_sample"]) == c for r in steps)]
    ns = sorted({int(r["n"]) for r in steps})
    depths = sorted({int(r["depth"]) for r in steps})
    return scenes, cols, ns, depths


def grid(scenes, cols):
    fig, axes = plt.subplots(len(scenes), len(cols), figsize=(3.3 * len(cols), 2.7 * len(scenes)),
                             sharex=True, sharey=True, squeeze=False)
    for i, sc in enumerate(scenes):
        for j, (integ, ps) in enumerate(cols):
            axes[i][j].set_title(f"{sc}: {integ}, {ps}", fontsize=9)
            axes[i][j].grid(alpha=0.3)
    return fig, axes


def step_rows(steps, scene, integrator, pixel_sample, n):
    """The step summaries of one panel and N, by max depth."""
    return {int(r["depth"]): r for r in steps
            if r["scene"] == scene and r["integrator"] == integrator and r["pixel_sample"] == pixel_sample
            and int(r["n"]) == n}


def style(n, ns):
    return "-" if n == ns[-1] else ("--" if len(ns) == 2 or n == ns[0] else ":")


def plot_spearman(steps, out):
    scenes, cols, ns, depths = panels(steps)
    fig, axes = grid(scenes, cols)
    xs = list(range(len(depths)))
    for i, sc in enumerate(scenes):
        for j, (integ, ps) in enumerate(cols):
            ax = axes[i][j]
            ax.axhline(0, color="k", lw=0.6)
            for n in ns:
                rows = step_rows(steps, sc, integ, ps, n)
                for d in DISC:
                    ys = [num(rows[k][f"rho_mse_{d}"]) if k in rows else math.nan for k in depths]
                    ax.plot(xs, ys, style(n, ns), color=COLOURS[d], marker="o", ms=3,
                            label=f"MSE vs {d}, N={n}")
                ys = [num(rows[k]["rho_sphere_D_cos"]) if k in rows else math.nan for k in depths]
                ax.plot(xs, ys, style(n, ns), color="0.45", marker="x", ms=4, lw=0.9,
                        label=f"sphere part vs D_cos, N={n}")
                ys = [num(rows[k]["rho_split"]) if k in rows else math.nan for k in depths]
                ax.plot(xs, ys, style(n, ns), color="k", marker="^", ms=3, lw=0.7,
                        label=f"MSE half vs half (ceiling), N={n}")
            ax.set_ylim(-1.05, 1.05)
            ax.set_xticks(xs, [str(d) for d in depths])
            if i == len(scenes) - 1:
                ax.set_xlabel("max depth")
            if j == 0:
                ax.set_ylabel("Spearman rho")
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=6, fontsize=7, frameon=False)
    fig.suptitle("Does a discrepancy of the direction sets rank the samplers by image MSE?", fontsize=11)
    fig.tight_layout(rect=(0, 0.07 + 0.01 * len(ns), 1, 0.97))
    fig.savefig(os.path.join(out, "fade-spearman.png"), dpi=110)
    plt.close(fig)


def plot_share(steps, out):
    scenes, cols, ns, depths = panels(steps)
    fig, axes = grid(scenes, cols)
    xs = list(range(len(depths)))
    for i, sc in enumerate(scenes):
        for j, (integ, ps) in enumerate(cols):
            ax = axes[i][j]
            for k, n in enumerate(ns):
                rows = step_rows(steps, sc, integ, ps, n)
                off = (k - (len(ns) - 1) / 2) * 0.08
                med = [num(rows[d]["other_share_median"]) if d in rows else math.nan for d in depths]
                lo = [num(rows[d]["other_share_min"]) if d in rows else math.nan for d in depths]
                hi = [num(rows[d]["other_share_max"]) if d in rows else math.nan for d in depths]
                ax.errorbar([x + off for x in xs], med, yerr=[[m - l for m, l in zip(med, lo)], [h - m for m, h in zip(med, hi)]],
                            fmt=style(n, ns) + "o", ms=3, capsize=2, label=f"N={n}")
            ax.set_ylim(-0.05, 1.05)
            ax.set_xticks(xs, [str(d) for d in depths])
            if i == len(scenes) - 1:
                ax.set_xlabel("max depth")
            if j == 0:
                ax.set_ylabel("other dims' share")
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=len(ns), fontsize=8, frameon=False)
    fig.suptitle("Share of the variance from dimensions the direction sets do not control\n"
                 "E[Var(X | S)] / Var(X), median over samplers (bars: min to max)", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.94))
    fig.savefig(os.path.join(out, "fade-share.png"), dpi=110)
    plt.close(fig)


def plot_scatter(rows, out):
    keys = list(dict.fromkeys((r["scene"], r["depth"], r["integrator"], r["pixel_sample"]) for r in rows))
    wanted = [("hemisphere-ao", "1", "bsdf", "center"), ("hemisphere-sun", "1", "bsdf", "center"),
              ("hemisphere-ao", "8", "mis", "jitter"), ("cornell-box", "8", "mis", "jitter")]
    pick = [k for k in wanted if k in keys] or keys[:4]
    methods = sorted({r["method"] for r in rows})
    cmap = plt.get_cmap("tab20")
    mcol = {m: cmap(i % 20) for i, m in enumerate(methods)}
    rngs = sorted({r["rng"] for r in rows})
    marks = dict(zip(rngs, "os^vD"))
    ns = sorted({int(r["n"]) for r in rows})
    fig, axes = plt.subplots(1, len(pick), figsize=(3.6 * len(pick), 3.6), squeeze=False)
    for ax, k in zip(axes[0], pick):
        sel = [r for r in rows if (r["scene"], r["depth"], r["integrator"], r["pixel_sample"]) == k]
        for r in sel:
            face = mcol[r["method"]] if int(r["n"]) == ns[-1] else "none"
            ax.scatter(num(r["D_cos"]), num(r["mse"]), marker=marks[r["rng"]], s=22, facecolors=face,
                       edgecolors=mcol[r["method"]])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{k[0]} d{k[1]} {k[2]} {k[3]}", fontsize=9)
        ax.set_xlabel("D_cos (pdf weights)")
        ax.grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel("image MSE")
    handles = [plt.Line2D([], [], ls="", marker="o", color=mcol[m], label=m) for m in methods]
    handles += [plt.Line2D([], [], ls="", marker=marks[g], color="k", mfc="none", label=g) for g in rngs]
    fig.legend(handles=handles, loc="lower center", ncol=8, fontsize=7, frameon=False)
    fig.suptitle(f"Image MSE against D_cos (filled: N = {ns[-1]}, open: smaller N)", fontsize=10)
    fig.tight_layout(rect=(0, 0.13, 1, 0.93))
    fig.savefig(os.path.join(out, "fade-scatter.png"), dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--csv", required=True, help="fade.csv")
    ap.add_argument("--steps", required=True, help="fade-steps.csv")
    ap.add_argument("--out", required=True, help="output directory")
    a = ap.parse_args()
    rows, steps = read(a.csv), read(a.steps)
    if not rows or not steps:
        raise SystemExit("plot_fade.py: no rows in " + (a.csv if not rows else a.steps))
    os.makedirs(a.out, exist_ok=True)
    plot_spearman(steps, a.out)
    plot_share(steps, a.out)
    plot_scatter(rows, a.out)


if __name__ == "__main__":
    main()
