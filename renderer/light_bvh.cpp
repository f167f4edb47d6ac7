// The light BVH (see light_bvh.h): per-light bounds, their union, the importance of a node from a
// shading point, the bucketed split, sampling and the pmf of a given light.
#include "renderer/light_bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace sph::render {

namespace {

float safeSqrt(float x) { return std::sqrt(std::max(0.0f, x)); }
float safeAcos(float x) { return std::acos(std::clamp(x, -1.0f, 1.0f)); }
float sqr(float x) { return x * x; }
V3 centre(const LightBounds& b) { return 0.5f * (b.lo + b.hi); }
float surfaceArea(const LightBounds& b) {
  const V3 d = b.hi - b.lo;
  return 2 * (d.x * d.y + d.x * d.z + d.y * d.z);
}

// Angle between unit vectors without the precision loss of acos near 0 and pi (pbrt-v4's
// AngleBetween).
float angleBetween(V3 a, V3 b) {
  if (dot(a, b) < 0) return kPi - 2 * std::asin(std::min(1.0f, length(a + b) / 2));
  return 2 * std::asin(std::min(1.0f, length(b - a) / 2));
}

// The smallest cone holding the cones (a, cos theta_a) and (b, cos theta_b) (pbrt-v4's Union of
// DirectionCone); cos = -1: every direction.
std::pair<V3, float> uniteCones(V3 a, float cosA, V3 b, float cosB) {
  if (cosA == -1) return {a, cosA};  // every direction already (the general case returns it too)
  if (cosB == -1) return {b, cosB};
  const float thetaA = safeAcos(cosA), thetaB = safeAcos(cosB), thetaD = angleBetween(a, b);
  if (std::min(thetaD + thetaB, kPi) <= thetaA) return {a, cosA};
  if (std::min(thetaD + thetaA, kPi) <= thetaB) return {b, cosB};
  const float thetaO = (thetaA + thetaD + thetaB) / 2;
  if (thetaO >= kPi) return {{0, 0, 1}, -1.0f};
  const V3 axis = cross(a, b);
  if (dot(axis, axis) == 0) return {{0, 0, 1}, -1.0f};
  // a rotated by thetaO - thetaA about the axis (a is perpendicular to it: Rodrigues' formula
  // without its last term).
  const float r = thetaO - thetaA;
  const V3 w = std::cos(r) * a + std::sin(r) * cross(normalize(axis), a);
  return {normalize(w), std::cos(thetaO)};
}

// pbrt-v4's EvaluateCost: power x the solid-angle measure M_omega of the bounds' cones x the box
// area, with Kr penalising thin splits along a short axis of the node's box.
float evaluateCost(const LightBounds& b, const LightBounds& node, int dim) {
  const float thetaO = safeAcos(b.cosTheta_o), thetaE = safeAcos(b.cosTheta_e);
  const float thetaW = std::min(thetaO + thetaE, kPi);
  const float sinThetaO = safeSqrt(1 - sqr(b.cosTheta_o));
  const float mOmega = 2 * kPi * (1 - b.cosTheta_o) +
                       kPi / 2 * (2 * thetaW * sinThetaO - std::cos(thetaO - 2 * thetaW) - 2 * thetaO * sinThetaO + b.cosTheta_o);
  const V3 d = node.hi - node.lo;
  const float kr = maxComp(d) / d[dim];
  return b.phi * mOmega * kr * surfaceArea(b);
}

// cos(theta_a - theta_b) clamped to 1 when theta_a < theta_b, and the matching sine (pbrt-v4).
float cosSubClamped(float sinA, float cosA, float sinB, float cosB) {
  return cosA > cosB ? 1.0f : cosA * cosB + sinA * sinB;
}
float sinSubClamped(float sinA, float cosA, float sinB, float cosB) {
  return cosA > cosB ? 0.0f : sinA * cosB - cosA * sinB;
}

const float kCosHalfPi = std::cos(kPi / 2);  // pbrt-v4's cos theta_e of area and point lights

LightBounds pointBounds(V3 p, V3 w, float phi, float cosO, float cosE, bool twoSided) {
  return {p, p, w, phi, cosO, cosE, twoSided};
}


// pbrt-v4's LightBounds::Importance on the precomputed terms of a node. The sines of theta_b and
// theta_w come from r^2 / d^2 and cos theta_w directly (the same values as pbrt-v4's, one square
// root fewer), and a cone of every direction (cos theta_o = -1: spheres, point lights and every
// node above one) skips the angle to w, whose theta' is 0 then.
float importanceOf(V3 pc, V3 w, float radius, float phi, float cosThetaO, float sinThetaO, float cosThetaE,
                   bool twoSided, V3 p, V3 n) {
  const V3 d = p - pc;
  const float dc2 = dot(d, d), r2 = radius * radius;
  if (!(dc2 > 0)) return 0;  // p at a point light's position: no finite estimate
  const float d2 = std::max(dc2, radius);  // pbrt-v4 clamps d^2 by half the diagonal's length
  const V3 wi = d * (1.0f / std::sqrt(dc2));
  // The cone of directions from p that the bounding sphere of the box subtends.
  const bool inside = dc2 < r2;
  const float sinThetaB = inside ? 0.0f : std::sqrt(r2 / dc2), cosThetaB = inside ? -1.0f : safeSqrt(1 - r2 / dc2);
  float cosThetaP = 1;
  if (cosThetaO > -1) {
    float cosThetaW = dot(w, wi);
    if (twoSided) cosThetaW = std::fabs(cosThetaW);
    const float sinThetaW = safeSqrt(1 - sqr(cosThetaW));
    // theta' = max(0, theta_w - theta_o - theta_b): the smallest angle between the direction to p
    // and an emission normal inside the bounds.
    const float cosThetaX = cosSubClamped(sinThetaW, cosThetaW, sinThetaO, cosThetaO);
    const float sinThetaX = sinSubClamped(sinThetaW, cosThetaW, sinThetaO, cosThetaO);
    cosThetaP = cosSubClamped(sinThetaX, cosThetaX, sinThetaB, cosThetaB);
  }
  if (cosThetaP <= cosThetaE) return 0;
  float imp = phi * cosThetaP / d2;
  // The surface's cosine, at its largest over the bounds.
  const float cosThetaI = std::fabs(dot(wi, n));
  const float sinThetaI = safeSqrt(1 - sqr(cosThetaI));
  imp *= cosSubClamped(sinThetaI, cosThetaI, sinThetaB, cosThetaB);
  return imp > 0 ? imp : 0.0f;
}

}  // namespace

float LightBounds::importance(V3 p, V3 n) const {
  return importanceOf(centre(*this), w, length(hi - lo) / 2, phi, cosTheta_o, safeSqrt(1 - sqr(cosTheta_o)), cosTheta_e,
                      twoSided, p, n);
}

float LightBvh::Node::importance(V3 p, V3 n) const {
  return importanceOf(centre, w, radius, phi, cosTheta_o, sinTheta_o, cosTheta_e, twoSided, p, n);
}

LightBvh::Node LightBvh::nodeOf(const LightBounds& b) {
  Node nd;
  nd.centre = centre(b), nd.w = b.w;
  nd.radius = length(b.hi - b.lo) / 2;
  nd.phi = b.phi, nd.cosTheta_o = b.cosTheta_o, nd.sinTheta_o = safeSqrt(1 - sqr(b.cosTheta_o));
  nd.cosTheta_e = b.cosTheta_e, nd.twoSided = b.twoSided;
  return nd;
}

LightBounds unite(const LightBounds& a, const LightBounds& b) {
  if (a.phi == 0) return b;
  if (b.phi == 0) return a;
  const auto [w, cosO] = uniteCones(a.w, a.cosTheta_o, b.w, b.cosTheta_o);
  return {vmin(a.lo, b.lo), vmax(a.hi, b.hi), w, a.phi + b.phi, cosO, std::min(a.cosTheta_e, b.cosTheta_e),
          a.twoSided || b.twoSided};
}

// pbrt-v4's Bounds() of each light: DiffuseAreaLight (phi = pi L A, doubled for two-sided
// emitters, which every emitter here is; the shape's normal cone: the triangle's or disk's
// normal, all directions for a sphere), PointLight and SpotLight (phi = 4 pi I). Max component of
// L or I as pbrt-v4's MaxValue().
LightBounds boundsOf(const Scene& s, const LightRef& l) {
  switch (l.kind) {
    case LightRef::Triangle: {
      const Mesh& m = s.meshes[l.a];
      const Mesh::Face& f = m.faces[l.b];
      const float phi = 2 * kPi * maxComp(s.materials[m.materials[l.b]].emission) * f.area;
      return {vmin(f.p0, vmin(f.p1, f.p2)), vmax(f.p0, vmax(f.p1, f.p2)), f.n, phi, 1.0f, kCosHalfPi, true};
    }
    case LightRef::SphereL: {
      const Sphere& sp = s.spheres[l.a];
      const float phi = 2 * kPi * maxComp(s.materials[sp.material].emission) * 4 * kPi * sp.radius * sp.radius;
      return {sp.center - V3(sp.radius), sp.center + V3(sp.radius), {0, 0, 1}, phi, -1.0f, kCosHalfPi, true};
    }
    case LightRef::DiskL: {  // as a triangle: its bounds and normal
      const Disk& dk = s.disks[l.a];
      const float phi = 2 * kPi * maxComp(s.materials[dk.material].emission) * dk.area;
      return {dk.lo, dk.hi, dk.n, phi, 1.0f, kCosHalfPi, true};
    }
    case LightRef::Point:
      return pointBounds(s.pointLights[l.a].position, {0, 0, 1}, 4 * kPi * maxComp(s.pointLights[l.a].intensity), -1.0f,
                         kCosHalfPi, false);
    case LightRef::Spot: {
      const SpotLight& sl = s.spotLights[l.a];
      float cosE = std::cos(std::acos(sl.cosFalloffEnd) - std::acos(sl.cosFalloffStart));
      // pbrt-v4's slop: rounding in the importance's cos theta' must not cut the fading ring.
      if (cosE == 1 && sl.cosFalloffEnd != sl.cosFalloffStart) cosE = 0.999f;
      return pointBounds(sl.position, sl.axis, 4 * kPi * maxComp(sl.intensity), sl.cosFalloffStart, cosE, false);
    }
    case LightRef::Distant:
    case LightRef::Env: break;
  }
  return {};
}

LightBvh::LightBvh(const Scene& s) {
  static_assert(sizeof(Node) == 48);
  leafOf_.assign(s.lights.size(), -2);
  std::vector<Entry> bounded;
  for (uint32_t i = 0; i < s.lights.size(); ++i) {
    const LightRef& l = s.lights[i];
    if (l.kind == LightRef::Distant || l.kind == LightRef::Env) {
      infinite_.push_back(i);
      leafOf_[i] = -1;
      continue;
    }
    const LightBounds b = boundsOf(s, l);
    if (b.phi > 0) bounded.push_back({i, b});
  }
  if (bounded.size() >= (size_t(1) << 29)) throw std::runtime_error("light BVH: more than 2^29 lights");
  if (!bounded.empty()) {
    nodes_.reserve(2 * bounded.size() - 1);
    nodes_.emplace_back(), parent_.push_back(0);
    build(bounded, 0, bounded.size(), 0, 0);
  }
  const size_t choices = infinite_.size() + (nodes_.empty() ? 0 : 1);
  pInfinite_ = choices > 0 ? float(infinite_.size()) / float(choices) : 0.0f;
}

LightBounds LightBvh::build(std::vector<Entry>& lights, size_t begin, size_t end, uint32_t index, int depth) {
  if (end - begin == 1) {
    nodes_[index] = nodeOf(lights[begin].second);
    nodes_[index].leaf = 1, nodes_[index].childOrLight = lights[begin].first;
    leafOf_[lights[begin].first] = int32_t(index);
    return lights[begin].second;
  }
  size_t mid = depth < kMaxDepth ? split(lights, begin, end) : end;
  if (mid == begin || mid >= end) mid = (begin + end) / 2;
  const uint32_t first = uint32_t(nodes_.size());
  nodes_.resize(first + 2), parent_.resize(first + 2, index);
  const LightBounds b0 = build(lights, begin, mid, first, depth + 1);
  const LightBounds b = unite(b0, build(lights, mid, end, first + 1, depth + 1));
  nodes_[index] = nodeOf(b);
  nodes_[index].childOrLight = first;
  return b;
}

size_t LightBvh::split(std::vector<Entry>& lights, size_t begin, size_t end) const {
  constexpr int kBuckets = 12;
  LightBounds all, centroids;  // boxes only: the cost needs the node's box, not its cone
  for (size_t i = begin; i < end; ++i) {
    all.lo = vmin(all.lo, lights[i].second.lo), all.hi = vmax(all.hi, lights[i].second.hi);
    const V3 c = centre(lights[i].second);
    centroids.lo = vmin(centroids.lo, c), centroids.hi = vmax(centroids.hi, c);
  }
  float minCost = INFINITY;
  int bestDim = -1, bestBucket = -1;
  auto bucketOf = [&](const LightBounds& b, int dim) {
    const float t = (centre(b)[dim] - centroids.lo[dim]) / (centroids.hi[dim] - centroids.lo[dim]);
    return std::clamp(int(kBuckets * t), 0, kBuckets - 1);
  };
  for (int dim = 0; dim < 3; ++dim) {
    if (centroids.hi[dim] == centroids.lo[dim]) continue;
    std::array<LightBounds, kBuckets> bucket{};
    for (size_t i = begin; i < end; ++i) {
      LightBounds& b = bucket[size_t(bucketOf(lights[i].second, dim))];
      b = unite(b, lights[i].second);
    }
    // Cost of the split after bucket i; a side with no light is not a split. The buckets' unions
    // from the left and from the right (pbrt-v4 unites each side anew for every i).
    std::array<LightBounds, kBuckets> below{}, above{};
    for (int i = 0; i < kBuckets; ++i) below[size_t(i)] = unite(i ? below[size_t(i - 1)] : LightBounds{}, bucket[size_t(i)]);
    for (int i = kBuckets - 1; i >= 0; --i)
      above[size_t(i)] = unite(bucket[size_t(i)], i + 1 < kBuckets ? above[size_t(i) + 1] : LightBounds{});
    for (int i = 0; i < kBuckets - 1; ++i) {
      const LightBounds &b0 = below[size_t(i)], &b1 = above[size_t(i) + 1];
      if (b0.phi == 0 || b1.phi == 0) continue;
      const float cost = evaluateCost(b0, all, dim) + evaluateCost(b1, all, dim);
      if (cost > 0 && cost < minCost) minCost = cost, bestDim = dim, bestBucket = i;
    }
  }
  if (bestDim < 0) return end;
  const auto midIt = std::partition(lights.begin() + std::ptrdiff_t(begin), lights.begin() + std::ptrdiff_t(end),
                                    [&](const Entry& e) { return bucketOf(e.second, bestDim) <= bestBucket; });
  return size_t(midIt - lights.begin());
}

LightBvh::Choice LightBvh::sample(V3 p, V3 n, float u) const {
  constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;
  if (u < pInfinite_) {
    const size_t k = std::min(size_t(u / pInfinite_ * float(infinite_.size())), infinite_.size() - 1);
    return {infinite_[k], pInfinite_ / float(infinite_.size())};
  }
  if (nodes_.empty()) return {};
  u = std::min((u - pInfinite_) / (1 - pInfinite_), kOneMinusEpsilon);
  float pmf = 1 - pInfinite_;
  uint32_t node = 0;
  float chosen = nodes_.size() == 1 ? nodes_[0].importance(p, n) : 0;  // the chosen node's importance
  while (!nodes_[node].leaf) {
    const uint32_t c0 = nodes_[node].childOrLight;
    const float i0 = nodes_[c0].importance(p, n), i1 = nodes_[c0 + 1].importance(p, n);
    if (i0 == 0 && i1 == 0) return {};
    const float p0 = i0 / (i0 + i1);
    if (u < p0) {
      u = std::min(u / p0, kOneMinusEpsilon);
      pmf *= p0;
      node = c0, chosen = i0;
    } else {
      u = std::min((u - p0) / (1 - p0), kOneMinusEpsilon);
      pmf *= i1 / (i0 + i1);
      node = c0 + 1, chosen = i1;
    }
  }
  if (!(chosen > 0)) return {};
  return {nodes_[node].childOrLight, pmf};
}

float LightBvh::pmf(uint32_t light, V3 p, V3 n) const {
  const int32_t leaf = leafOf_[light];
  if (leaf == -1) return pInfinite_ / float(infinite_.size());
  if (leaf < 0 || !(nodes_[size_t(leaf)].importance(p, n) > 0)) return 0;
  float pmf = 1 - pInfinite_;
  for (uint32_t node = uint32_t(leaf); node != 0;) {
    const uint32_t parent = parent_[node], c0 = nodes_[parent].childOrLight;
    const float i0 = nodes_[c0].importance(p, n), i1 = nodes_[c0 + 1].importance(p, n);
    pmf *= (node == c0 ? i0 : i1) / (i0 + i1);
    node = parent;
  }
  return pmf;
}

}  // namespace sph::render
