#!/usr/bin/env python3
"""Textures cost nothing where there are none: the render phase of untextured bundled scenes with
the current `render` against a baseline build of `render` from before textures were bindable
(e.g. a worktree of that commit), in the same run, runs interleaved (one repetition of every
scene with both binaries, then the next) so that load changes on a shared machine hit both sides.
The figure is the median over --reps of the render phase in CPU seconds (sph:renderCpuSeconds of
the EXR, one render thread), and the ratio test / baseline per scene (1.00: as fast as before).

Usage: bench/renderer/bench_textures.py --base BASE/bin/render [--test build/bin/render] [--reps 5]
                                        [--spp 64] [--threads 1]
"""
import argparse, os, statistics, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from bench_renderer import exr_strings  # noqa: E402

SCENES = ["scenes/cornell-box/cornell-box.json", "scenes/glossy/glossy.json", "scenes/env-sky/env-sky-latlong.json",
          "scenes/glass-sphere/glass-sphere.json"]


def cpu_seconds(binary, scene, args, out):
    cmd = [binary, os.path.join(ROOT, scene), "-o", out] + args
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{r.stderr}")
    return float(exr_strings(out)["sph:renderCpuSeconds"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--base", required=True, help="render binary built before textures")
    ap.add_argument("--test", default=os.path.join(ROOT, "build", "bin", "render"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    args = ["--spp", str(a.spp), "--threads", str(a.threads), "--seed", "1"]
    times = {(s, b): [] for s in SCENES for b in ("base", "test")}
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "x.exr")
        for _ in range(a.reps):
            for s in SCENES:
                for b, binary in (("base", a.base), ("test", a.test)):
                    times[(s, b)].append(cpu_seconds(binary, s, args, out))
        print(f"render phase, CPU seconds, median of {a.reps}, {a.spp} spp, {a.threads} thread(s)")
        print(f"{'scene':44s} {'baseline':>9s} {'current':>9s} {'ratio':>6s}")
        for s in SCENES:
            base, test = statistics.median(times[(s, 'base')]), statistics.median(times[(s, 'test')])
            print(f"{s:44s} {base:9.3f} {test:9.3f} {test / base:6.3f}")


if __name__ == "__main__":
    main()
