#!/usr/bin/env python3
"""Writes the many-lights benchmark scene: a diffuse floor 100 x 100 (y = 0, albedo 0.5) lit by L
small emitters of equal power whose powers sum to --power, half of them spheres (radius 0.1), half
square quads (side 0.2, two-sided, tilted up to 60 degrees from facing down), their centres 0.5 to
1.5 above the floor, one per cell of a jittered sqrt(L) x sqrt(L) grid over the floor (L = 1
gives one sphere). The camera looks straight down from 10 above the centre and sees 15 x 11.25 of
the floor in a 64 x 48 image.

Power of an emitter of radiance Le: sphere pi Le 4 pi r^2 (outwards), quad 2 pi Le A (both sides).

Usage: bench/lights/many_lights.py L OUT.json [--seed 1] [--power 1e5]
"""
import argparse, json, math, random, sys

SPHERE_R, QUAD_SIDE = 0.1, 0.2
FLOOR_HALF = 50.0
CAMERA_HEIGHT, VIEW_WIDTH, W, H = 10.0, 15.0, 64, 48


def scene(n_lights, seed=1, total_power=1e5):
    k = math.isqrt(n_lights)
    if k * k != n_lights:
        sys.exit(f"L = {n_lights}: must be a square (one emitter per cell of a k x k grid)")
    rng = random.Random(seed)
    p = total_power / n_lights
    le_sphere = p / (math.pi * 4 * math.pi * SPHERE_R ** 2)
    le_quad = p / (2 * math.pi * QUAD_SIDE ** 2)
    cell = 2 * FLOOR_HALF / k
    spheres, verts, quads = [], [], []
    for i in range(n_lights):
        cx = -FLOOR_HALF + (i % k + rng.random()) * cell
        cz = -FLOOR_HALF + (i // k + rng.random()) * cell
        cy = 0.5 + rng.random()
        if i % 2 == 0:
            spheres.append({"center": [cx, cy, cz], "radius": SPHERE_R, "material": "sphere-light"})
            continue
        # A square about its centre: normal tilted by t from -y towards azimuth a, two edges
        # orthogonal to it.
        t, a = math.radians(60) * rng.random(), 2 * math.pi * rng.random()
        n = (math.sin(t) * math.cos(a), -math.cos(t), math.sin(t) * math.sin(a))
        e1 = (-math.sin(a), 0.0, math.cos(a))  # horizontal, orthogonal to n
        e2 = (n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0])
        h = QUAD_SIDE / 2
        base = len(verts)
        for s1, s2 in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            verts.append([round(c + h * (s1 * u + s2 * v), 7) for c, u, v in zip((cx, cy, cz), e1, e2)])
        quads.append([base, base + 1, base + 2, base + 3])
    tan_h = (VIEW_WIDTH / 2) / CAMERA_HEIGHT
    fov = 2 * math.degrees(math.atan(tan_h * H / W))  # vertical field of view
    meshes = [{"name": "floor", "material": "floor",
               "vertices": [[-FLOOR_HALF, 0, -FLOOR_HALF], [FLOOR_HALF, 0, -FLOOR_HALF], [FLOOR_HALF, 0, FLOOR_HALF],
                            [-FLOOR_HALF, 0, FLOOR_HALF]], "triangles": [[0, 1, 2, 3]]}]
    if quads:
        meshes.append({"name": "quad-lights", "material": "quad-light", "vertices": verts, "triangles": quads})
    return {
        "comment": f"many-lights benchmark: {n_lights} emitters of total power {total_power}, seed {seed} "
                   "(bench/lights/many_lights.py)",
        "image": {"width": W, "height": H},
        "camera": {"position": [0, CAMERA_HEIGHT, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": round(fov, 6)},
        "materials": {"floor": {"diffuse": 0.5}, "sphere-light": {"emission": le_sphere}, "quad-light": {"emission": le_quad}},
        "meshes": meshes,
        "spheres": spheres,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("lights", type=int)
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--power", type=float, default=1e5)
    a = ap.parse_args()
    if a.lights < 1:
        sys.exit("L must be >= 1")
    with open(a.out, "w") as f:
        json.dump(scene(a.lights, a.seed, a.power), f)


if __name__ == "__main__":
    main()
