// Loop subdivision of a triangle mesh with pbrt-v4's rules (src/pbrt/util/loopsubdiv.cpp, after
// Loop 1987): the pbrt-v4 "loopsubdiv" shape, refined into the triangle mesh it renders.
#pragma once
#include <cstdint>
#include <vector>

#include "renderer/vecmath.h"

namespace sph::render {

struct SubdividedMesh {
  std::vector<V3> positions;     // on the limit surface
  std::vector<V3> normals;       // the limit surface's (unnormalised, pbrt-v4's orientation)
  std::vector<uint32_t> indices;  // 3 per triangle
};

// `levels` refinements of the triangles `indices` (3 per face) over the points P, then every
// vertex pushed to its limit position and given the limit normal. Each level splits every
// triangle into four: even (old) vertices move by the one-ring rule ((1 - k beta) v + beta sum,
// beta = 3/16 for valence k = 3, else 3 / (8k)) or on the boundary by 3/4 v + 1/8 (its two
// boundary neighbours); odd (edge) vertices are 3/8 (ends) + 1/8 (the two opposite vertices), or
// the midpoint on a boundary edge. Limit: gamma = 1 / (k + 3 / (8 beta)) in place of beta, and
// 3/5 v + 1/5 (boundary neighbours) on the boundary. Vertices no face uses are dropped.
// Throws std::invalid_argument (the message names the vertex or edge) for a face with a repeated
// vertex, an index out of range, an edge used twice in one direction (non-manifold or
// inconsistently wound), a vertex whose faces form more than one fan, or an output of more than
// maxTriangles triangles.
SubdividedMesh loopSubdivide(int levels, const std::vector<uint32_t>& indices, const std::vector<V3>& P,
                             size_t maxTriangles);

}  // namespace sph::render
