// Loop subdivision (loop_subdiv.h) on an index-based mesh: per face its vertices and its
// neighbour across each edge, rebuilt from the faces after every level. The rules and the one-ring
// order (which fixes the normals' orientation) are pbrt-v4's (src/pbrt/util/loopsubdiv.cpp).
#include "renderer/readers/loop_subdiv.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace sph::render {

namespace {

struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator*(double s, D3 a) { return {s * a.x, s * a.y, s * a.z}; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

constexpr int next(int i) { return (i + 1) % 3; }
constexpr int prev(int i) { return (i + 2) % 3; }

double beta(int valence) { return valence == 3 ? 3.0 / 16.0 : 3.0 / (8.0 * valence); }
double loopGamma(int valence) { return 1.0 / (valence + 3.0 / (8.0 * beta(valence))); }

// A mesh level: faces' vertices, faces' neighbours across edge k = (v[k], v[k+1]) (-1: none),
// and per vertex one face using it and whether it lies on the boundary.
struct Level {
  std::vector<D3> p;
  std::vector<std::array<uint32_t, 3>> fv;
  std::vector<std::array<int64_t, 3>> fn;
  std::vector<int64_t> start;
  std::vector<uint8_t> boundary;

  int vnum(size_t f, uint32_t v) const { return fv[f][0] == v ? 0 : fv[f][1] == v ? 1 : 2; }
  int64_t nextFace(size_t f, uint32_t v) const { return fn[f][size_t(vnum(f, v))]; }
  int64_t prevFace(size_t f, uint32_t v) const { return fn[f][size_t(prev(vnum(f, v)))]; }
  uint32_t nextVert(size_t f, uint32_t v) const { return fv[f][size_t(next(vnum(f, v)))]; }
  uint32_t prevVert(size_t f, uint32_t v) const { return fv[f][size_t(prev(vnum(f, v)))]; }

  // pbrt-v4's SDVertex::oneRing: around an interior vertex from its start face on; for a boundary
  // vertex from the face at one end of its fan, so ring[0] and ring.back() are its boundary
  // neighbours.
  void oneRing(uint32_t v, std::vector<uint32_t>& ring) const {
    ring.clear();
    size_t f = size_t(start[v]);
    if (!boundary[v]) {
      do {
        ring.push_back(nextVert(f, v));
        f = size_t(nextFace(f, v));
      } while (f != size_t(start[v]));
      return;
    }
    for (int64_t g; (g = nextFace(f, v)) >= 0;) f = size_t(g);
    ring.push_back(nextVert(f, v));
    for (int64_t g = int64_t(f); g >= 0; g = prevFace(size_t(g), v)) ring.push_back(prevVert(size_t(g), v));
  }
};

uint64_t edgeKey(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }

std::string edgeName(uint32_t a, uint32_t b) { return std::to_string(a) + "-" + std::to_string(b); }

// Neighbours, start faces and boundary flags of lv.fv; checks that the mesh is a manifold with
// consistently wound faces (every vertex's faces one fan). The directed edges are sorted rather
// than hashed: 16 bytes per edge.
void buildTopology(Level& lv) {
  const size_t nf = lv.fv.size(), nv = lv.p.size();
  std::vector<std::pair<uint64_t, int64_t>> directed;  // ((a, b), 3 face + k)
  directed.reserve(3 * nf);
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) directed.push_back({edgeKey(lv.fv[f][size_t(k)], lv.fv[f][size_t(next(k))]), int64_t(3 * f) + k});
  std::sort(directed.begin(), directed.end());
  for (size_t i = 1; i < directed.size(); ++i)
    if (directed[i].first == directed[i - 1].first)
      throw std::invalid_argument("edge " + edgeName(uint32_t(directed[i].first >> 32), uint32_t(directed[i].first)) +
                                  " is used twice in the same direction (a non-manifold edge or faces wound inconsistently)");
  const auto find = [&](uint64_t key) -> int64_t {
    const auto it = std::lower_bound(directed.begin(), directed.end(), std::make_pair(key, int64_t(-1)));
    return it != directed.end() && it->first == key ? it->second : -1;
  };
  lv.fn.assign(nf, {-1, -1, -1});
  lv.start.assign(nv, -1);
  std::vector<uint32_t> incident(nv, 0);
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = lv.fv[f][size_t(k)], b = lv.fv[f][size_t(next(k))];
      if (const int64_t g = find(edgeKey(b, a)); g >= 0) lv.fn[f][size_t(k)] = g / 3;
      lv.start[a] = int64_t(f);
      ++incident[a];
    }
  lv.boundary.assign(nv, 0);
  for (uint32_t v = 0; v < nv; ++v) {
    // Walk the fan forwards (and, if it opens, backwards): it must hold every face of v.
    size_t count = 1;
    int64_t f = lv.start[v];
    while ((f = lv.nextFace(size_t(f), v)) >= 0 && f != lv.start[v] && count <= incident[v]) ++count;
    if (f < 0) {
      lv.boundary[v] = 1;
      for (f = lv.start[v]; (f = lv.prevFace(size_t(f), v)) >= 0 && count <= incident[v];) ++count;
    }
    if (count != incident[v])
      throw std::invalid_argument("vertex " + std::to_string(v) + " is non-manifold (its faces form more than one fan)");
  }
}

// The valence of v: its ring's size (a boundary vertex has one more neighbour than faces).
D3 weightOneRing(const Level& lv, uint32_t v, const std::vector<uint32_t>& ring, double b) {
  D3 p = (1 - double(ring.size()) * b) * lv.p[v];
  for (uint32_t r : ring) p = p + b * lv.p[r];
  return p;
}
D3 weightBoundary(const Level& lv, uint32_t v, const std::vector<uint32_t>& ring, double b) {
  return (1 - 2 * b) * lv.p[v] + b * lv.p[ring.front()] + b * lv.p[ring.back()];
}

// One refinement: even vertices keep their indices, odd ones follow in the order their edges are
// met; face f becomes faces 4f .. 4f + 3 as pbrt-v4's children (three corners, then the middle).
Level refine(const Level& lv) {
  Level out;
  const size_t nv = lv.p.size(), nf = lv.fv.size();
  out.p.resize(nv);
  std::vector<uint32_t> ring;
  for (uint32_t v = 0; v < nv; ++v) {
    lv.oneRing(v, ring);
    out.p[v] = lv.boundary[v] ? weightBoundary(lv, v, ring, 1.0 / 8.0) : weightOneRing(lv, v, ring, beta(int(ring.size())));
  }
  // The odd vertex of each face edge: made by the first face (in order) that has the edge, which
  // is where pbrt-v4 makes it, so the vertex order is pbrt-v4's.
  std::vector<uint32_t> odd(3 * nf);
  out.fv.resize(4 * nf);
  for (size_t f = 0; f < nf; ++f) {
    uint32_t e[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = lv.fv[f][size_t(k)], b = lv.fv[f][size_t(next(k))];
      const int64_t g = lv.fn[f][size_t(k)];
      if (g >= 0 && size_t(g) < f) {
        e[k] = odd[3 * size_t(g) + size_t(lv.vnum(size_t(g), b))];  // the edge is (b, a) in g
      } else {
        e[k] = uint32_t(out.p.size());
        if (g < 0) {
          out.p.push_back(0.5 * lv.p[a] + 0.5 * lv.p[b]);
        } else {
          const uint32_t c = lv.fv[f][size_t(prev(k))], d = lv.fv[size_t(g)][size_t(next(lv.vnum(size_t(g), a)))];
          out.p.push_back((3.0 / 8.0) * lv.p[a] + (3.0 / 8.0) * lv.p[b] + (1.0 / 8.0) * lv.p[c] + (1.0 / 8.0) * lv.p[d]);
        }
      }
      odd[3 * f + size_t(k)] = e[k];
    }
    const auto& v = lv.fv[f];
    out.fv[4 * f] = {v[0], e[0], e[2]};
    out.fv[4 * f + 1] = {e[0], v[1], e[1]};
    out.fv[4 * f + 2] = {e[2], e[1], v[2]};
    out.fv[4 * f + 3] = {e[0], e[1], e[2]};
  }
  buildTopology(out);
  return out;
}

// pbrt-v4's limit tangents S, T of v (ring of limit positions) and the normal S x T.
D3 limitNormal(const Level& lv, uint32_t v, const std::vector<uint32_t>& ring) {
  const int k = int(ring.size());
  D3 S, T;
  const auto P = [&](int i) { return lv.p[ring[size_t(i)]]; };
  if (!lv.boundary[v]) {
    for (int j = 0; j < k; ++j) {
      S = S + std::cos(2 * std::numbers::pi * j / k) * P(j);
      T = T + std::sin(2 * std::numbers::pi * j / k) * P(j);
    }
    return cross(S, T);
  }
  S = P(k - 1) - P(0);
  const D3 p = lv.p[v];
  if (k == 2) T = P(0) + P(1) - 2 * p;
  else if (k == 3) T = P(1) - p;
  else if (k == 4) T = -1 * P(0) + 2 * P(1) + 2 * P(2) + -1 * P(3) + -2 * p;
  else {
    const double theta = std::numbers::pi / (k - 1);
    T = std::sin(theta) * (P(0) + P(k - 1));
    for (int j = 1; j < k - 1; ++j) T = T + ((2 * std::cos(theta) - 2) * std::sin(j * theta)) * P(j);
    T = -1 * T;
  }
  return cross(S, T);
}

}  // namespace

SubdividedMesh loopSubdivide(int levels, const std::vector<uint32_t>& indices, const std::vector<V3>& P,
                             size_t maxTriangles) {
  if (levels < 0) throw std::invalid_argument("levels must be >= 0");
  const size_t nf = indices.size() / 3;
  if (nf == 0) throw std::invalid_argument("no triangles");
  if (levels > 30 || (double(nf) * std::pow(4.0, levels) > double(maxTriangles)))
    throw std::invalid_argument(std::to_string(levels) + " levels of " + std::to_string(nf) + " triangles give more than " +
                                std::to_string(maxTriangles) + " triangles");
  // Only the vertices faces use take part (renumbered in the order of their first use).
  Level lv;
  std::vector<int64_t> remap(P.size(), -1);
  lv.fv.resize(nf);
  for (size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = indices[3 * f + size_t(k)];
      if (i >= P.size()) throw std::invalid_argument("vertex index " + std::to_string(i) + " out of range");
      if (remap[i] < 0) {
        remap[i] = int64_t(lv.p.size());
        lv.p.push_back({P[i].x, P[i].y, P[i].z});
      }
      lv.fv[f][size_t(k)] = uint32_t(remap[i]);
    }
  for (size_t f = 0; f < nf; ++f) {
    const auto& v = lv.fv[f];
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2])
      throw std::invalid_argument("triangle " + std::to_string(f) + " repeats a vertex");
  }
  buildTopology(lv);
  for (int l = 0; l < levels; ++l) lv = refine(lv);
  // The limit positions first (every ring then sees limit positions), then the limit normals.
  std::vector<D3> limit(lv.p.size());
  std::vector<uint32_t> ring;
  for (uint32_t v = 0; v < lv.p.size(); ++v) {
    lv.oneRing(v, ring);
    limit[v] = lv.boundary[v] ? weightBoundary(lv, v, ring, 1.0 / 5.0) : weightOneRing(lv, v, ring, loopGamma(int(ring.size())));
  }
  lv.p = std::move(limit);
  SubdividedMesh out;
  for (uint32_t v = 0; v < lv.p.size(); ++v) {
    lv.oneRing(v, ring);
    const D3 n = limitNormal(lv, v, ring), q = lv.p[v];
    out.positions.push_back({float(q.x), float(q.y), float(q.z)});
    out.normals.push_back({float(n.x), float(n.y), float(n.z)});
  }
  for (const auto& f : lv.fv) out.indices.insert(out.indices.end(), f.begin(), f.end());
  return out;
}

}  // namespace sph::render
