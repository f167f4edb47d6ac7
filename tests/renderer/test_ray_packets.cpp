// Packet ray queries (RayQuery::intersectPacket, the render loop's camera rays) against the
// single-ray query: every field of every hit bit for bit, for full and partial packets, coherent
// and incoherent rays, misses, scene meshes and instances.
#include <bit>
#include <random>

#include "renderer/rays.h"
#include "renderer/scene.h"
#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

uint32_t bits(float x) { return std::bit_cast<uint32_t>(x); }

void expectSameHit(const Hit& a, const Hit& b, int ray) {
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(bits(a.p[c]), bits(b.p[c])) << "ray " << ray << " p[" << c << "]";
    EXPECT_EQ(bits(a.ng[c]), bits(b.ng[c])) << "ray " << ray << " ng[" << c << "]";
    EXPECT_EQ(bits(a.ns[c]), bits(b.ns[c])) << "ray " << ray << " ns[" << c << "]";
  }
  EXPECT_EQ(bits(a.t), bits(b.t)) << "ray " << ray;
  EXPECT_EQ(bits(a.scale), bits(b.scale)) << "ray " << ray;
  EXPECT_EQ(a.material, b.material) << "ray " << ray;
  EXPECT_EQ(a.face, b.face) << "ray " << ray;
}

// Groups of 1..8 rays (every packet fill) from `origin(k)` in directions `dir(k)`; returns the
// number of hits, so that a test can require both hits and misses.
template <class Origin, class Dir>
int comparePackets(const Scene& s, int rays, Origin origin, Dir dir) {
  const RayQuery<kAllEffects> q(s);
  constexpr int kP = RayQuery<kAllEffects>::kPacket;
  int k = 0, hits = 0;
  for (int n = 1; k < rays; n = n % kP + 1) {
    V3 o[kP], d[kP];
    for (int j = 0; j < n; ++j, ++k) o[j] = origin(k), d[j] = dir(k);
    Hit packet[kP];
    bool found[kP];
    q.intersectPacket(o, d, n, packet, found);
    for (int j = 0; j < n; ++j) {
      Hit single;
      const bool hit = q.intersect(o[j], d[j], single);
      EXPECT_EQ(found[j], hit) << "ray " << k - n + j;
      if (hit && found[j]) expectSameHit(packet[j], single, k - n + j), ++hits;
    }
  }
  return hits;
}

V3 uniformDirection(std::mt19937& rng) {
  std::normal_distribution<float> g;
  return normalize(V3(g(rng), g(rng), g(rng)));
}

TEST(RayPackets, CameraRaysAndIncoherentRaysHitAsSingleRays) {
  const auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0, 1);
  const V3 eye = s->camera.position, ahead = normalize(s->camera.lookAt - eye);
  // Coherent: a narrow cone around the view direction, as the samples of one pixel.
  const int coherent = comparePackets(
      *s, 4000, [&](int) { return eye; },
      [&](int) { return normalize(ahead + 0.3f * V3(unit(rng) - 0.5f, unit(rng) - 0.5f, 0)); });
  EXPECT_GT(coherent, 3000);
  // Incoherent: from random points of the scene's box in random directions.
  V3 lo(INFINITY), hi(-INFINITY);
  for (const Mesh& m : s->meshes)
    for (const V3& p : m.positions) lo = vmin(lo, p), hi = vmax(hi, p);
  const int incoherent = comparePackets(
      *s, 4000, [&](int) { return lo + V3(unit(rng), unit(rng), unit(rng)) * (hi - lo); },
      [&](int) { return uniformDirection(rng); });
  EXPECT_GT(incoherent, 1000);
  // Away from the scene: all miss.
  EXPECT_EQ(comparePackets(*s, 64, [&](int) { return hi + V3(10.0f); }, [&](int) { return V3(0.f, 0.f, 1.f); }), 0);
}

TEST(RayPackets, InstanceHitsAsSingleRays) {
  const auto dir = tempDir();
  writeText(dir / "instances.json", R"({
  "image": {"width": 16, "height": 16},
  "camera": {"position": [0, 3, 9], "look_at": [0, 0.8, 0], "up": [0, 1, 0], "fov": 40},
  "materials": {"grey": {"diffuse": 0.6}, "red": {"diffuse": [0.8, 0.2, 0.2]}},
  "lights": [{"type": "point", "position": [0, 4, 2], "intensity": [20, 20, 20]}],
  "prototypes": {"box": {"meshes": [{"material": "red",
    "vertices": [[-0.5,0,-0.5],[0.5,0,-0.5],[0.5,1,-0.5],[-0.5,1,-0.5],[-0.5,0,0.5],[0.5,0,0.5],[0.5,1,0.5],[-0.5,1,0.5]],
    "triangles": [[0,1,2,3],[4,5,6,7],[0,1,5,4],[3,2,6,7],[0,3,7,4],[1,2,6,5]]}]}},
  "meshes": [{"material": "grey", "vertices": [[-6,0,-6],[-6,0,6],[6,0,6],[6,0,-6]], "triangles": [[0,1,2,3]]}],
  "instances": [{"prototype": "box", "translate": [-2, 0, 0.5], "scale": [1, 1.6, 0.7]},
                {"prototype": "box", "translate": [0.3, 0, -0.5], "rotate": [35, 0, 1, 0]},
                {"prototype": "box", "matrix": [[0.75, 0, 0.2, 2.2], [0, 1, 0, 0], [0.3, 0, 1.2, 0.8]]}]
})");
  const auto s = loadScene(dir / "instances.json");
  ASSERT_EQ(s->instances.size(), 3u);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> unit(0, 1);
  const V3 eye = s->camera.position;
  // Towards the boxes (the instances) and the floor around them.
  const int hits = comparePackets(
      *s, 4000, [&](int) { return eye; },
      [&](int) { return normalize(V3(4 * unit(rng) - 2, 1.5f * unit(rng), 0) - eye); });
  EXPECT_GT(hits, 3000);
}

}  // namespace
}  // namespace sph::test::renderer
