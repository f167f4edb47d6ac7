// Light selection by a bounding volume hierarchy over the lights, after Conty Estevez & Kulla
// 2018, "Importance Sampling of Many Lights with Adaptive Tree Splitting" (HPG), as pbrt-v4's
// BVHLightSampler does it (src/pbrt/lightsamplers.{h,cpp}, LightBounds in src/pbrt/lights.h):
// every node bounds its lights' positions (a box), their power phi and the directions they emit
// in (a cone of normals of half angle theta_o, widened by theta_e for the emission around each
// normal). From a shading point a traversal picks one child at a time with probability
// proportional to the children's importance (phi / d^2 times the bounds' cosine factors), so the
// probability of a light depends on the point: pmf() recomputes it by walking from its leaf up.
// Lights without a position (distant lights, the environment) are chosen apart, uniformly, with
// probability nInfinite / (nInfinite + 1), the tree taking the remaining share.
//
// Differences from pbrt-v4: the bounds are kept in float, not quantised (pbrt's
// CompactLightBounds); a split that would leave the tree deeper than kMaxDepth is made at the
// middle of the lights; the split's bucket unions are accumulated from both ends (pbrt-v4
// unites each side anew for every candidate; the cone union is not associative, so a side's
// cone may differ slightly, and stays a bound).
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "renderer/scene.h"
#include "renderer/vecmath.h"

namespace sph::render {

struct LightBounds {
  V3 lo{INFINITY}, hi{-INFINITY};  // box of the emitting points (lo > hi: empty)
  V3 w{0, 0, 1};                   // axis of the cone of emission normals
  float phi = 0;                   // power bound (0: empty)
  float cosTheta_o = 1;            // the normals' cone: half angle theta_o around w
  float cosTheta_e = 1;            // emission around each normal: up to theta_e
  bool twoSided = false;
  // pbrt-v4's LightBounds::Importance: an upper estimate of the light's contribution at p with
  // surface normal n (zero: no light inside the bounds can reach p).
  float importance(V3 p, V3 n) const;
};
// The bounds of both (pbrt-v4's Union of LightBounds: box union, the smallest cone holding both
// normal cones, the smaller cos theta_e).
LightBounds unite(const LightBounds& a, const LightBounds& b);

// The bounds of one light of the scene (an empty bounds for lights without a position).
LightBounds boundsOf(const Scene& s, const LightRef& l);

class LightBvh {
 public:
  explicit LightBvh(const Scene& s);

  struct Choice {
    uint32_t light = 0;  // index into Scene::lights
    float pmf = 0;       // 0: no light can reach the point
  };
  // One light for the shading point p (shading normal n) from the uniform number u.
  Choice sample(V3 p, V3 n, float u) const;
  // The probability with which sample(p, n, .) returns Scene::lights[light].
  float pmf(uint32_t light, V3 p, V3 n) const;

  size_t nodeCount() const { return nodes_.size(); }
  static constexpr int kMaxDepth = 64;

 private:
  // A node's bounds with the terms of the importance that do not depend on the shading point,
  // 48 bytes; the two children of a node are adjacent, so a traversal step reads one 96-byte run.
  struct Node {
    V3 centre, w;
    float radius = 0;  // half the box diagonal: the bounding sphere's radius
    float phi = 0, cosTheta_o = 1, sinTheta_o = 0, cosTheta_e = 1;
    uint32_t childOrLight : 30 = 0;  // interior: the first of its two children; leaf: the light
    uint32_t leaf : 1 = 0, twoSided : 1 = 0;
    float importance(V3 p, V3 n) const;
  };
  static Node nodeOf(const LightBounds& b);
  std::vector<Node> nodes_;          // root at 0, siblings adjacent
  std::vector<uint32_t> parent_;     // per node (for pmf's walk to the root)
  std::vector<uint32_t> infinite_;   // Scene::lights indices of the lights without a position
  std::vector<int32_t> leafOf_;      // per Scene::lights entry: its leaf, -1 infinite, -2 zero power
  float pInfinite_ = 0;

  using Entry = std::pair<uint32_t, LightBounds>;
  // Builds the subtree of lights[begin, end) depth first and returns its bounds.
  LightBounds build(std::vector<Entry>& lights, size_t begin, size_t end, uint32_t index, int depth);
  // The SAH-like split of pbrt-v4's buildBVH: the bucket boundary (12 buckets per axis over the
  // centroids) of least EvaluateCost; end if none is valid.
  size_t split(std::vector<Entry>& lights, size_t begin, size_t end) const;
};

}  // namespace sph::render
