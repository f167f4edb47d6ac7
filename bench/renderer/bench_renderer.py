#!/usr/bin/env python3
"""Renderer benchmarks, each measured against its baseline in the same run (medians of --reps,
runs interleaved so that load changes on a shared machine hit both sides).

1. paths/s of `render` vs Embree's own `pathtracer` (Debian embree-tools) on Embree's Cornell box
   (cornell_box.obj + the point light and camera of cornell_box.ecs, loaded by both), same
   resolution, samples per pixel and maximum path length (Embree's --max-path-length counts
   scattering events like our --max-depth: 1 = direct light), so the same number of paths
   (W x H x spp), cosine sampler, pcg32, the independent path sampler (the figures stay comparable
   with their history), mis; both use every core. Three figures:
   a. render phase, wall clock: our render() time (sph:renderSeconds) vs Embree's own frame time
      (`--benchmark 1 1 --legacy`: one warm-up frame, then one timed frame of spp samples/pixel);
   b. whole process, CPU seconds (user + sys of the child, all threads): start-up, scene load, BVH,
      render, image output, for both (`render -o x.exr` vs `pathtracer -o x.ppm`);
   c. our render phase in CPU seconds (sph:renderCpuSeconds) vs Embree's whole process in CPU
      seconds (its start-up and BVH build are ~0.02 s, so this is the render phase of both).
   Target: ratio >= 1.0.
2. paths/s of --effects=auto vs --effects=all (render phase, CPU seconds, read from the EXR) on the
   opaque Cornell box and on the glass-sphere scene, with the default generator (mt19937) and with
   pcg32. Target: >= 1.1x on the opaque box, no loss on glass. By default one render
   thread and 256 spp (--effects-threads, --effects-spp): the ratio is a per-path cost, and on a
   2-vCPU machine two-thread timings of these sub-second renders scattered by +-10 % between
   runs (one-thread medians by ~1 %).

Usage: bench/renderer/bench_renderer.py [--build build] [--reps 5] [--spp 64] [--size 128] [--depth 8]
                                        [--effects-spp 256] [--effects-threads 1]
"""
import argparse, os, re, resource, shutil, statistics, struct, subprocess, sys, tempfile, time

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


def run(cmd):
    """Runs cmd; returns (wall seconds, CPU seconds of the child = user + sys, stdout)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, status, ru = os.wait4(p.pid, 0)
    dt = time.perf_counter() - t0
    out, err = p.stdout.read(), p.stderr.read()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{out}{err}")
    return dt, ru.ru_utime + ru.ru_stime, out


def exr_strings(path):
    """String attributes of an OpenEXR header (the sph:* metadata written by render)."""
    with open(path, "rb") as f:
        data = f.read(1 << 16)
    if data[:4] != b"\x76\x2f\x31\x01":
        sys.exit(f"{path}: not an OpenEXR file")
    pos, attrs = 8, {}
    while data[pos] != 0:
        name_end = data.index(b"\0", pos)
        type_end = data.index(b"\0", name_end + 1)
        name, typ = data[pos:name_end].decode(), data[name_end + 1:type_end].decode()
        (size,) = struct.unpack_from("<i", data, type_end + 1)
        value = data[type_end + 5:type_end + 5 + size]
        if typ == "string":
            attrs[name] = value.decode(errors="replace")
        pos = type_end + 5 + size
    return attrs


def embree_frame_seconds(stdout):
    # legacy benchmark: "frame [  1 -   1]: min = X fps, avg = Y fps, ..." for the timed frame(s)
    m = re.search(r"BENCHMARK_RENDER_AVG ([0-9.eE+-]+)", stdout)
    if not m:
        sys.exit("no BENCHMARK_RENDER_AVG in Embree's output:\n" + stdout)
    return 1.0 / float(m.group(1))


def med(x):
    return statistics.median(x)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--depth", type=int, default=8)
    ap.add_argument("--effects-spp", type=int, default=256)
    ap.add_argument("--effects-threads", type=int, default=1, help="0 = all cores")
    ap.add_argument("--skip-embree", action="store_true")
    ap.add_argument("--skip-effects", action="store_true")
    a = ap.parse_args()
    render = os.path.join(a.build, "bin", "render")
    if not os.access(render, os.X_OK):
        sys.exit(f"no render executable at {render} (build the `render` target)")
    tmp = tempfile.mkdtemp(prefix="sph-bench-")
    n = a.size * a.size * a.spp
    load = os.getloadavg()
    print(f"# {a.size}x{a.size}, {a.spp} spp, depth {a.depth}, {a.reps} reps, medians; {os.cpu_count()} cores; "
          f"load average at start {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")

    pt = find_pathtracer()
    models = find_model_dir()
    if a.skip_embree:
        pass
    elif pt is None:
        print("embree pathtracer not found (apt-get install embree-tools): comparison skipped")
    else:
        ecs = os.path.join(models, "cornell_box.ecs")
        ours_exr = os.path.join(tmp, "ours.exr")
        ours_cmd = [render, os.path.join(HERE, "embree-cornell-pointlight.json"), "--sampler=cosine", "--rng=pcg32", "--path-sampler=independent",
                    f"--spp={a.spp}", f"--width={a.size}", f"--height={a.size}", f"--max-depth={a.depth}",
                    "--integrator=mis", "-o", ours_exr]
        emb_common = [pt, "-c", ecs, "--size", str(a.size), str(a.size), "--spp", str(a.spp),
                      "--max-path-length", str(a.depth)]
        emb_file = emb_common + ["-o", os.path.join(tmp, "embree.ppm")]
        emb_bench = emb_common + ["--benchmark", "1", "1", "--legacy"]
        r = {k: [] for k in ("o_wall", "o_cpu", "o_rwall", "o_rcpu", "e_wall", "e_cpu", "e_frame")}
        for _ in range(a.reps):  # interleaved
            w, c, _ = run(ours_cmd)
            md = exr_strings(ours_exr)
            r["o_wall"].append(w), r["o_cpu"].append(c)
            r["o_rwall"].append(float(md["sph:renderSeconds"])), r["o_rcpu"].append(float(md["sph:renderCpuSeconds"]))
            w, c, _ = run(emb_file)
            r["e_wall"].append(w), r["e_cpu"].append(c)
            _, _, out = run(emb_bench)
            r["e_frame"].append(embree_frame_seconds(out))
        m = {k: med(v) for k, v in r.items()}
        print("cornell (embree model, point light), paths/s (ratio = render / embree, target >= 1.0):")
        print(f"  a. render phase, wall:       render {n / m['o_rwall']:,.0f}, embree {n / m['e_frame']:,.0f}, "
              f"ratio {m['e_frame'] / m['o_rwall']:.3f}")
        print(f"  b. whole process, CPU s:     render {n / m['o_cpu']:,.0f}, embree {n / m['e_cpu']:,.0f}, "
              f"ratio {m['e_cpu'] / m['o_cpu']:.3f}")
        print(f"  c. render phase CPU s vs embree process CPU s: render {n / m['o_rcpu']:,.0f}, embree "
              f"{n / m['e_cpu']:,.0f}, ratio {m['e_cpu'] / m['o_rcpu']:.3f}")
        print(f"  (whole process, wall: render {n / m['o_wall']:,.0f}, embree {n / m['e_wall']:,.0f}, "
              f"ratio {m['e_wall'] / m['o_wall']:.3f})")
        for k, v in r.items():
            print(f"  {k} s: {' '.join('%.3f' % t for t in v)}")

    if not a.skip_effects:
        nfx = a.size * a.size * a.effects_spp
        print(f"auto vs all: {a.size}x{a.size}, {a.effects_spp} spp, depth {a.depth}, "
              f"{a.effects_threads or os.cpu_count()} render thread(s), {a.reps} reps, medians "
              "(ratio = auto / all, target >= 1.1 on the opaque box, >= 1.0 on glass):")
        for rng in ("mt19937", "pcg32"):
            for scene in ("cornell-box/cornell-box.json", "glass-sphere/glass-sphere.json"):
                res = {"auto": [], "all": []}
                wall = {"auto": [], "all": []}
                for _ in range(a.reps):
                    for mode in ("auto", "all"):
                        exr = os.path.join(tmp, "fx.exr")
                        run([render, os.path.join(ROOT, "scenes", scene), f"--effects={mode}", f"--rng={rng}", "--path-sampler=independent",
                             f"--spp={a.effects_spp}", f"--width={a.size}", f"--height={a.size}", f"--max-depth={a.depth}",
                             f"--threads={a.effects_threads}", "-o", exr])
                        md = exr_strings(exr)
                        res[mode].append(float(md["sph:renderCpuSeconds"]))
                        wall[mode].append(float(md["sph:renderSeconds"]))
                ca, cl = med(res["auto"]), med(res["all"])
                wa, wl = med(wall["auto"]), med(wall["all"])
                print(f"{scene} ({rng}): render-phase CPU: auto {nfx / ca:,.0f} paths/s, all {nfx / cl:,.0f} paths/s, "
                      f"auto/all {cl / ca:.3f} (wall: {wl / wa:.3f})")
                print(f"  cpu s auto {' '.join('%.3f' % t for t in res['auto'])}; all {' '.join('%.3f' % t for t in res['all'])}")
    load = os.getloadavg()
    print(f"# load average at end {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
