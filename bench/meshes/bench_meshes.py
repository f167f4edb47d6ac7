#!/usr/bin/env python3
"""Big meshes: for displaced grids of 10^5 ... 10^7 triangles (gen_mesh.py), as OBJ and binary PLY:
the reader's speed in MB/s of file (bench_mesh_load: CPU time of the "reading" phase, which parses,
checks and builds the mesh), the Embree BVH build's CPU seconds on its own, peak RSS in bytes per
triangle above a 2-triangle model's (`render --list`: read, BVH build), the render time per path
(the render's own paths/s) against the triangle count, and the whole process (load + render)
against Embree's `pathtracer` (embree-tools) on the same OBJ as a ratio measured in the same run.
Every process is pinned to one core (taskset -c CPU); times are medians of --runs runs. Plots the
time per path and the bytes per triangle into --plot (matplotlib).

Usage: /usr/bin/python3 bench/meshes/bench_meshes.py [--build build] [--sizes 1e5,1e6,1e7] [--runs 3]
       [--spp 4] [--size 128] [--depth 4] [--cpu 0] [--plot docs/figures/mesh_scaling.png] [--keep DIR]
(/usr/bin/python3: Debian's python3-numpy for gen_mesh.py.)
"""
import argparse
import os
import statistics
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gen_mesh  # noqa: E402


def measure(cmd, cpu):
    """Wall time, peak RSS (bytes, GNU time's %M: a fork of this Python process would count its own
    pages in the child's maximum) and output of one process pinned to `cpu`."""
    with tempfile.NamedTemporaryFile("r") as rss:
        t0 = time.perf_counter()
        p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name, "taskset", "-c", str(cpu)] + cmd,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        t = time.perf_counter() - t0
        out = p.stdout.decode(errors="replace")
        if p.returncode != 0:
            raise SystemExit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), out[-2000:]))
        return t, int(rss.read().split()[-1]) * 1024, out


def median_of(a, fn):
    """Median of a.runs calls of fn() (each returning one number)."""
    return statistics.median(fn() for _ in range(a.runs))


def load_phases(a, path):
    """bench_mesh_load's fields (seconds, triangles, bytes) for one pinned run."""
    _, _, out = measure([a.load_bench, path], a.cpu)
    w = out.split()
    return {w[i]: float(w[i + 1]) for i in range(0, len(w) - 1, 2)}


def render_cmd(a, path, out):
    return [a.render, path, "--spp", str(a.spp), "--width", str(a.size), "--height", str(a.size), "--max-depth",
            str(a.depth), "--threads", "1", "-o", out]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(HERE, "../../build"))
    ap.add_argument("--sizes", default="1e5,1e6,1e7")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--depth", type=int, default=4)
    ap.add_argument("--cpu", type=int, default=0)
    ap.add_argument("--plot", default="")
    ap.add_argument("--keep", default="", help="folder for the generated meshes (default: a temporary one)")
    a = ap.parse_args()
    a.render = os.path.join(a.build, "bin/render")
    a.load_bench = os.path.join(a.build, "bin/bench_mesh_load")
    print("load average:", " ".join(open("/proc/loadavg").read().split()[:3]), flush=True)
    d = a.keep or tempfile.mkdtemp()
    os.makedirs(d, exist_ok=True)
    pathtracer = shutil.which("pathtracer")
    try:
        base = os.path.join(d, "base")
        v, f = gen_mesh.grid(2)
        gen_mesh.write_obj(base + ".obj", v, f)
        gen_mesh.write_ply(base + ".ply", v, f)
        zero = {}
        for ext in ("obj", "ply"):
            tl, rl, _ = measure([a.render, "--list", base + "." + ext], a.cpu)
            zero[ext] = (tl, rl)
        rows = []
        for s in a.sizes.split(","):
            n = int(float(s))
            stem = os.path.join(d, "grid%d" % n)
            if not os.path.exists(stem + ".ply"):
                v, f = gen_mesh.grid(n)
                gen_mesh.write_obj(stem + ".obj", v, f)
                gen_mesh.write_ply(stem + ".ply", v, f)
            for ext in ("obj", "ply"):
                path = stem + "." + ext
                rows.append(measure_mesh(a, n, ext, path, zero[ext], pathtracer, d))
        print("load average:", " ".join(open("/proc/loadavg").read().split()[:3]), flush=True)
        if a.plot:
            plot(rows, a)
    finally:
        if not a.keep:
            shutil.rmtree(d, ignore_errors=True)


def measure_mesh(a, n, ext, path, zero, pathtracer, d):
    """One row of the table: reader MB/s, BVH s, B/triangle, ns/path, whole process vs pathtracer."""
    ph = [load_phases(a, path) for _ in range(a.runs)]
    read_cpu = statistics.median(p["read_cpu"] for p in ph)
    bvh_cpu = statistics.median(p["bvh_cpu"] for p in ph)
    _, rl, _ = measure([a.render, "--list", path], a.cpu)
    row = {"n": n, "ext": ext, "bytes": os.path.getsize(path), "read_cpu": read_cpu, "bvh_cpu": bvh_cpu,
           "b_per_tri": (rl - zero[1]) / n, "rss": rl}
    row["mb_per_s"] = row["bytes"] / 1e6 / max(read_cpu, 1e-9)
    renders = []
    for _ in range(a.runs):
        tr, _, err = measure(render_cmd(a, path, os.path.join(d, "out.exr")), a.cpu)
        mp = re.search(r"([0-9.]+) ([kM])paths/s", err)
        renders.append((tr, (1e3 if mp.group(2) == "M" else 1e6) / float(mp.group(1))))
    row["render_s"] = statistics.median(r[0] for r in renders)
    row["ns_per_path"] = statistics.median(r[1] for r in renders)
    line = "%9d %s %7.1f MB  read %6.3f s CPU %7.1f MB/s  BVH %6.3f s CPU  peak %7.1f MB %5.1f B/tri  ns/path %6.0f  render %7.2f s" % (
        n, ext, row["bytes"] / 1e6, read_cpu, row["mb_per_s"], bvh_cpu, rl / 1e6, row["b_per_tri"], row["ns_per_path"],
        row["render_s"])
    if ext == "obj" and pathtracer:
        pt = [measure([pathtracer, "-i", path, "--size", str(a.size), str(a.size), "--spp", str(a.spp),
                       "--max-path-length", str(a.depth), "--ambientlight", "1", "1", "1", "--vp", "0", "2.2", "2.2",
                       "--vi", "0", "0", "0", "--threads", "1", "-o", os.path.join(d, "pt.ppm")], a.cpu) for _ in range(a.runs)]
        row["pathtracer_s"] = statistics.median(p[0] for p in pt)
        row["pathtracer_rss"] = statistics.median(p[1] for p in pt)
        line += "  pathtracer %7.2f s (peak %6.1f MB), ratio %.2fx" % (
            row["pathtracer_s"], row["pathtracer_rss"] / 1e6, row["pathtracer_s"] / row["render_s"])
    print(line, flush=True)
    return row


def plot(rows, a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for ext, mk in (("obj", "o-"), ("ply", "s--")):
        r = [x for x in rows if x["ext"] == ext]
        ax[0].semilogx([x["n"] for x in r], [x["ns_per_path"] for x in r], mk, label=ext.upper())
        ax[1].semilogx([x["n"] for x in r], [x["b_per_tri"] for x in r], mk, label=ext.upper())
    ax[0].set_xlabel("triangles")
    ax[0].set_ylabel("render time per path (ns, one core)")
    ax[0].set_title("%dx%d, %d spp, max depth %d" % (a.size, a.size, a.spp, a.depth))
    ax[1].axhline(80, color="grey", lw=0.8, ls=":")
    ax[1].set_xlabel("triangles")
    ax[1].set_ylabel("peak RSS above a 2-triangle model (B/triangle)")
    for x in ax:
        x.grid(True, which="both", alpha=0.3)
        x.legend()
    fig.tight_layout()
    fig.savefig(a.plot, dpi=110)
    print("wrote", a.plot)


if __name__ == "__main__":
    main()
