#!/usr/bin/env python3
"""Instancing memory: peak RSS and time of `render` on a scene of one mesh of T triangles and on
the same mesh as a prototype placed by I instances (JSON `prototypes` + `instances`), measured in
the same run. Prints both, their ratio and the bytes per instance ((instanced - one mesh) / I).

Usage: python3 bench/renderer/bench_instances.py [--render build/bin/render] [--triangles 10000]
       [--instances 10000] [--spp 4] [--size 128]
"""
import argparse
import json
import math
import os
import subprocess
import tempfile
import time


def grid_obj(path, tris):
    """A displaced grid of about `tris` triangles in [-0.5, 0.5]^2 x [0, 0.2]."""
    nx = max(1, int(math.sqrt(tris / 2)))
    ny = max(1, tris // (2 * nx))
    with open(path, "w") as f:
        for j in range(ny + 1):
            for i in range(nx + 1):
                x, z = i / nx - 0.5, j / ny - 0.5
                f.write("v %.6f %.6f %.6f\n" % (x, 0.1 + 0.1 * math.sin(9 * x) * math.cos(7 * z), z))
        for j in range(ny):
            for i in range(nx):
                a = j * (nx + 1) + i + 1
                f.write("f %d %d %d\nf %d %d %d\n" % (a, a + nx + 1, a + 1, a + 1, a + nx + 1, a + nx + 2))
    return 2 * nx * ny


def scene(mesh_file, instances):
    side = max(1, int(math.ceil(math.sqrt(instances))))
    s = {"image": {"width": 64, "height": 64},
         "camera": {"position": [0, side * 0.8, side * 1.2], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 50},
         "materials": {"w": {"diffuse": 0.6}},
         "lights": [{"type": "environment", "radiance": [1, 1, 1]}]}
    if instances == 0:
        s["meshes"] = [{"file": mesh_file, "material": "w"}]
    else:
        s["prototypes"] = {"tile": {"meshes": [{"file": mesh_file, "material": "w"}]}}
        s["instances"] = [{"prototype": "tile", "translate": [k % side - side / 2, 0, k // side - side / 2],
                           "rotate": [(37 * k) % 360, 0, 1, 0]} for k in range(instances)]
    return json.dumps(s)


def measure(cmd):
    """Wall time and peak RSS (bytes, GNU time's %M: a fork of this Python process would count its
    own pages in the child's maximum) of one process."""
    with tempfile.NamedTemporaryFile("r") as rss:
        t0 = time.perf_counter()
        subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss.name] + cmd, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        return time.perf_counter() - t0, int(rss.read().split()[-1]) * 1024


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--render", default=os.path.join(os.path.dirname(__file__), "../../build/bin/render"))
    ap.add_argument("--triangles", type=int, default=10000)
    ap.add_argument("--instances", type=int, default=10000)
    ap.add_argument("--spp", type=int, default=4)
    ap.add_argument("--size", type=int, default=128)
    a = ap.parse_args()
    print("load average:", " ".join(open("/proc/loadavg").read().split()[:3]))
    with tempfile.TemporaryDirectory() as d:
        tris = grid_obj(os.path.join(d, "tile.obj"), a.triangles)
        rows = []
        for name, n in (("one mesh", 0), ("instanced", a.instances)):
            path = os.path.join(d, name.replace(" ", "-") + ".json")
            with open(path, "w") as f:
                f.write(scene("tile.obj", n))
            tl, rl = measure([a.render, "--list", path])
            tr, rr = measure([a.render, path, "--spp", str(a.spp), "--width", str(a.size), "--height", str(a.size),
                              "-o", os.path.join(d, "out.exr")])
            rows.append((name, n, tl, rl, tr, rr))
        print("mesh: %d triangles; instanced scene: %d instances (%d triangles placed)" % (tris, a.instances, tris * a.instances))
        print("%-10s %10s %10s %14s %10s %14s" % ("scene", "instances", "load s", "load peak RSS", "render s", "render peak RSS"))
        for name, n, tl, rl, tr, rr in rows:
            print("%-10s %10d %10.2f %14d %10.2f %14d" % (name, n, tl, rl, tr, rr))
        (_, _, _, rl0, _, rr0), (_, n, _, rl1, _, rr1) = rows
        print("peak RSS ratio instanced / one mesh: load %.3f, render %.3f" % (rl1 / rl0, rr1 / rr0))
        print("bytes per instance: load %.0f, render %.0f" % ((rl1 - rl0) / n, (rr1 - rr0) / n))


if __name__ == "__main__":
    main()
