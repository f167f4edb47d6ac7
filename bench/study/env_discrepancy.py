#!/usr/bin/env python3
"""Does a point set's discrepancy predict the image error under an environment light?

Runs the convergence study on an environment-lit scene (default: scenes/hemisphere/hemisphere-ao.json,
direct light only, so every pixel is one integral over the sphere of the constant environment times
visibility and the clamped cosine) with the integrators `mis` (environment drawn by the method's
sphere sets, MIS with the BSDF's hemisphere sets) and `bsdf` (hemisphere sets only). Then, for every
sampler x generator, it computes with `quadrature wce` the worst-case errors of the method's sets for
several measures, and prints the Spearman rank correlation between each of them and the study's RMSE
at the largest spp:

  sphere D      Cui-Freeden worst-case error, equal weights, uniform measure on the sphere
                (sqrt(4 pi) D(N): the paper's D(N) up to that factor)
  sphere pdf    the same measure, weights 1/(N p(x)) with the method's exact pdf (the estimator's)
  cosine pdf    the clamped-cosine measure, pdf weights (what a diffuse surface's estimator integrates)
  hemi D        equal weights, uniform measure on the hemisphere (the study page's D(N') column)
  hemi cos pdf  clamped-cosine measure on the hemisphere sets, pdf weights

The point sets are stream 0 of seed 0 with N = the smallest multiple of 96 >= the largest spp (a full
set of every paper method on both domains).
"""
import argparse
import csv
import math
import os
import subprocess
import sys


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def ranks(a):
    order = sorted(range(len(a)), key=lambda i: a[i])
    r = [0.0] * len(a)
    i = 0
    while i < len(order):  # average ranks of ties
        j = i
        while j + 1 < len(order) and a[order[j + 1]] == a[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2.0
        i = j + 1
    return r


def spearman(a, b):
    ra, rb = ranks(a), ranks(b)
    ma, mb = sum(ra) / len(ra), sum(rb) / len(rb)
    num = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    den = math.sqrt(sum((x - ma) ** 2 for x in ra) * sum((y - mb) ** 2 for y in rb))
    return num / den if den > 0 else float("nan")


def wce(binary, points, measure, weights, domain):
    extra = ["--domain", domain] if weights.startswith("pdf:") else []
    out = run([binary, "wce", points, "--measure", measure, "--weights", weights] + extra)
    return float(out.split()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build folder with bin/convergence, bin/discrepancy, bin/quadrature")
    ap.add_argument("--scene", default="scenes/hemisphere/hemisphere-ao.json")
    ap.add_argument("--out", required=True, help="folder for the two studies and the point sets")
    ap.add_argument("--samplers", default="paper")
    ap.add_argument("--rngs", default="halton,mt19937")
    ap.add_argument("--spp-max", type=int, default=256)
    ap.add_argument("--seeds", type=int, default=4)
    a = ap.parse_args()
    b = os.path.join(a.build, "bin")
    os.makedirs(a.out, exist_ok=True)
    rmse = {}
    for integ in ("mis", "bsdf"):
        out = os.path.join(a.out, integ)
        run([os.path.join(b, "convergence"), a.scene, "--samplers", a.samplers, "--rngs", a.rngs,
             "--spp", f"4..{a.spp_max}", "--seeds", str(a.seeds), "--max-depth", "1", "--integrator", integ,
             "--no-plots", "--out", out])
        with open(os.path.join(out, "summary.csv")) as f:
            for row in csv.DictReader(f):
                if int(row["spp"]) == a.spp_max:
                    rmse.setdefault(integ, {})[(row["sampler"], row["rng"])] = float(row["rmse"])
    n = -(-a.spp_max // 96) * 96
    q = os.path.join(b, "quadrature")
    configs = sorted(rmse["mis"])
    table = {}
    for method, rng in configs:
        vals = []
        for domain in ("sphere", "hemisphere"):
            pts = os.path.join(a.out, f"{method}_{rng}_{domain}_{n}.csv")
            run([os.path.join(b, "discrepancy"), "points", "--method", method, "--rng", rng, "--n", str(n),
                 "--domain", domain, "-o", pts])
            if domain == "sphere":
                vals += [wce(q, pts, "sphere", "equal", "sphere"), wce(q, pts, "sphere", f"pdf:{method}", "sphere"),
                         wce(q, pts, "cosine", f"pdf:{method}", "sphere")]
            else:
                vals += [wce(q, pts, "hemisphere", "equal", "hemisphere"),
                         wce(q, pts, "cosine", f"pdf:{method}", "hemisphere")]
        table[(method, rng)] = vals
    names = ["sphere D", "sphere pdf", "cosine pdf", "hemi D", "hemi cos pdf"]
    print(f"scene {a.scene}, depth 1, {a.seeds} seeds, RMSE at {a.spp_max} spp; point sets N = {n}")
    print("| sampler | rng | RMSE mis | RMSE bsdf | " + " | ".join(names) + " |")
    print("|---" * (4 + len(names)) + "|")
    for k in sorted(configs, key=lambda k: rmse["mis"][k]):
        print(f"| {k[0]} | {k[1]} | {rmse['mis'][k]:.4g} | {rmse['bsdf'][k]:.4g} | "
              + " | ".join(f"{v:.4g}" for v in table[k]) + " |")
    print()
    print("Spearman rank correlation of each worst-case error with the RMSE (1: predicts the order)")
    print("| integrator | " + " | ".join(names) + " |")
    print("|---" * (1 + len(names)) + "|")
    for integ in ("mis", "bsdf"):
        r = [rmse[integ][k] for k in configs]
        print(f"| {integ} | " + " | ".join(f"{spearman([table[k][i] for k in configs], r):.2f}"
                                          for i in range(len(names))) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
