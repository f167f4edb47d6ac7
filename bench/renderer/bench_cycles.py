#!/usr/bin/env python3
"""Error per second of `render` against Blender's Cycles on the same scene (by default the Cornell
box), both measured against one high-sample reference in the same run. Not part of CI: it needs
Blender (Debian package `blender`, which contains Cycles).

1. References: a Cycles render and a `render` render of --ref-spp samples (cached in --out and
   reused when their settings match). The script prints how the two agree (mean per channel,
   RMSE between them, the pixels' z-scores from our variance image); the figures below are against
   the Cycles reference (--reference ours switches; with --reference both, both are shown).
2. Both renderers at each --spp, --reps times, interleaved (one repetition of every
   configuration, then the next, seeds 1..reps), --threads threads each. For each: RMSE over all
   pixels and channels, RMSE over the pixels away from the light (more than --margin pixels outside
   the bounding box of the emitters' projection), and seconds: Cycles' own render time from its log
   (the `Time:` of its `Finished` line: scene sync, BVH and path tracing, no Blender start-up), and
   for `render` the render phase it prints (sph:renderSeconds) and the whole process.
3. Efficiency 1 / (MSE * s) of our best configuration over Cycles' at the largest --spp: target >= 1.5.

Figures are medians over the repetitions. Cycles is set up by bench/renderer/cycles_scene.py (its
docstring lists what is matched: geometry, Lambertian albedos, emission, camera, box filter of one
pixel, max depth, no clamping / adaptive sampling / denoising, Standard view, linear float EXR).

Usage: bench/renderer/bench_cycles.py [--build build] [--scene scenes/cornell-box/cornell-box.json]
          [--spp 64,256] [--reps 3] [--ref-spp 16384] [--max-depth 64] [--threads 2] [--out build/bench-cycles]
          [--configs "sobol-owen area cosine pcg32;..."] [--patterns SOBOL] [--reference cycles|ours|both]
"""
import argparse, hashlib, json, math, os, re, shutil, statistics, struct, subprocess, sys, time, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# Our configurations: (path sampler, light sampling, sampler method, generator).
DEFAULT_CONFIGS = "sobol-owen area cosine pcg32;sobol-owen solid-angle cosine pcg32;zsobol area cosine pcg32"


# ---------------------------------------------------------------- EXR (scanline, NONE/ZIPS/ZIP, HALF/FLOAT)
def read_exr(path):
    """Returns (width, height, {channel: list of floats}, {attribute: string value})."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        sys.exit(f"{path}: not an OpenEXR file")
    if data[5] & 0x02:
        sys.exit(f"{path}: tiled EXR is not supported")
    pos, attrs = 8, {}
    while data[pos] != 0:
        e = data.index(b"\0", pos)
        name = data[pos:e].decode()
        e2 = data.index(b"\0", e + 1)
        typ = data[e + 1:e2].decode()
        (size,) = struct.unpack_from("<i", data, e2 + 1)
        attrs[name] = (typ, data[e2 + 5:e2 + 5 + size])
        pos = e2 + 5 + size
    pos += 1
    chans, raw = [], attrs["channels"][1]
    p = 0
    while raw[p] != 0:
        e = raw.index(b"\0", p)
        (ptype,) = struct.unpack_from("<i", raw, e + 1)
        chans.append((raw[p:e].decode(), ptype))
        p = e + 1 + 16
    comp = attrs["compression"][1][0]
    x0, y0, x1, y1 = struct.unpack("<4i", attrs["dataWindow"][1])
    w, h = x1 - x0 + 1, y1 - y0 + 1
    lines = {0: 1, 2: 1, 3: 16}.get(comp)
    if lines is None:
        sys.exit(f"{path}: EXR compression {comp} is not supported (NONE, ZIPS, ZIP)")
    nblocks = (h + lines - 1) // lines
    offsets = struct.unpack_from(f"<{nblocks}Q", data, pos)
    sizes = [2 if t == 1 else 4 for _, t in chans]
    out = {n: [0.0] * (w * h) for n, _ in chans}
    for off in offsets:
        y, n = struct.unpack_from("<ii", data, off)
        blk = data[off + 8:off + 8 + n]
        nl = min(lines, y1 + 1 - y)
        expect = nl * w * sum(sizes)
        if comp != 0 and n < expect:
            t = bytearray(zlib.decompress(blk))
            for i in range(1, len(t)):  # undo the predictor
                t[i] = (t[i - 1] + t[i] - 128) & 0xFF
            half = (len(t) + 1) // 2  # undo the byte interleave
            blk = bytearray(len(t))
            blk[0::2], blk[1::2] = t[:half], t[half:]
        q = 0
        for li in range(nl):
            row = (y - y0 + li) * w
            for (name, ptype), sz in zip(chans, sizes):
                fmt = "<%d%s" % (w, "e" if ptype == 1 else ("f" if ptype == 2 else "I"))
                out[name][row:row + w] = struct.unpack_from(fmt, blk, q)
                q += w * sz
    strings = {k: v[1].decode(errors="replace") for k, v in attrs.items() if v[0] == "string"}
    return w, h, out, strings


def rgb(path):
    w, h, ch, md = read_exr(path)
    for c in "RGB":
        if c not in ch:
            sys.exit(f"{path}: no channel {c}")
    return w, h, [ch["R"], ch["G"], ch["B"]], md


# ---------------------------------------------------------------- the light's pixels
def light_mask(scene_path, w, h, margin):
    """mask[i] = True for pixels away from the emitters: more than margin pixels outside the bounding
    box of the emissive faces' vertices projected by the scene's pinhole camera."""
    with open(scene_path) as f:
        sc = json.load(f)
    cam = sc["camera"]
    pos, at, up = cam["position"], cam["look_at"], cam.get("up", [0, 1, 0])
    sub = lambda a, b: [a[i] - b[i] for i in range(3)]
    dot = lambda a, b: sum(a[i] * b[i] for i in range(3))
    cross = lambda a, b: [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    norm = lambda a: [x / math.sqrt(dot(a, a)) for x in a]
    fwd = norm(sub(at, pos))
    right = norm(cross(fwd, up))
    upv = cross(right, fwd)
    t = math.tan(math.radians(cam["fov"]) / 2)
    aspect = w / h
    base = os.path.dirname(os.path.abspath(scene_path))
    pts = []
    for m in sc["meshes"]:
        obj = os.path.join(base, m["file"])
        verts, cur, emissive = [], None, set()
        odir = os.path.dirname(obj)
        with open(obj) as f:
            lines = f.read().splitlines()
        for line in lines:
            tk = line.split()
            if tk and tk[0] == "mtllib":
                cm = None
                with open(os.path.join(odir, " ".join(tk[1:]))) as mf:
                    for ml in mf:
                        mt = ml.split()
                        if mt and mt[0] == "newmtl":
                            cm = mt[1]
                        elif mt and mt[0] == "Ke" and any(float(x) > 0 for x in mt[1:4]):
                            emissive.add(cm)
        for line in lines:
            tk = line.split()
            if not tk:
                continue
            if tk[0] == "v":
                verts.append([float(x) for x in tk[1:4]])
            elif tk[0] == "usemtl":
                cur = tk[1]
            elif tk[0] == "f" and cur in emissive:
                for wd in tk[1:]:
                    i = int(wd.split("/")[0])
                    pts.append(verts[i - 1 if i > 0 else len(verts) + i])
    if not pts:
        return [True] * (w * h)
    cols, rows = [], []
    for p in pts:
        d = sub(p, pos)
        z = dot(d, fwd)
        u, v = dot(d, right) / (z * t * aspect), dot(d, upv) / (z * t)
        cols.append((u + 1) / 2 * w)
        rows.append((1 - v) / 2 * h)
    c0, c1, r0, r1 = min(cols) - margin, max(cols) + margin, min(rows) - margin, max(rows) + margin
    mask = []
    for y in range(h):
        for x in range(w):
            near = x + 1 > c0 and x < c1 and y + 1 > r0 and y < r1  # the pixel's square overlaps the box
            mask.append(not near)
    return mask


def scene_hash(scene_path):
    """12 hex digits of SHA-256 over the scene JSON, its OBJ files and their MTL files."""
    h = hashlib.sha256()
    with open(scene_path, "rb") as f:
        h.update(f.read())
    with open(scene_path) as f:
        sc = json.load(f)
    base = os.path.dirname(os.path.abspath(scene_path))
    for m in sc.get("meshes", []):
        obj = os.path.join(base, m["file"])
        with open(obj, "rb") as f:
            data = f.read()
        h.update(data)
        for line in data.decode(errors="replace").splitlines():
            t = line.split()
            if t and t[0] == "mtllib":
                with open(os.path.join(os.path.dirname(obj), " ".join(t[1:])), "rb") as mf:
                    h.update(mf.read())
    return h.hexdigest()[:12]


def errors(img, ref, mask):
    """(RMSE over all pixels and channels, RMSE over the masked-in pixels)."""
    s_all = s_away = 0.0
    n_away = 0
    n = len(ref[0])
    for c in range(3):
        a, b = img[c], ref[c]
        for i in range(n):
            d = (a[i] - b[i]) ** 2
            s_all += d
            if mask[i]:
                s_away += d
    n_away = sum(mask) * 3
    return math.sqrt(s_all / (3 * n)), math.sqrt(s_away / n_away)


# ---------------------------------------------------------------- running the renderers
def run(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stdout[-3000:]}{p.stderr[-3000:]}")
    return dt, p.stdout + p.stderr


def log_seconds(t):
    """'MM:SS.ss' or 'HH:MM:SS.ss' -> seconds."""
    s = 0.0
    for part in t.split(":"):
        s = s * 60 + float(part)
    return s


def cycles(blender, scene, spp, depth, seed, threads, pattern, out):
    cmd = [blender, "-b", "--factory-startup", "-t", str(threads), "--python", os.path.join(HERE, "cycles_scene.py"),
           "--", "--scene", scene, "--spp", str(spp), "--max-depth", str(depth), "--seed", str(seed),
           "--threads", str(threads), "--pattern", pattern, "-o", out]
    wall, log = run(cmd)
    fin = re.findall(r"\| Time:([0-9:.]+) \|.*\| Finished", log)
    start = re.findall(r"\| Time:([0-9:.]+) \|.*\| Sample 0/", log)
    if not fin:
        sys.exit("no 'Finished' line in Cycles' log:\n" + log[-3000:])
    total = log_seconds(fin[-1])
    trace = total - log_seconds(start[-1]) if start else float("nan")
    return {"s": total, "trace_s": trace, "wall": wall}


def ours(render, scene, spp, depth, seed, threads, cfg, out, variance=None):
    ps, ls, sampler, rng = cfg
    cmd = [render, scene, "--spp", str(spp), "--max-depth", str(depth), "--seed", str(seed), "--threads", str(threads),
           "--path-sampler", ps, "--light-sampling", ls, "--sampler", sampler, "--rng", rng, "-o", out]
    if variance:
        cmd += ["--variance", variance]
    wall, log = run(cmd)
    md = read_exr(out)[3]
    return {"s": float(md["sph:renderSeconds"]), "cpu": float(md.get("sph:renderCpuSeconds", "nan")), "wall": wall}


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "cornell-box", "cornell-box.json"))
    ap.add_argument("--spp", default="64,256")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--ref-spp", type=int, default=16384)
    ap.add_argument("--ref-config", default="sobol-owen area cosine pcg32", help="our reference's configuration")
    ap.add_argument("--max-depth", type=int, default=64)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--margin", type=float, default=2.0, help="pixels around the light excluded from 'away'")
    ap.add_argument("--configs", default=DEFAULT_CONFIGS, help="';'-separated 'path-sampler light-sampling sampler rng'")
    ap.add_argument("--patterns", default="SOBOL", help="Cycles sampling patterns (SOBOL = Sobol-Burley, PROGRESSIVE_MULTI_JITTER)")
    ap.add_argument("--reference", default="cycles", choices=["cycles", "ours", "both"])
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench-cycles"))
    ap.add_argument("--target", type=float, default=1.5)
    a = ap.parse_args()
    render = os.path.join(a.build, "bin", "render")
    if not os.access(render, os.X_OK):
        sys.exit(f"no render executable at {render} (build the 'render' target)")
    if not shutil.which(a.blender) and not os.access(a.blender, os.X_OK):
        sys.exit("blender not found (Debian package 'blender'); it is needed only for this benchmark")
    configs = [tuple(c.split()) for c in a.configs.split(";") if c.strip()]
    if any(len(c) != 4 for c in configs):
        sys.exit("--configs: each entry is 'path-sampler light-sampling sampler rng'")
    patterns = a.patterns.split(",")
    spps = [int(s) for s in a.spp.split(",")]
    os.makedirs(a.out, exist_ok=True)
    scene = os.path.abspath(a.scene)
    ver = subprocess.run([a.blender, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"{os.path.relpath(scene, ROOT)}, max depth {a.max_depth}, {a.threads} threads, {ver}; load average {loadavg()}")

    # References (cached: the file name holds every setting and a hash of the scene's files).
    tag = f"{scene_hash(scene)}-d{a.max_depth}-{a.ref_spp}"
    cy_ref = os.path.join(a.out, f"ref-cycles-{patterns[0]}-{tag}.exr")
    rc = tuple(a.ref_config.split())
    our_ref = os.path.join(a.out, f"ref-ours-{'-'.join(rc)}-{tag}.exr")
    our_var = our_ref.replace(".exr", "-variance.exr")
    if not os.path.exists(cy_ref):
        r = cycles(a.blender, scene, a.ref_spp, a.max_depth, 16411, a.threads, patterns[0], cy_ref + ".tmp.exr")
        os.replace(cy_ref + ".tmp.exr", cy_ref)
        print(f"Cycles reference: {a.ref_spp} spp, {r['s']:.1f} s (load {loadavg()})")
    if not os.path.exists(our_ref) or not os.path.exists(our_var):
        r = ours(render, scene, a.ref_spp, a.max_depth, 16411, a.threads, rc, our_ref + ".tmp.exr", our_var + ".tmp.exr")
        os.replace(our_ref + ".tmp.exr", our_ref), os.replace(our_var + ".tmp.exr", our_var)
        print(f"our reference: {a.ref_spp} spp, {' '.join(rc)}, {r['s']:.1f} s (load {loadavg()})")
    w, h, cref, _ = rgb(cy_ref)
    w2, h2, oref, _ = rgb(our_ref)
    _, _, ovar, _ = rgb(our_var)
    if (w, h) != (w2, h2):
        sys.exit(f"reference sizes differ: {w}x{h} vs {w2}x{h2}")
    mask = light_mask(scene, w, h, a.margin)
    n = w * h
    print(f"\nReferences, {a.ref_spp} spp each: Cycles ({patterns[0]}) and ours ({' '.join(rc)}); {n - sum(mask)} of {n} pixels near the light")
    for c, name in enumerate("RGB"):
        mc, mo = sum(cref[c]) / n, sum(oref[c]) / n
        print(f"  mean {name}: Cycles {mc:.6f}  ours {mo:.6f}  ours/Cycles {mo / mc:.5f}")
    lum = lambda im: sum(sum(ch) for ch in im) / (3 * n)
    print(f"  mean RGB: ours/Cycles {lum(oref) / lum(cref):.5f}")
    ra, rw = errors(oref, cref, mask)
    zs = [(oref[c][i] - cref[c][i]) / math.sqrt(ovar[c][i]) for c in range(3) for i in range(n) if ovar[c][i] > 0]
    print(f"  RMSE between them: all {ra:.6f}, away from the light {rw:.6f}; "
          f"z = (ours - Cycles) / sigma_ours: mean {statistics.fmean(zs):+.3f}, rms {math.sqrt(statistics.fmean([z * z for z in zs])):.3f}")

    refs = {"cycles": [("Cycles ref", cref)], "ours": [("our ref", oref)],
            "both": [("Cycles ref", cref), ("our ref", oref)]}[a.reference]
    entries = [("cycles", p) for p in patterns] + [("ours", c) for c in configs]
    res = {}
    tmp = os.path.join(a.out, "run.exr")
    for spp in spps:
        for rep in range(1, a.reps + 1):
            for kind, cfg in entries:
                if kind == "cycles":
                    t = cycles(a.blender, scene, spp, a.max_depth, rep, a.threads, cfg, tmp)
                else:
                    t = ours(render, scene, spp, a.max_depth, rep, a.threads, cfg, tmp)
                img = rgb(tmp)[2]
                t["err"] = [errors(img, r, mask) for _, r in refs]
                res.setdefault((spp, kind, cfg), []).append(t)
        print(f"  ... {spp} spp done (load {loadavg()})", file=sys.stderr)

    med = statistics.median
    print(f"\nMedians of {a.reps} interleaved repetitions; s = Cycles' log time (sync + BVH + path tracing) or our render phase")
    for ri, (rname, _) in enumerate(refs):
        print(f"\nagainst the {rname}:")
        print(f"{'renderer':46s} {'spp':>5s} {'RMSE all':>9s} {'RMSE away':>9s} {'s':>7s} {'trace s':>7s} {'proc s':>7s} "
              f"{'1/(MSE s)':>10s} {'away':>10s}")
        best = {}
        for spp in spps:
            for kind, cfg in entries:
                rs = res[(spp, kind, cfg)]
                e_all = med([r["err"][ri][0] for r in rs])
                e_away = med([r["err"][ri][1] for r in rs])
                s = med([r["s"] for r in rs])
                eff = med([1 / (r["err"][ri][0] ** 2 * r["s"]) for r in rs])
                eff_w = med([1 / (r["err"][ri][1] ** 2 * r["s"]) for r in rs])
                if kind == "cycles":
                    name, extra, proc = f"Cycles {cfg}", med([r["trace_s"] for r in rs]), med([r["wall"] for r in rs])
                else:
                    name, extra, proc = "render " + " ".join(cfg), float("nan"), med([r["wall"] for r in rs])
                print(f"{name:46s} {spp:5d} {e_all:9.5f} {e_away:9.5f} {s:7.3f} {extra:7.3f} {proc:7.3f} {eff:10.4g} {eff_w:10.4g}")
                best.setdefault(spp, {}).setdefault(kind, []).append((eff, eff_w, name))
        top = max(spps)
        b_ours = max(best[top]["ours"])
        b_cy = max(best[top]["cycles"])
        ratio = b_ours[0] / b_cy[0]
        print(f"{top} spp, 1/(MSE*s) over all pixels, {b_ours[2]} / {b_cy[2]}: {ratio:.3f} "
              f"(target >= {a.target}: {'met' if ratio >= a.target else 'NOT met'}); away from the light "
              f"{b_ours[1] / b_cy[1]:.3f}")
    print(f"\nload average at end {loadavg()}")


if __name__ == "__main__":
    main()
