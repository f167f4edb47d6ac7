#!/usr/bin/env python3
"""Big meshes: for displaced grids of 10^3 ... 10^7 triangles (gen_mesh.py), as OBJ and binary PLY,
the load (`render --list`: read, validate, BVH build) time, peak RSS in bytes per triangle above a
2-triangle model's, load speed in MB/s of file above that model's time, the render time per path
(the render's own Mpaths/s) against the triangle count, and the whole process against Embree's
`pathtracer` (embree-tools) on the same OBJ. Every process is pinned to one core (taskset -c CPU).
Plots the time per path and the bytes per triangle into --plot (matplotlib).

Usage: python3 bench/meshes/bench_meshes.py [--render build/bin/render] [--sizes 1e3,1e4,1e5,1e6,1e7]
       [--spp 4] [--size 128] [--depth 4] [--cpu 0] [--plot docs/figures/mesh_scaling.png] [--keep DIR]
"""
import argparse
import os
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


def render_cmd(a, path, out):
    return [a.render, path, "--spp", str(a.spp), "--width", str(a.size), "--height", str(a.size), "--max-depth",
            str(a.depth), "--threads", "1", "-o", out]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--render", default=os.path.join(HERE, "../../build/bin/render"))
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6,1e7")
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--depth", type=int, default=4)
    ap.add_argument("--cpu", type=int, default=0)
    ap.add_argument("--plot", default="")
    ap.add_argument("--keep", default="", help="folder for the generated meshes (default: a temporary one)")
    a = ap.parse_args()
    print("load average:", " ".join(open("/proc/loadavg").read().split()[:3]))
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
                tl, rl, _ = measure([a.render, "--list", path], a.cpu)
                tr, rr, err = measure(render_cmd(a, path, os.path.join(d, "out.exr")), a.cpu)
                mp = re.search(r"([0-9.]+) ([kM])paths/s", err)
                row = {"n": n, "ext": ext, "bytes": os.path.getsize(path), "load_s": tl, "load_rss": rl,
                       "render_s": tr, "render_rss": rr, "ns_per_path": (1e3 if mp.group(2) == "M" else 1e6) / float(mp.group(1))}
                z_t, z_r = zero[ext]
                row["b_per_tri"] = (rl - z_r) / n
                row["mb_per_s"] = row["bytes"] / 1e6 / max(tl - z_t, 1e-9)
                if ext == "obj" and pathtracer:
                    pt, prss, _ = measure([pathtracer, "-i", path, "--size", str(a.size), str(a.size), "--spp", str(a.spp),
                                           "--max-path-length", str(a.depth), "--ambientlight", "1", "1", "1",
                                           "--vp", "0", "2.2", "2.2", "--vi", "0", "0", "0", "--threads", "1",
                                           "-o", os.path.join(d, "pt.ppm")], a.cpu)
                    row["pathtracer_s"], row["pathtracer_rss"] = pt, prss
                rows.append(row)
                print("%9d %s %7.1f MB  load %7.2f s %8.1f MB/s  peak %7.1f MB %6.1f B/tri  render %7.2f s %8.0f ns/path%s" % (
                    n, ext, row["bytes"] / 1e6, tl, row["mb_per_s"], rl / 1e6, row["b_per_tri"], tr, row["ns_per_path"],
                    ("  pathtracer %7.2f s, peak %7.1f MB" % (row["pathtracer_s"], row["pathtracer_rss"] / 1e6)) if "pathtracer_s" in row else ""),
                    flush=True)
        if a.plot:
            plot(rows, a)
    finally:
        if not a.keep:
            shutil.rmtree(d, ignore_errors=True)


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
