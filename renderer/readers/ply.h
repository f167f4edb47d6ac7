// PLY polygon meshes (Turk 1994, "The PLY Polygon File Format"): ASCII and binary of either byte
// order, optionally gzip-compressed (.ply.gz). Reads vertex positions, normals and texture
// coordinates and the faces' vertex lists (triangles, and quads split in two); every other
// element and property is skipped by its size.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/vecmath.h"

namespace sph::render::ply {

struct PlyMesh {
  std::vector<V3> positions;
  std::vector<V3> normals;       // per vertex, empty if the file has none
  std::vector<float> uv;         // 2 per vertex, empty if none
  std::vector<uint32_t> indices; // 3 per triangle face
  std::vector<uint32_t> quads;   // 4 per quad face, in the file's order (v0 v1 v2 v3 around it)
  size_t skippedFaces = 0;       // faces of fewer than 3 or more than 4 vertices (ignored, as pbrt-v4 does)
};

// Every face as triangles: the triangle faces, then each quad v0 v1 v2 v3 as v0 v1 v2 and v0 v2 v3
// (exact for planar quads; pbrt-v4 makes a bilinear patch of a quad, which a non-planar quad's two
// triangles approximate).
std::vector<uint32_t> triangles(const PlyMesh& m);
// The same, moved out of m (its indices and quads are left empty): no copy of a big mesh's indices.
std::vector<uint32_t> takeTriangles(PlyMesh& m);
// How many quads are not planar to 1e-5 of their size (so two triangles only approximate them).
size_t nonPlanarQuads(const PlyMesh& m);

// Upper bound of a (decompressed) PLY's size; larger files are refused before they are read.
inline constexpr uint64_t kMaxPlyBytes = uint64_t(4) << 30;

// Reads `path` (".gz" at the end: gzip). Throws std::runtime_error "path: message" (with the
// line for ASCII and header errors, the element and entry for data errors).
PlyMesh readPly(const std::string& path);
// Parses the bytes of a PLY file; `name` is the file name in messages.
PlyMesh parsePly(const std::string& name, std::string_view bytes);

}  // namespace sph::render::ply
