#!/usr/bin/env python3
"""Light selection with many lights: relative MSE at a fixed spp and time per path of render's
--light-selection uniform / power / bvh on the many-lights scene (many_lights.py) for several
light counts L, all in one run.

For every L: the scene; the mask of the pixels that see an emitter (render --integrator bsdf
--max-depth 0, any non-zero value, dilated by one pixel); a reference (--light-selection bvh at
--ref-spp, its own seed); then --seeds renders of each selection at --spp, interleaved (one seed of
every selection, then the next seed) so that load changes on a shared machine hit all of them.
Relative MSE = mean over the unmasked pixels and channels of (x - ref)^2 / (ref^2 + 0.01) (the
project's relMse, image/metrics.h). Time per path = render-phase CPU seconds (all threads) /
paths, and wall seconds / paths, from the EXR metadata. Figures are medians over the seeds.
Everything else is render's default (sobol-owen path sampler, solid-angle light sampling near
lights, cosine x pcg32, max depth 8).

Writes OUT.csv and, with matplotlib, OUT.png (relative MSE and time per path against L).

Usage: bench/lights/bench_many_lights.py [--build build] [--lights 1,16,256,4096] [--spp 16]
                                         [--seeds 3] [--ref-spp 4096] [--threads 0]
                                         [--out docs/figures/many-lights]
"""
import argparse, csv, os, re, statistics, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "bench", "renderer"))
from many_lights import scene as many_lights_scene  # noqa: E402
from bench_cycles import read_exr  # noqa: E402

SELECTIONS = ["uniform", "power", "bvh"]


def render(exe, scene, out, *args):
    cmd = [exe, scene, "-o", out, *args]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    w, h, ch, attrs = read_exr(out)
    pix = [(ch["R"][i], ch["G"][i], ch["B"][i]) for i in range(w * h)]
    md = {k[4:]: v for k, v in attrs.items() if k.startswith("sph:")}
    return w, h, pix, md


def emitter_mask(w, h, pix):
    seen = [any(c != 0 for c in p) for p in pix]
    out = list(seen)
    for y in range(h):
        for x in range(w):
            if seen[y * w + x]:
                for dy in (-1, 0, 1):
                    for dx in (-1, 0, 1):
                        if 0 <= x + dx < w and 0 <= y + dy < h:
                            out[(y + dy) * w + x + dx] = True
    return out


def rel_mse(pix, ref, mask):
    s, n = 0.0, 0
    for p, r, m in zip(pix, ref, mask):
        if m:
            continue
        for c in range(3):
            s += (p[c] - r[c]) ** 2 / (r[c] ** 2 + 0.01)
            n += 1
    return s / n, n // 3


def plot(rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not found: no plot (the CSV is written)")
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for sel, style in zip(SELECTIONS, ("s--", "o-", "^-")):
        r = [x for x in rows if x["selection"] == sel]
        a1.loglog([x["lights"] for x in r], [x["rel_mse"] for x in r], style, label=sel)
        a2.semilogx([x["lights"] for x in r], [x["cpu_us_per_path"] for x in r], style, label=sel)
    a1.set_xlabel("lights L"), a1.set_ylabel("relative MSE (pixels not seeing an emitter)")
    a2.set_xlabel("lights L"), a2.set_ylabel("CPU µs per path")
    spp = rows[0]["spp"]
    a1.set_title(f"{spp} spp"), a2.set_title("render-phase CPU time / paths")
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
        a.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--lights", default="1,16,256,4096")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "figures", "many-lights"))
    a = ap.parse_args()
    exe = os.path.join(a.build, "bin", "render")
    with open("/proc/loadavg") as f:
        load0 = " ".join(f.read().split()[:3])
    print(f"many lights, 64x48, {a.spp} spp, {a.seeds} seeds, reference bvh {a.ref_spp} spp; "
          f"threads {a.threads or 'all'}; load average at start {load0}")
    rows = []
    import json
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "x.exr")
        for L in [int(x) for x in a.lights.split(",")]:
            sc = os.path.join(tmp, f"many-{L}.json")
            with open(sc, "w") as f:
                json.dump(many_lights_scene(L), f)
            common = ["--threads", str(a.threads)]
            w, h, pix, _ = render(exe, sc, out, "--integrator", "bsdf", "--max-depth", "0", "--spp", "16", *common)
            mask = emitter_mask(w, h, pix)
            _, _, ref, _ = render(exe, sc, out, "--light-selection", "bvh", "--spp", str(a.ref_spp), "--seed", "1000",
                                  *common)
            res = {s: {"rel": [], "cpu": [], "wall": []} for s in SELECTIONS}
            for seed in range(1, a.seeds + 1):
                for sel in SELECTIONS:
                    _, _, img, md = render(exe, sc, out, "--light-selection", sel, "--spp", str(a.spp), "--seed",
                                           str(seed), *common)
                    rel, npix = rel_mse(img, ref, mask)
                    paths = float(md["paths"])
                    res[sel]["rel"].append(rel)
                    res[sel]["cpu"].append(1e6 * float(md["renderCpuSeconds"]) / paths)
                    res[sel]["wall"].append(1e6 * float(md["renderSeconds"]) / paths)
            med = statistics.median
            for sel in SELECTIONS:
                r = res[sel]
                rows.append({"lights": L, "selection": sel, "spp": a.spp, "pixels": npix, "rel_mse": med(r["rel"]),
                             "cpu_us_per_path": med(r["cpu"]), "wall_us_per_path": med(r["wall"])})
            p, b = rows[-2], rows[-1]
            print(f"\nL = {L} ({npix} of {w * h} pixels do not see an emitter)")
            print(f"{'selection':10s} {'rel MSE':>11s} {'CPU us/path':>12s} {'wall us/path':>13s}")
            for row in rows[-3:]:
                print(f"{row['selection']:10s} {row['rel_mse']:11.4g} {row['cpu_us_per_path']:12.3f} "
                      f"{row['wall_us_per_path']:13.3f}")
            print(f"power / bvh: MSE {p['rel_mse'] / b['rel_mse']:.2f}x; bvh / power time per path: CPU "
                  f"{b['cpu_us_per_path'] / p['cpu_us_per_path']:.2f}x, wall {b['wall_us_per_path'] / p['wall_us_per_path']:.2f}x")
    with open("/proc/loadavg") as f:
        print(f"\nload average at end {' '.join(f.read().split()[:3])}")
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out + ".csv", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        wr.writeheader()
        wr.writerows(rows)
    print(f"wrote {a.out}.csv")
    plot(rows, a.out + ".png")


if __name__ == "__main__":
    main()
