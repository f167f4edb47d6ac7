"""Builds a spheresample scene (JSON camera + OBJ/MTL meshes of diffuse and emissive materials) in
Blender's Cycles and renders it to a linear float EXR, for bench_cycles.py. Run by Blender:

    blender -b --factory-startup -t 2 --python bench/renderer/cycles_scene.py -- \
        --scene scenes/cornell-box/cornell-box.json --spp 256 --max-depth 64 --seed 1 -o out.exr

What is matched to `render` (docs/benchmarks.md, "Cycles comparison"):
* geometry: the OBJ's vertices and faces as they are (no axis conversion; the camera is placed in
  the same coordinates), one Blender object per OBJ file, polygons triangulated by Cycles (the
  Cornell box's quads are planar, so the split does not change the surface);
* materials: Kd as a Lambertian Diffuse BSDF (roughness 0), Ke as an Emission shader of strength 1
  added to it (mesh emission in Cycles is radiance, two-sided like render's); colours are
  scene-linear RGB, as render treats them;
* camera: pinhole at `position` looking at `look_at` with `up`, vertical field of view `fov`
  (degrees), the scene's image size; pixel filter: box of width 1 pixel (uniform jitter over the
  pixel, render's `--pixel-sample jitter`);
* light transport: max depth D scattering events in render's count (1 = direct light only) is
  Cycles' max bounces D - 1 (0 = direct light only), for every bounce kind; no clamping, no
  adaptive sampling, no denoising, no filter glossy, no light threshold, black world not sampled;
* output: scene-linear float32 RGB EXR, view transform Standard, exposure 0 (Cycles writes EXR
  linear; the view settings only make that explicit).

Prints `cycles-render-seconds S` (wall clock of the render call, after scene building) and
`cycles-sync-seconds S` (scene building) on stdout; Cycles' own log lines also go to stdout.
"""
import argparse, json, math, os, sys, time

import bpy
from mathutils import Matrix, Vector


def fail(msg):
    print(f"cycles_scene: {msg}", file=sys.stderr)
    sys.exit(1)


def parse_mtl(path):
    mats, cur = {}, None
    with open(path) as f:
        for ln, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "newmtl":
                cur = mats.setdefault(t[1], {"Kd": (0.8, 0.8, 0.8), "Ke": (0.0, 0.0, 0.0)})
            elif t[0] in ("Kd", "Ke"):
                if cur is None or len(t) != 4:
                    fail(f"{path}:{ln}: '{t[0]}' needs a material and three numbers")
                cur[t[0]] = tuple(float(x) for x in t[1:])
            elif t[0] in ("illum", "Ka", "Ks", "Ns", "d", "Tr", "Ni"):
                if t[0] in ("Ks",) and any(float(x) != 0 for x in t[1:]):
                    fail(f"{path}:{ln}: specular materials are not supported by this comparison")
            else:
                fail(f"{path}:{ln}: unsupported MTL statement '{t[0]}'")
    return mats


def parse_obj(path):
    verts, faces, mats, mat = [], [], {}, "default"
    base = os.path.dirname(path)
    with open(path) as f:
        for ln, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                idx = []
                for w in t[1:]:
                    i = int(w.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(verts) + i)
                if len(idx) < 3 or any(not 0 <= i < len(verts) for i in idx):
                    fail(f"{path}:{ln}: bad face")
                faces.append((idx, mat))
            elif t[0] == "usemtl":
                mat = t[1]
            elif t[0] == "mtllib":
                mats.update(parse_mtl(os.path.join(base, " ".join(t[1:]))))
            elif t[0] in ("o", "g", "s", "vn", "vt"):
                pass
            else:
                fail(f"{path}:{ln}: unsupported OBJ statement '{t[0]}'")
    return verts, faces, mats


def make_material(name, kd, ke):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nt = m.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    diff = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diff.inputs["Color"].default_value = (*kd, 1.0)
    diff.inputs["Roughness"].default_value = 0.0
    shader = diff.outputs["BSDF"]
    if any(c > 0 for c in ke):
        em = nt.nodes.new("ShaderNodeEmission")
        em.inputs["Color"].default_value = (*ke, 1.0)
        em.inputs["Strength"].default_value = 1.0
        add = nt.nodes.new("ShaderNodeAddShader")
        nt.links.new(diff.outputs["BSDF"], add.inputs[0])
        nt.links.new(em.outputs["Emission"], add.inputs[1])
        shader = add.outputs["Shader"]
        m.cycles.sample_as_light = True
    nt.links.new(shader, out.inputs["Surface"])
    return m


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="cycles_scene.py")
    ap.add_argument("--scene", required=True)
    ap.add_argument("--spp", type=int, required=True)
    ap.add_argument("--max-depth", type=int, default=8, help="scattering events, render's count (1 = direct light)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--pattern", default="SOBOL", choices=["SOBOL", "PROGRESSIVE_MULTI_JITTER"])
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)
    if a.spp < 1 or a.max_depth < 1:
        fail("--spp and --max-depth must be >= 1")
    t0 = time.perf_counter()
    with open(a.scene) as f:
        sc = json.load(f)
    for k in sc:
        if k not in ("comment", "image", "camera", "meshes"):
            fail(f"{a.scene}: key '{k}' is not supported by this comparison (only image, camera, meshes)")

    # Empty scene (factory start-up has a cube, a lamp and a camera).
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)
    scene = bpy.context.scene

    base = os.path.dirname(os.path.abspath(a.scene))
    cache = {}
    for mi, mesh in enumerate(sc.get("meshes", [])):
        for k in mesh:
            if k != "file":
                fail(f"{a.scene}: meshes[{mi}].{k} is not supported by this comparison")
        verts, faces, mats = parse_obj(os.path.join(base, mesh["file"]))
        me = bpy.data.meshes.new(f"mesh{mi}")
        me.from_pydata(verts, [], [f for f, _ in faces])
        names = sorted({m for _, m in faces})
        for n in names:
            if n not in cache:
                mm = mats.get(n, {"Kd": (0.8, 0.8, 0.8), "Ke": (0.0, 0.0, 0.0)})
                cache[n] = make_material(n, mm["Kd"], mm["Ke"])
            me.materials.append(cache[n])
        for poly, (_, n) in zip(me.polygons, faces):
            poly.material_index = names.index(n)
            poly.use_smooth = False
        me.validate()
        me.update()
        ob = bpy.data.objects.new(f"obj{mi}", me)
        scene.collection.objects.link(ob)

    # Camera: Blender cameras look along their local -z with local +y up.
    cam = sc["camera"]
    pos, at, up = Vector(cam["position"]), Vector(cam["look_at"]), Vector(cam.get("up", [0, 1, 0]))
    fwd = (at - pos).normalized()
    right = fwd.cross(up).normalized()
    upv = right.cross(fwd)
    m = Matrix.Identity(4)
    for r in range(3):
        m[r][0], m[r][1], m[r][2], m[r][3] = right[r], upv[r], -fwd[r], pos[r]
    cd = bpy.data.cameras.new("cam")
    cd.type = "PERSP"
    cd.sensor_fit = "VERTICAL"
    cd.angle_y = math.radians(cam["fov"])
    cd.clip_start = 1e-3 * (pos - at).length
    cd.clip_end = 1e3 * (pos - at).length
    co = bpy.data.objects.new("cam", cd)
    co.matrix_world = m
    scene.collection.objects.link(co)
    scene.camera = co

    # Black world, not sampled as a light.
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0, 0, 0, 1)
    bg.inputs["Strength"].default_value = 0.0
    world.cycles.sampling_method = "NONE"
    scene.world = world

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y = sc["image"]["width"], sc["image"]["height"]
    r.resolution_percentage = 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1
    r.film_transparent = False
    r.threads_mode = "FIXED"
    r.threads = a.threads
    r.use_persistent_data = False
    c = scene.cycles
    c.device = "CPU"
    c.samples = a.spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.time_limit = 0
    c.seed = a.seed
    c.use_animated_seed = False
    c.sampling_pattern = a.pattern
    c.scrambling_distance = 1.0
    c.auto_scrambling_distance = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.light_sampling_threshold = 0.0
    c.use_fast_gi = False
    c.caustics_reflective = c.caustics_refractive = True
    bounces = a.max_depth - 1
    c.max_bounces = c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = bounces
    c.transparent_max_bounces = bounces
    c.volume_bounces = 0
    c.min_light_bounces = 0
    c.min_transparent_bounces = 0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.film_exposure = 1.0
    c.use_auto_tile = False
    vs = scene.view_settings
    vs.view_transform = "Standard"
    vs.look = "None"
    vs.exposure = 0.0
    vs.gamma = 1.0
    scene.display_settings.display_device = "sRGB"
    im = r.image_settings
    im.file_format = "OPEN_EXR"
    im.color_mode = "RGB"
    im.color_depth = "32"
    im.exr_codec = "NONE"
    r.use_compositing = False
    r.use_sequencer = False
    r.filepath = os.path.abspath(a.output)
    r.use_file_extension = False
    t1 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    t2 = time.perf_counter()
    if not os.path.exists(r.filepath):
        fail(f"no output written to {r.filepath}")
    print(f"cycles-sync-seconds {t1 - t0:.4f}")
    print(f"cycles-render-seconds {t2 - t1:.4f}")
    sys.stdout.flush()


try:
    main()
except SystemExit:
    raise
except Exception as e:  # Blender keeps running after a script error; make it an exit code
    import traceback
    traceback.print_exc()
    sys.exit(1)
