#!/usr/bin/env python3
"""Big-mesh generator: a displaced grid of about N triangles (N from 10^3 to 10^7 and beyond) as an
OBJ (text, `v`/`f` lines) and a binary little-endian PLY (float x y z, uchar-count int faces).
The grid spans [-1, 1]^2 in x, z with height y = 0.15 sin(5x) cos(4z) + 0.02 sin(40x + 30z), so
the BVH sees a surface with detail at every scale the mesh resolves.

Usage: python3 bench/meshes/gen_mesh.py N OUT_BASENAME   (writes OUT_BASENAME.obj and .ply)
Needs numpy.
"""
import sys

import numpy as np


def grid(n_tris):
    nx = max(1, int(np.sqrt(n_tris / 2)))
    ny = max(1, n_tris // (2 * nx))
    x, z = np.meshgrid(np.linspace(-1, 1, nx + 1, dtype=np.float64), np.linspace(-1, 1, ny + 1, dtype=np.float64))
    y = 0.15 * np.sin(5 * x) * np.cos(4 * z) + 0.02 * np.sin(40 * x + 30 * z)
    v = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1).astype(np.float32)
    j, i = np.meshgrid(np.arange(ny, dtype=np.int64), np.arange(nx, dtype=np.int64), indexing="ij")
    a = (j * (nx + 1) + i).ravel()
    b, c, d = a + 1, a + nx + 1, a + nx + 2
    f = np.empty((2 * a.size, 3), dtype=np.int32)
    f[0::2] = np.stack([a, c, b], axis=1)
    f[1::2] = np.stack([b, c, d], axis=1)
    return v, f


def write_obj(path, v, f, chunk=1 << 20):
    with open(path, "w") as out:
        for k in range(0, len(v), chunk):
            out.write("".join("v %.6f %.6f %.6f\n" % tuple(p) for p in v[k:k + chunk].tolist()))
        f1 = f + 1
        for k in range(0, len(f1), chunk):
            out.write("".join("f %d %d %d\n" % tuple(t) for t in f1[k:k + chunk].tolist()))


def write_ply(path, v, f):
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
              "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % (len(v), len(f)))
    faces = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"] = 3
    faces["i"] = f
    with open(path, "wb") as out:
        out.write(header.encode("ascii"))
        out.write(v.astype("<f4").tobytes())
        out.write(faces.tobytes())


def main():
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    v, f = grid(int(float(sys.argv[1])))
    write_obj(sys.argv[2] + ".obj", v, f)
    write_ply(sys.argv[2] + ".ply", v, f)
    print("%d vertices, %d triangles" % (len(v), len(f)))


if __name__ == "__main__":
    main()
