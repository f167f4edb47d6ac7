#!/usr/bin/env python3
"""Error per second of the path samplers and light sampling strategies on the Cornell box: RMSE
against the bundled high-sample reference (`render --reference`), render-phase seconds (wall and
CPU, from the EXR metadata), and efficiency 1 / (MSE * seconds), each configuration against the
baseline (independent path sampler, area light sampling) measured in the same run. Runs are
interleaved (one seed of every configuration, then the next seed) so load changes on a shared
machine hit every configuration; figures are medians over the seeds.

Usage: bench/renderer/bench_path_sampler.py [--build build] [--seeds 3] [--spp 64,256]
                                            [--sampler cosine] [--rng mt19937] [--threads 0]
                                            [--configs 0,1,2,3,4,5]   (indices into CONFIGS; 0 always runs)
"""
import argparse, os, re, statistics, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from bench_renderer import exr_strings, run  # noqa: E402

CONFIGS = [  # (path sampler, light sampling, diffuse points); the first is the baseline
    ("independent", "area", "generator"),
    ("sobol-owen", "area", "generator"),
    ("zsobol", "area", "generator"),
    ("independent", "solid-angle", "generator"),
    ("sobol-owen", "solid-angle", "generator"),
    ("sobol-owen", "area", "path-sampler"),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--spp", default="64,256")
    ap.add_argument("--sampler", default="cosine")
    ap.add_argument("--rng", default="mt19937")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--configs", default=",".join(str(i) for i in range(len(CONFIGS))))
    a = ap.parse_args()
    configs = [CONFIGS[0]] + [CONFIGS[int(i)] for i in a.configs.split(",") if int(i) != 0]
    render = os.path.join(a.build, "bin", "render")
    scene = os.path.join(ROOT, "scenes", "cornell-box", "cornell-box.json")
    ref = os.path.join(ROOT, "scenes", "cornell-box", "reference.exr")
    with open("/proc/loadavg") as f:
        load0 = f.read().split()[:3]
    print(f"Cornell box 128x128, depth 8, mis, {a.sampler}/{a.rng}, {a.seeds} seeds, threads {a.threads or 'all'}; "
          f"load average at start {' '.join(load0)}")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "x.exr")
        for spp in [int(s) for s in a.spp.split(",")]:
            res = {c: {"mse": [], "wall": [], "cpu": [], "eff_wall": [], "eff_cpu": []} for c in configs}
            for seed in range(1, a.seeds + 1):
                for c in configs:
                    cmd = [render, scene, "--spp", str(spp), "--seed", str(seed), "--sampler", a.sampler, "--rng", a.rng,
                           "--threads", str(a.threads), "--path-sampler", c[0], "--light-sampling", c[1],
                           "--diffuse-points", c[2], "--reference", ref, "-o", out]
                    _, _, stdout = run(cmd)
                    m = re.search(r"RMSE vs .*: ([0-9.eE+-]+)", stdout)
                    if not m:
                        sys.exit("no RMSE line in:\n" + stdout)
                    mse = float(m.group(1)) ** 2
                    md = exr_strings(out)
                    wall, cpu = float(md["sph:renderSeconds"]), float(md["sph:renderCpuSeconds"])
                    r = res[c]
                    r["mse"].append(mse), r["wall"].append(wall), r["cpu"].append(cpu)
                    r["eff_wall"].append(1 / (mse * wall)), r["eff_cpu"].append(1 / (mse * cpu))
            base = res[CONFIGS[0]]
            med = statistics.median
            print(f"\n{spp} spp")
            print(f"{'path sampler':12s} {'lights':12s} {'diffuse pts':12s} {'RMSE':>9s} {'wall s':>7s} {'CPU s':>7s} "
                  f"{'MSE ratio':>9s} {'eff/wall':>9s} {'eff/CPU':>8s}")
            for c in configs:
                r = res[c]
                print(f"{c[0]:12s} {c[1]:12s} {c[2]:12s} {med(r['mse']) ** 0.5:9.5f} {med(r['wall']):7.3f} {med(r['cpu']):7.3f} "
                      f"{med(base['mse']) / med(r['mse']):9.2f} {med(r['eff_wall']) / med(base['eff_wall']):9.2f} "
                      f"{med(r['eff_cpu']) / med(base['eff_cpu']):8.2f}")
    with open("/proc/loadavg") as f:
        print(f"\nload average at end {' '.join(f.read().split()[:3])}")
    print("MSE ratio: baseline MSE / MSE; eff: 1 / (MSE * render seconds), relative to the baseline (medians over seeds)")


if __name__ == "__main__":
    main()
