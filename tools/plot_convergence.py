#!/usr/bin/env python3
"""Plots of a convergence study (the summary.csv that `convergence` writes).

One figure per scene, PNG and SVG, four panels:
  (a) RMSE vs spp, log-log, with the fitted slope of every sampler x rng in the legend
      (the -1/2 slope of plain Monte Carlo drawn for comparison);
  (b) RMSE vs seconds of one run (CPU or wall, as the study's cost_kind column says), log-log:
      what accuracy costs in time;
  (c) efficiency 1/(MSE * seconds) vs spp: higher is better;
  (d) RMSE vs D(N'), the discrepancy of the sampler's direction set at N' >= spp.
Colour = method, line style and marker = generator. With more than 8 series (26 in the full study)
only a highlighted subset is coloured and in the legend: the 3 lowest and the 2 highest RMSE at the
largest spp and cosine with each generator (the study's baseline family); the others are thin grey
lines for context (every slope is in report.md). Uses Debian's python3-matplotlib/numpy only.

Usage: plot_convergence.py --summary OUT/summary.csv --out OUT/plots [--scene NAME] [--dpi 110]
"""
import argparse
import csv
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker as ticker  # noqa: E402
import numpy as np  # noqa: E402

STYLES = [("-", "o"), ("--", "s"), (":", "^"), ("-.", "D"), ((0, (5, 1)), "v"), ((0, (1, 1)), "x")]


def read_summary(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_convergence: {path}: no rows")
    need = {"scene", "sampler", "rng", "spp", "rmse", "seconds", "efficiency", "dn", "slope"}
    missing = need - set(rows[0].keys())
    if missing:
        raise SystemExit(f"plot_convergence: {path}: missing columns {sorted(missing)}")
    scenes = OrderedDict()
    for line, r in enumerate(rows, start=2):
        try:
            key = (r["sampler"], r["rng"])
            pt = {k: float(r[k]) for k in ("spp", "rmse", "seconds", "efficiency", "dn", "slope")}
        except ValueError as e:
            raise SystemExit(f"plot_convergence: {path}:{line}: {e}")
        scenes.setdefault(r["scene"], OrderedDict()).setdefault(key, []).append(pt)
    for series in scenes.values():
        for pts in series.values():
            pts.sort(key=lambda p: p["spp"])
    return scenes


def finite_pos(xs, ys):
    return [(x, y) for x, y in zip(xs, ys) if x > 0 and y > 0 and math.isfinite(x) and math.isfinite(y)]


MAX_COLOURED = 8


def highlighted(series):
    """The series drawn in colour: all of them up to MAX_COLOURED, else the best 3 and worst 2 by
    RMSE at each series' largest spp, and cosine with every generator."""
    keys = list(series)
    if len(keys) <= MAX_COLOURED:
        return set(keys)
    last = sorted(keys, key=lambda k: series[k][-1]["rmse"])
    return set(last[:3]) | set(last[-2:]) | {k for k in keys if k[0] == "cosine"}


def plot_scene(name, series, outdir, dpi, cost_label):
    methods = list(OrderedDict.fromkeys(k[0] for k in series))
    rngs = list(OrderedDict.fromkeys(k[1] for k in series))
    cmap = plt.get_cmap("tab20" if len(methods) > 10 else "tab10")
    colour = {m: cmap(i % cmap.N) for i, m in enumerate(methods)}
    style = {r: STYLES[i % len(STYLES)] for i, r in enumerate(rngs)}

    fig, axes = plt.subplots(2, 2, figsize=(13, 10.5))
    (a, b), (c, d) = axes
    handles, labels = [], []
    shown = highlighted(series)
    grey = None
    for (m, r), pts in series.items():
        ls, mk = style[r]
        if (m, r) in shown:
            kw = dict(color=colour[m], linestyle=ls, marker=mk, markersize=3.5, linewidth=1.4, zorder=3)
        else:
            kw = dict(color="0.72", linestyle=ls, linewidth=0.7, zorder=1)
        spp = [p["spp"] for p in pts]
        rmse = [p["rmse"] for p in pts]
        slope = pts[0]["slope"]
        lab = f"{m} × {r}  ({slope:+.2f})" if math.isfinite(slope) else f"{m} × {r}"
        (h,) = a.plot(spp, rmse, **kw)
        if (m, r) in shown:
            handles.append(h)
            labels.append(lab)
        elif grey is None:
            grey = h
        b.plot([p["seconds"] for p in pts], rmse, **kw)
        xy = finite_pos(spp, [p["efficiency"] for p in pts])
        if xy:
            c.plot(*zip(*xy), **kw)
        xy = finite_pos([p["dn"] for p in pts], rmse)
        if xy:
            d.plot(*zip(*xy), **kw)

    # Plain Monte Carlo slope -1/2 through the geometric mean of the first spp level.
    first = [pts[0] for pts in series.values()]
    s0 = min(p["spp"] for p in first)
    r0 = math.exp(np.mean([math.log(p["rmse"]) for p in first if p["spp"] == s0 and p["rmse"] > 0]))
    s1 = max(pts[-1]["spp"] for pts in series.values())
    xs = np.array([s0, s1])
    a.plot(xs, r0 * (xs / s0) ** -0.5, color="black", linewidth=0.8, alpha=0.6, linestyle=(0, (8, 4)))
    a.annotate("slope −1/2", (xs[1], r0 * (xs[1] / s0) ** -0.5), fontsize=8, ha="right", va="bottom")

    a.set(xscale="log", yscale="log", xlabel="samples per pixel", ylabel="RMSE vs reference",
          title="(a) RMSE vs spp (fitted slope in legend)")
    b.set(xscale="log", yscale="log", xlabel=f"{cost_label} of one run [s]", ylabel="RMSE",
          title="(b) RMSE vs time: lower-left is better")
    c.set(xscale="log", yscale="log", xlabel="samples per pixel", ylabel="1 / (MSE · s)",
          title="(c) efficiency: higher is better")
    d.set(xscale="log", yscale="log", xlabel="D(N′) of the direction set, N′ ≥ spp", ylabel="RMSE",
          title="(d) RMSE vs discrepancy")
    for ax in axes.flat:
        ax.grid(True, which="both", alpha=0.25)
        for axis in (ax.xaxis, ax.yaxis):
            # Labels at 1, 2, 5 x 10^k only, so narrow log ranges still get labels that do not collide.
            axis.set_major_locator(ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
            axis.set_minor_locator(ticker.LogLocator(base=10, subs=np.arange(1, 10)))
            axis.set_minor_formatter(ticker.NullFormatter())
    fig.suptitle(f"Convergence: {name}", fontsize=13)
    if grey is not None:
        handles.append(grey)
        labels.append(f"the other {len(series) - len(shown)} sampler × rng (grey; slopes in report.md)")
    ncol = 4 if len(labels) > 12 else 3
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=7.5, frameon=False,
               title="sampler × rng  (fitted log-log slope of RMSE vs spp)", title_fontsize=8)
    rows = math.ceil(len(labels) / ncol)
    fig.tight_layout(rect=(0, min(0.04 + 0.018 * rows, 0.4), 1, 0.97))
    os.makedirs(outdir, exist_ok=True)
    paths = []
    for ext in ("png", "svg"):
        p = os.path.join(outdir, f"{name}.{ext}")
        tmp = os.path.join(outdir, f".{name}.tmp.{ext}")
        fig.savefig(tmp, dpi=dpi)
        os.replace(tmp, p)  # atomic: never a truncated plot
        paths.append(p)
    plt.close(fig)
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--summary", required=True, help="summary.csv written by convergence")
    ap.add_argument("--out", required=True, help="output folder for <scene>.png / <scene>.svg")
    ap.add_argument("--scene", action="append", help="only these scenes (repeatable)")
    ap.add_argument("--dpi", type=int, default=110)
    args = ap.parse_args(argv)
    if not os.path.exists(args.summary):
        raise SystemExit(f"plot_convergence: {args.summary}: no such file")
    scenes = read_summary(args.summary)
    with open(args.summary, newline="") as f:
        first = next(csv.DictReader(f), {})
    cost_label = {"cpu": "CPU time", "wall": "wall time"}.get(first.get("cost_kind", "wall"), "time")
    for name, series in scenes.items():
        if args.scene and name not in args.scene:
            continue
        for p in plot_scene(name, series, args.out, args.dpi, cost_label):
            print(f"plot_convergence: wrote {p}", file=sys.stderr)


if __name__ == "__main__":
    main()
