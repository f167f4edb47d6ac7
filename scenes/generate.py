#!/usr/bin/env python3
"""Writes the bundled JSON scenes other than the Cornell box (which is typed from Cornell's data).
Run from anywhere: python3 scenes/generate.py. Boxes get outward (counter-clockwise) winding, which
dielectrics need to tell inside from outside."""
import json, os

HERE = os.path.dirname(os.path.abspath(__file__))


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]
def dot(a, b): return sum(a[i]*b[i] for i in range(3))


def quad(p0, p1, p2, p3, material, name):
    return {"name": name, "material": material, "vertices": [p0, p1, p2, p3], "triangles": [[0, 1, 2, 3]]}


def box(lo, hi, material, name):
    """Axis-aligned box as one mesh of 6 quads, normals pointing out."""
    c = [(lo[i] + hi[i]) / 2 for i in range(3)]
    verts, tris = [], []
    for axis in range(3):
        for side in (lo, hi):
            u, v = [(axis + 1) % 3, (axis + 2) % 3]
            corners = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis] = side[axis]
                p[u] = (lo, hi)[a][u]
                p[v] = (lo, hi)[b][v]
                corners.append(p)
            n = cross(sub(corners[1], corners[0]), sub(corners[2], corners[0]))
            fc = [sum(q[i] for q in corners) / 4 for i in range(3)]
            if dot(n, sub(fc, c)) < 0:
                corners.reverse()
            base = len(verts)
            verts += corners
            tris.append([base, base + 1, base + 2, base + 3])
    return {"name": name, "material": material, "vertices": verts, "triangles": tris}


def floor(size, y, material):
    s = size
    return quad([-s, y, -s], [s, y, -s], [s, y, s], [-s, y, s], material, "floor")


def light_quad(cx, y, cz, half, material, down=True):
    return quad([cx - half, y, cz - half], [cx + half, y, cz - half], [cx + half, y, cz + half],
                [cx - half, y, cz + half], material, "light")


def write(rel, scene):
    path = os.path.join(HERE, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")


cam = lambda pos, at, fov=40: {"position": pos, "look_at": at, "up": [0, 1, 0], "fov": fov}
img = {"width": 128, "height": 128}

# Glass sphere on a diffuse floor, lit by an area light, with a red ball behind it.
write("glass-sphere/glass-sphere.json", {
    "comment": "Smooth dielectric sphere (ior 1.5) on a diffuse floor: Fresnel reflection, refraction, TIR, caustic.",
    "image": img, "camera": cam([0, 2.2, -6], [0, 0.9, 0], 38),
    "materials": {"floor": {"diffuse": [0.7, 0.7, 0.7]}, "glass": {"ior": 1.5},
                  "red": {"diffuse": [0.7, 0.1, 0.08]}, "lamp": {"emission": [12, 12, 12]}},
    "meshes": [floor(6, 0, "floor"), light_quad(1.0, 5, -0.5, 0.75, "lamp")],
    "spheres": [{"center": [0, 1, 0], "radius": 1, "material": "glass"},
                {"center": [1.6, 0.5, 2.2], "radius": 0.5, "material": "red"}],
    "lights": [{"type": "environment", "radiance": [0.08, 0.09, 0.12]}]})

# Translucent (diffuse transmission) panel lit from behind: a ball between lamp and panel casts a
# shadow visible through the panel. Directions at the panel are drawn on the whole sphere.
write("translucent-panel/translucent-panel.json", {
    "comment": "Diffuse-transmission panel (BRDF + BTDF): the sphere-sampling case of the paper's introduction.",
    "image": img, "camera": cam([0, 1.2, -4.5], [0, 1, 0], 40),
    "materials": {"floor": {"diffuse": [0.6, 0.6, 0.6]}, "paper": {"diffuse": [0.3, 0.3, 0.3], "translucent": [0.6, 0.55, 0.45]},
                  "ball": {"diffuse": [0.2, 0.3, 0.7]}, "lamp": {"emission": [6, 6, 6]}},
    "meshes": [floor(5, 0, "floor"),
               quad([-1.2, 0.2, 0], [1.2, 0.2, 0], [1.2, 2.2, 0], [-1.2, 2.2, 0], "paper", "panel"),
               quad([-1, 0.5, 2.5], [1, 0.5, 2.5], [1, 2.5, 2.5], [-1, 2.5, 2.5], "lamp", "lamp")],
    "spheres": [{"center": [0.3, 1.3, 1.0], "radius": 0.35, "material": "ball"}],
    "lights": [{"type": "environment", "radiance": [0.03, 0.03, 0.04]}]})

# Glossy scene: GGX spheres of increasing roughness, a mirror sphere, a diffuse+glossy floor.
write("glossy/glossy.json", {
    "comment": "GGX glossy reflection at three roughnesses, a mirror, and a layered-looking diffuse+glossy floor.",
    "image": img, "camera": cam([0, 2.2, -9], [0, 0.7, 0], 44),
    "materials": {"floor": {"diffuse": [0.45, 0.45, 0.45], "glossy": [0.2, 0.2, 0.2], "roughness": 0.3},
                  "g1": {"glossy": [0.9, 0.6, 0.3], "roughness": 0.05},
                  "g2": {"glossy": [0.3, 0.8, 0.4], "roughness": 0.2, "diffuse": [0.05, 0.1, 0.05]},
                  "g3": {"glossy": [0.4, 0.5, 0.9], "roughness": 0.5, "diffuse": [0.1, 0.1, 0.05]},
                  "mirror": {"mirror": [0.95, 0.95, 0.95]}, "lamp": {"emission": [10, 10, 10]}},
    "meshes": [floor(8, 0, "floor"), light_quad(0, 5, -1, 1, "lamp")],
    "spheres": [{"center": [-2.4, 0.7, 0], "radius": 0.7, "material": "g1"},
                {"center": [-0.8, 0.7, 0], "radius": 0.7, "material": "g2"},
                {"center": [0.8, 0.7, 0], "radius": 0.7, "material": "g3"},
                {"center": [2.4, 0.7, 0], "radius": 0.7, "material": "mirror"}],
    "lights": [{"type": "environment", "radiance": [0.15, 0.17, 0.2]}]})

# White furnaces.
write("furnace/furnace-inside.json", {
    "comment": "Camera inside a closed diffuse sphere of albedo a = 0.5 emitting Le = 0.5: L = Le (1 - a^(D+1)) / (1 - a) for max depth D (0.998046875 at D = 8).",
    "image": {"width": 32, "height": 32}, "camera": cam([0, 0, 0], [0, 0, 1], 90),
    "materials": {"wall": {"diffuse": [0.5, 0.5, 0.5], "emission": [0.5, 0.5, 0.5]}},
    "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "wall"}]})
write("furnace/furnace-env.json", {
    "comment": "White (albedo 1) diffuse sphere in a constant environment of radiance 1: every pixel is 1.",
    "image": {"width": 32, "height": 32}, "camera": cam([0, 0, -4], [0, 0, 0], 40),
    "materials": {"white": {"diffuse": [1, 1, 1]}},
    "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "white"}],
    "lights": [{"type": "environment", "radiance": [1, 1, 1]}]})
write("furnace/furnace-translucent.json", {
    "comment": "Lossless diffuse reflect+transmit sphere (0.5 + 0.5) in a constant environment of radiance 1: every pixel tends to 1 (sphere-domain sampling).",
    "image": {"width": 32, "height": 32}, "camera": cam([0, 0, -4], [0, 0, 0], 40),
    "materials": {"paper": {"diffuse": [0.5, 0.5, 0.5], "translucent": [0.5, 0.5, 0.5]}},
    "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "paper"}],
    "lights": [{"type": "environment", "radiance": [1, 1, 1]}]})

# Hard cases.
write("hard/grazing.json", {
    "comment": "Grazing view along a large diffuse floor (camera 1 cm above a 2 km plane): self-intersection acne shows as dark streaks.",
    "image": img, "camera": cam([0, 0.01, -10], [0, 0.0, 30], 30),
    "materials": {"floor": {"diffuse": [0.7, 0.7, 0.7]}, "lamp": {"emission": [20, 20, 20]}},
    "meshes": [floor(1000, 0, "floor"), light_quad(0, 3, 10, 1, "lamp")],
    "lights": [{"type": "environment", "radiance": [0.2, 0.25, 0.3]}]})
write("hard/thin-glass.json", {
    "comment": "A 2 mm glass pane (ior 1.5) in front of a coloured backdrop: two dielectric interfaces 2 mm apart.",
    "image": img, "camera": cam([0.6, 1, -3], [0, 1, 0], 40),
    "materials": {"floor": {"diffuse": [0.6, 0.6, 0.6]}, "glass": {"ior": 1.5},
                  "red": {"diffuse": [0.7, 0.1, 0.1]}, "blue": {"diffuse": [0.1, 0.2, 0.7]}, "lamp": {"emission": [8, 8, 8]}},
    "meshes": [floor(5, 0, "floor"), box([-0.8, 0.2, -0.001], [0.8, 1.8, 0.001], "glass", "pane"),
               quad([-2, 0, 1.5], [0, 0, 1.5], [0, 2.5, 1.5], [-2, 2.5, 1.5], "red", "backdrop-red"),
               quad([0, 0, 1.5], [2, 0, 1.5], [2, 2.5, 1.5], [0, 2.5, 1.5], "blue", "backdrop-blue"),
               light_quad(0, 4, -1, 0.8, "lamp")],
    "lights": [{"type": "environment", "radiance": [0.1, 0.1, 0.1]}]})
for name, ior, comment in (("index-matched", 1.0, "A dielectric sphere with ior 1 (index-matched): it must be invisible; compare with no-sphere.json."),):
    base = {"image": img, "camera": cam([0, 1.5, -5], [0, 1, 0], 40),
            "materials": {"floor": {"diffuse": [0.6, 0.6, 0.6]}, "matched": {"ior": ior},
                          "red": {"diffuse": [0.7, 0.1, 0.1]}, "lamp": {"emission": [10, 10, 10]}},
            "meshes": [floor(5, 0, "floor"), light_quad(0, 4, 0, 0.8, "lamp")],
            "lights": [{"type": "environment", "radiance": [0.1, 0.1, 0.1]}]}
    with_sphere = dict(base, comment=comment,
                       spheres=[{"center": [0, 1, 0], "radius": 1, "material": "matched"},
                                {"center": [0.3, 0.4, 2], "radius": 0.4, "material": "red"}])
    without = dict(base, comment="Reference for index-matched.json: the same scene without the ior-1 sphere.",
                   spheres=[{"center": [0.3, 0.4, 2], "radius": 0.4, "material": "red"}])
    write("hard/index-matched.json", with_sphere)
    write("hard/no-sphere.json", without)

# Tiny (1e-3) and huge (1e5) Cornell boxes: the same OBJ scaled (and the huge one moved far from
# the origin); radiance is scale-free, so both must match the unit Cornell box image.
cb = 556.0
for name, size, offset in (("tiny-scale", 1e-3, [0, 0, 0]), ("huge-scale", 1e5, [1e5, 1e5, 1e5])):
    s = size / cb
    pos = [278 * s + offset[0], 273 * s + offset[1], -800 * s + offset[2]]
    at = [278 * s + offset[0], 273 * s + offset[1], 0 * s + offset[2]]
    write(f"hard/{name}.json", {
        "comment": f"Cornell box scaled to a {size:g} extent" + (" and moved to 1e5 from the origin" if offset[0] else "") + ": ray offsets must not leak or cause acne.",
        "image": img, "camera": cam(pos, at, 39.3077),
        "meshes": [{"file": "../cornell-box/cornell-box.obj", "scale": s, "translate": offset}]})

# An unused glass material is defined but never assigned: the effect set must not contain it.
write("hard/unused-material.json", {
    "comment": "Defines glass and glossy materials without assigning them: effects stay diffuse + area light.",
    "image": {"width": 64, "height": 64}, "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3077},
    "materials": {"unused-glass": {"ior": 1.5}, "unused-gloss": {"glossy": [0.5, 0.5, 0.5], "roughness": 0.1},
                  "unused-paper": {"diffuse": [0.2, 0.2, 0.2], "translucent": [0.5, 0.5, 0.5]}},
    "meshes": [{"file": "../cornell-box/cornell-box.obj"}]})

# Cornell box lit by a point light only, for the comparison with Embree's pathtracer (which uses
# -pointlight 213 300 227 100000 100000 100000 on its own copy of the Cornell geometry).
write("cornell-box/cornell-box-pointlight.json", {
    "comment": "Cornell geometry with the light quad not emitting, lit by the point light of Embree's cornell_box.ecs.",
    "image": img, "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0], "fov": 37},
    "materials": {"white": {"diffuse": [0.725, 0.71, 0.68]}},
    "meshes": [{"file": "cornell-box.obj", "overrides": {"light": "white"}}],
    "lights": [{"type": "point", "position": [213, 300, 227], "intensity": [100000, 100000, 100000]}]})
# Interpolated (smooth) shading normals, the effect "normals=yes": a faceted 8 x 6 UV sphere with
# per-vertex normals on a floor whose far vertex normals lean 80 degrees towards the camera, so a
# grazing view sees shading normals facing away from it (the renderer falls back to the geometric
# normal there) and others bent past the light.
def smooth_objects():
    import math
    lines = ["# written by scenes/generate.py: faceted sphere with smooth vertex normals, floor with tilted normals"]
    vs, ns, faces = [], [], []
    nu, nv, r, c = 8, 6, 0.8, [0.0, 0.8, 0.0]
    for j in range(nv + 1):
        th = math.pi * j / nv
        for i in range(nu):
            ph = 2 * math.pi * i / nu
            n = [math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)]
            vs.append([c[k] + r * n[k] for k in range(3)]), ns.append(n)
    for j in range(nv):
        for i in range(nu):
            a, b = j * nu + i, j * nu + (i + 1) % nu
            d, e = a + nu, b + nu
            if j > 0: faces.append((a, b, e))
            if j < nv - 1: faces.append((a, e, d))
    base = len(vs)
    lean = math.radians(80)
    for x, z, tilt in ((-3, -3, 0), (3, -3, 0), (3, 3, 1), (-3, 3, 1)):
        vs.append([x, 0, z])
        ns.append([0, math.cos(lean), -math.sin(lean)] if tilt else [0, 1, 0])
    faces += [(base, base + 3, base + 2), (base, base + 2, base + 1)]
    lines += ["v %.6f %.6f %.6f" % tuple(v) for v in vs] + ["vn %.6f %.6f %.6f" % tuple(n) for n in ns]
    lines += ["f " + " ".join("%d//%d" % (q + 1, q + 1) for q in f) for f in faces]
    with open(os.path.join(HERE, "hard", "shading-normals.obj"), "w") as f:
        f.write("\n".join(lines) + "\n")


smooth_objects()
write("hard/shading-normals.json", {
    "comment": "Faceted sphere with smooth vertex normals on a floor whose far normals lean 80 degrees: interpolated and back-facing shading normals.",
    "image": {"width": 64, "height": 64}, "camera": cam([0, 0.6, -5], [0, 0.5, 0], 40),
    "materials": {"grey": {"diffuse": [0.6, 0.6, 0.6]}, "lamp": {"emission": [10, 10, 10]}},
    "meshes": [{"file": "shading-normals.obj", "material": "grey"}, light_quad(0.5, 3, -0.5, 0.5, "lamp")],
    "lights": [{"type": "environment", "radiance": [0.3, 0.3, 0.35]}]})

def hemisphere(sun):
    """A diffuse plane under a constant environment with an occluding sphere: at depth 1 each plane
    pixel is one closed-form hemisphere integral (clamped cosine over the visible directions)."""
    s = 10
    scene = {"comment": (
        "The ambient-occlusion scene with a small bright sphere light (centre (1.5,3,1), radius 0.2, emission 50): "
        "at --max-depth 1 a plane pixel adds 0.8 x 50 x mu_cos of the part of the light's cap the occluder does not cover."
        if sun else
        "Ambient occlusion: a diffuse plane y = 0 (albedo 0.8) under a constant environment of radiance 1, with a sphere "
        "(centre (0,1,0), radius 0.5) above it. At --max-depth 1 a plane pixel at p is 0.8 (1 - mu_cos(cap)): the sphere "
        "covers the cap of axis (c - p)/|c - p| and height sqrt(1 - r^2/|c - p|^2)."),
        "image": {"width": 64, "height": 48},
        "camera": {"position": [0, 2.5, -5], "look_at": [0, 0.3, 0], "up": [0, 1, 0], "fov": 40},
        "materials": {"plane": {"diffuse": [0.8, 0.8, 0.8]}, "occluder": {"diffuse": [0.5, 0.5, 0.5]}},
        "meshes": [{"name": "plane", "material": "plane", "vertices": [[-s, 0, -s], [-s, 0, s], [s, 0, s], [s, 0, -s]],
                    "triangles": [[0, 1, 2, 3]]}],
        "spheres": [{"center": [0, 1, 0], "radius": 0.5, "material": "occluder"}],
        "lights": [{"type": "environment", "radiance": [1, 1, 1]}]}
    if sun:
        scene["materials"]["sun"] = {"diffuse": [0, 0, 0], "emission": [50, 50, 50]}
        scene["spheres"].append({"center": [1.5, 3, 1], "radius": 0.2, "material": "sun"})
    return scene


write("hemisphere/hemisphere-ao.json", hemisphere(False))
write("hemisphere/hemisphere-sun.json", hemisphere(True))
print("scenes written")
