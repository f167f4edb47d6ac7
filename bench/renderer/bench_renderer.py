#!/usr/bin/env python3
"""Renderer benchmarks, each measured against its baseline in the same run (medians of --reps):

1. paths/s of `render` vs Embree's own `pathtracer` (Debian embree-tools) on Embree's Cornell box
   (cornell_box.obj + the point light and camera of cornell_box.ecs), same resolution, samples per
   pixel and path depth, cosine sampler. Both are timed as whole processes (wall clock), so start-up
   and BVH build count for both; spp is high enough that they are small. Target: ratio >= 1.0.
2. paths/s of --effects=auto vs --effects=all (renderer-reported render time) on the opaque Cornell
   box and on the glass-sphere scene. Target: >= 1.1x on the opaque box, no loss on glass.

Usage: bench/renderer/bench_renderer.py [--build build] [--reps 5] [--spp 64] [--size 128]
"""
import argparse, os, re, shutil, statistics, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def find_pathtracer():
    p = shutil.which("pathtracer")
    if p:
        return p
    try:  # dpkg -L embree-tools lists /usr/bin/pathtracer
        out = subprocess.run(["dpkg", "-L", "embree-tools"], capture_output=True, text=True).stdout
        for line in out.split():
            if line.endswith("/pathtracer"):
                return line
    except OSError:
        pass
    return None


def find_model_dir():
    try:
        out = subprocess.run(["dpkg", "-L", "embree-tools"], capture_output=True, text=True).stdout.split()
        out += subprocess.run(["dpkg", "-L", "libembree-dev"], capture_output=True, text=True).stdout.split()
    except OSError:
        out = []
    for line in out:
        if line.endswith("/cornell_box.ecs"):
            return os.path.dirname(line)
    return "/usr/share/doc/embree3/models"


def wall(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}{r.stderr}")
    return dt, r.stdout


def reported_paths_per_s(stdout):
    # summary: "... %.3f s, <n> [k|M]paths/s ..."; recompute from paths and seconds for precision
    m = re.search(r", ([0-9.]+) s, ([0-9.]+) ([kMG]?)paths/s", stdout)
    if not m:
        sys.exit("no summary line in:\n" + stdout)
    scale = {"": 1, "k": 1e3, "M": 1e6, "G": 1e9}[m.group(3)]
    return float(m.group(2)) * scale


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--depth", type=int, default=8)
    a = ap.parse_args()
    render = os.path.join(a.build, "bin", "render")
    if not os.access(render, os.X_OK):
        sys.exit(f"no render executable at {render} (build the `render` target)")
    tmp = tempfile.mkdtemp(prefix="sph-bench-")
    n = a.size * a.size * a.spp
    print(f"# {a.size}x{a.size}, {a.spp} spp, depth {a.depth}, {a.reps} reps, medians; {os.cpu_count()} cores")

    pt = find_pathtracer()
    models = find_model_dir()
    if pt is None:
        print("embree pathtracer not found (apt-get install embree-tools): comparison skipped")
    else:
        ecs = os.path.join(models, "cornell_box.ecs")
        ours_cmd = [render, os.path.join(HERE, "embree-cornell-pointlight.json"), "--sampler=cosine", "--rng=pcg32",
                    f"--spp={a.spp}", f"--width={a.size}", f"--height={a.size}", f"--max-depth={a.depth}",
                    "--integrator=mis", "-o", os.path.join(tmp, "ours.exr")]
        emb_cmd = [pt, "-c", ecs, "--size", str(a.size), str(a.size), "--spp", str(a.spp),
                   "--max-path-length", str(a.depth), "-o", os.path.join(tmp, "embree.ppm")]
        ours, emb = [], []
        for _ in range(a.reps):  # interleaved so load changes hit both
            ours.append(wall(ours_cmd)[0])
            emb.append(wall(emb_cmd)[0])
        po, pe = n / statistics.median(ours), n / statistics.median(emb)
        print(f"cornell (embree model, point light): render {po:,.0f} paths/s, embree pathtracer {pe:,.0f} paths/s, "
              f"ratio {po / pe:.3f} (target >= 1.0)")
        print(f"  render wall s {['%.3f' % t for t in ours]}; embree wall s {['%.3f' % t for t in emb]}")

    for scene in ("cornell-box/cornell-box.json", "glass-sphere/glass-sphere.json"):
        res = {"auto": [], "all": []}
        for _ in range(a.reps):
            for mode in ("auto", "all"):
                _, out = wall([render, os.path.join(ROOT, "scenes", scene), f"--effects={mode}", f"--spp={a.spp}",
                               f"--width={a.size}", f"--height={a.size}", f"--max-depth={a.depth}",
                               "-o", os.path.join(tmp, "fx.exr")])
                res[mode].append(reported_paths_per_s(out))
        pa, pl = statistics.median(res["auto"]), statistics.median(res["all"])
        print(f"{scene}: auto {pa:,.0f} paths/s, all {pl:,.0f} paths/s, auto/all {pa / pl:.3f}")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
