#!/usr/bin/env python3
"""Loader scaling: time and peak memory of `render --list` (load + validate + BVH build) on
generated inputs of size N, 2N and 4N, for JSON (a flat array, nested objects, inline triangles)
and OBJ. Prints the medians and the ratios to size N of the time above a tiny scene's (process
start-up, ~0.3 s, is not the loader's): linear loaders give about 2 and 4.

Usage: python3 bench/renderer/bench_loader_scaling.py [--render build/bin/render] [--n 100000] [--repeat 5]
"""
import argparse
import os
import resource
import statistics
import subprocess
import tempfile
import time


def scene(extra):
    return ('{"camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]}, "materials": {"w": {"diffuse": 0.5}},\n'
            '"meshes": [{"material": "w", "vertices": [[-1,-1,0],[1,-1,0],[1,1,0]], "triangles": [[0,1,2]]}]'
            + extra + "}\n")


def gen_flat(n):
    return scene(', "comment": [' + ",".join("0" for _ in range(n)) + "]")


def gen_objects(n):
    return scene(', "comment": [' + ",".join('{"k": [1, {"a": 2}]}' for _ in range(n)) + "]")


def gen_inline(n):
    v = ",".join("[%d,0,0],[%d,1,0],[%d,0,1]" % (i, i, i) for i in range(n // 3))
    t = ",".join("[%d,%d,%d]" % (3 * i, 3 * i + 1, 3 * i + 2) for i in range(n // 3))
    return scene(', "spheres": [], "lights": [], "comment": "inline"').replace(
        '"triangles": [[0,1,2]]}]', '"triangles": [[0,1,2]]}, {"material": "w", "vertices": [%s], "triangles": [%s]}]' % (v, t))


def gen_obj(n):
    lines = ["v %d %d 0" % (i % 1000, i // 1000) for i in range(n)]
    lines += ["f %d %d %d" % (i, i + 1, i + 1001) for i in range(1, n - 1001, 2)]
    return "\n".join(lines) + "\n"


def run(render, path):
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    subprocess.run([render, "--list", path], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, before


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--render", default=os.path.join(os.path.dirname(__file__), "../../build/bin/render"))
    ap.add_argument("--n", type=int, default=300000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    cases = [("json-flat-array", gen_flat, ".json"), ("json-objects", gen_objects, ".json"),
             ("json-inline-mesh", gen_inline, ".json"), ("obj", gen_obj, ".obj")]
    print("uptime:", open("/proc/loadavg").read().split()[:3])
    with tempfile.TemporaryDirectory() as d:
        tiny = os.path.join(d, "tiny.json")
        with open(tiny, "w") as f:
            f.write(scene(""))
        t0 = statistics.median(run(a.render, tiny)[0] for _ in range(a.repeat))
        print("tiny scene: median %.3f s (subtracted below)" % t0)
        for name, gen, ext in cases:
            med = []
            for k in (1, 2, 4):
                p = os.path.join(d, "%s-%d%s" % (name, k, ext))
                with open(p, "w") as f:
                    f.write(gen(k * a.n))
                size = os.path.getsize(p)
                ts = [run(a.render, p)[0] for _ in range(a.repeat)]
                # Peak RSS of one more run alone, in a fresh process group accounting.
                rss = subprocess.run(["/usr/bin/time", "-f", "%M", a.render, "--list", p], check=True,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True).stderr.split()[-1]
                med.append(max(statistics.median(ts) - t0, 1e-6))
                print("%-18s %dN: %9d bytes, median %.3f s above the tiny scene, peak RSS %s KB" % (name, k, size, med[-1], rss))
            print("%-18s time ratios 2N/N = %.2f, 4N/N = %.2f" % (name, med[1] / med[0], med[2] / med[0]))


if __name__ == "__main__":
    main()
