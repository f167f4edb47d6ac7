#!/usr/bin/env python3
"""RMSE and fitted RMSE-vs-spp slopes of a convergence study per image region: all pixels, the
light's edges (pixels within --edge pixels of the emitters' projected bounding box, which holds
the pixels that straddle the light's outline) and the pixels away from the light (more than
--away pixels outside that box). Reads OUT/runs.csv and the run images the study kept
(OUT/runs/...), and the study's reference EXR.

Per configuration (sampler x rng) and spp: RMSE = sqrt(mean over seeds of the region's MSE); the
slope is the least-squares fit of log RMSE against log spp over every spp level (-0.5 is plain
Monte Carlo). With --reference-variance (the study's REF-variance.exr), the reference's own
expected squared error (the region's mean variance) is subtracted from each MSE first, so that a
noisy reference does not flatten the slopes.

Usage: tools/convergence/region_slopes.py STUDY_DIR --reference REF.exr --scene SCENE.json
                                          [--reference-variance REF-variance.exr]
                                          [--edge 1] [--away 2] [--csv out.csv]
"""
import argparse, csv, math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(HERE)), "bench", "renderer"))
from bench_cycles import light_mask, rgb  # noqa: E402  (EXR reader and the light's projection)


def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study")
    ap.add_argument("--reference", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--reference-variance")
    ap.add_argument("--edge", type=float, default=1.0)
    ap.add_argument("--away", type=float, default=2.0)
    ap.add_argument("--csv")
    a = ap.parse_args()
    w, h, ref, _ = rgb(a.reference)
    near = [not m for m in light_mask(a.scene, w, h, a.edge)]
    away = light_mask(a.scene, w, h, a.away)
    regions = {"all": [True] * (w * h), "edges": near, "away": away}
    floor = {r: 0.0 for r in regions}
    if a.reference_variance:
        vw, vh, var, _ = rgb(a.reference_variance)
        if (vw, vh) != (w, h):
            sys.exit(f"{a.reference_variance}: {vw}x{vh}, the reference is {w}x{h}")
        for r, m in regions.items():
            floor[r] = sum(var[c][i] for c in range(3) for i in range(w * h) if m[i]) / (3 * sum(m))
    acc = {}  # (sampler, rng, spp) -> region -> [sum of MSE, count]
    with open(os.path.join(a.study, "runs.csv")) as f:
        for row in csv.DictReader(f):
            if not row["image"]:
                continue
            iw, ih, img, _ = rgb(os.path.join(a.study, row["image"]))
            if (iw, ih) != (w, h):
                sys.exit(f"{row['image']}: {iw}x{ih}, the reference is {w}x{h}")
            key = (row["sampler"], row["rng"], int(row["spp"]))
            for name, mask in regions.items():
                s, n = 0.0, 0
                for c in range(3):
                    for i in range(w * h):
                        if mask[i]:
                            s += (img[c][i] - ref[c][i]) ** 2
                            n += 1
                e = acc.setdefault(key, {}).setdefault(name, [0.0, 0])
                e[0] += s / n
                e[1] += 1
    configs = sorted({(k[0], k[1]) for k in acc})
    spps = sorted({k[2] for k in acc})
    print(f"{a.study}: {sum(regions['edges'])} edge pixels (within {a.edge} px of the light's box), "
          f"{sum(regions['away'])} away (more than {a.away} px), {w * h} in all; reference MSE floor subtracted: "
          + ", ".join(f"{r} {floor[r]:.3g}" for r in regions))
    print(f"{'sampler':14s} {'rng':10s} " + " ".join(f"{r + ' slope':>12s} {r + ' @' + str(spps[-1]):>12s}" for r in regions))
    rows = []
    for cfg in configs:
        out = [cfg[0], cfg[1]]
        line = f"{cfg[0]:14s} {cfg[1]:10s} "
        for r in regions:
            xs = [s for s in spps if (cfg[0], cfg[1], s) in acc]
            ys = [math.sqrt(max(acc[(cfg[0], cfg[1], s)][r][0] / acc[(cfg[0], cfg[1], s)][r][1] - floor[r], 1e-30))
                  for s in xs]
            sl = slope(xs, ys)
            line += f"{sl:12.3f} {ys[-1]:12.5f} "
            out += [f"{sl:.4f}", f"{ys[-1]:.6g}"]
        print(line)
        rows.append(out)
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(["sampler", "rng"] + [f"{r}_{k}" for r in regions for k in ("slope", f"rmse_{spps[-1]}")])
            wr.writerows(rows)


if __name__ == "__main__":
    main()
