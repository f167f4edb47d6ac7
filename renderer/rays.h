// Ray queries against the scene's Embree BVH and the surface point they return.
#pragma once
#include <embree3/rtcore.h>

#include <cmath>

#include "renderer/scene.h"
#include "renderer/vecmath.h"

namespace sph::render {

struct Hit {
  V3 p, ng, ns;  // ng: unit geometric normal (as stored); ns: unit shading normal (same side as ng)
  float t;
  float scale;  // magnitude of the data p was computed from: the ray-offset scale (vecmath.h)
  uint32_t material;
  // The triangle hit (null for spheres, disks and for triangles inside instances, which never
  // emit): solid-angle light pdfs.
  const Mesh::Face* face = nullptr;
  const Sphere* sphere = nullptr;    // the sphere hit (null otherwise): its cone pdf
  const Disk* disk = nullptr;        // the disk hit (null otherwise): its area pdf
  // Texture coordinates at p (only in variants with kTextures): the mesh's uv (pbrt-v4's default
  // corners without), the sphere's and the disk's parameterisation (Disk::surfaceUv); ShadingContext.
  tex::TexCoord uv{};
};

// The offset ray origins of a hit point on either side of its surface, each computed on first use
// (next-event estimation and the continuation ray usually leave on the same side).
class HitOrigins {
 public:
  HitOrigins(const Hit& h, V3 nGeo) : h_(h), n_(nGeo) {}
  [[gnu::always_inline]] V3 get(bool up) {
    if (!have_[up]) o_[up] = offsetRayOrigin(h_.p, up ? n_ : -n_, h_.scale), have_[up] = true;
    return o_[up];
  }

 private:
  const Hit& h_;
  V3 n_;
  V3 o_[2];
  bool have_[2] = {false, false};
};

// F: the effect bits of the integrator variant (kSpheres, kDisks, kShadingNormals matter here).
template <uint32_t F>
class RayQuery {
 public:
  explicit RayQuery(const Scene& s) : s_(s) {}

  bool intersect(V3 o, V3 d, Hit& hit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = 0, rh.ray.tfar = INFINITY, rh.ray.time = 0, rh.ray.mask = ~0u, rh.ray.id = 0, rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s_.rtc, &ctx, &rh);
    return toHit(rh, hit);
  }

  // The closest hits of n <= kPacket rays in one packet query: for coherent rays (the camera
  // rays of one pixel's samples start at one point and pass through one pixel) one traversal of
  // the BVH serves all of them. Each ray's hit is the single-ray query's, bit for bit (Embree's
  // packet and single-ray triangle tests evaluate the same expressions per ray; tests RayPackets
  // and GoldenImages check it). Triangles and instances only: the user geometry (spheres, disks)
  // takes single rays. found[j]: ray j hit something.
  static constexpr int kPacket = 8;
  void intersectPacket(const V3* o, const V3* d, int n, Hit* hit, bool* found) const {
    alignas(32) int valid[kPacket];
    alignas(32) RTCRayHit8 rh;
    for (int j = 0; j < kPacket; ++j) {
      const int k = j < n ? j : 0;  // idle lanes repeat ray 0 (finite data; masked off by `valid`)
      valid[j] = j < n ? -1 : 0;
      rh.ray.org_x[j] = o[k].x, rh.ray.org_y[j] = o[k].y, rh.ray.org_z[j] = o[k].z;
      rh.ray.dir_x[j] = d[k].x, rh.ray.dir_y[j] = d[k].y, rh.ray.dir_z[j] = d[k].z;
      rh.ray.tnear[j] = 0, rh.ray.tfar[j] = INFINITY, rh.ray.time[j] = 0, rh.ray.mask[j] = ~0u, rh.ray.id[j] = 0;
      rh.ray.flags[j] = 0;
      rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][j] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect8(valid, s_.rtc, &ctx, &rh);
    for (int j = 0; j < n; ++j) {
      RTCRayHit one;
      one.ray.tfar = rh.ray.tfar[j];
      one.hit.Ng_x = rh.hit.Ng_x[j], one.hit.Ng_y = rh.hit.Ng_y[j], one.hit.Ng_z = rh.hit.Ng_z[j];
      one.hit.u = rh.hit.u[j], one.hit.v = rh.hit.v[j];
      one.hit.primID = rh.hit.primID[j], one.hit.geomID = rh.hit.geomID[j], one.hit.instID[0] = rh.hit.instID[0][j];
      found[j] = toHit(one, hit[j]);
    }
  }

  // The surface point of a single-ray query's result (false: the ray missed).
  bool toHit(const RTCRayHit& rh, Hit& hit) const {
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) return instanceHit(rh, hit);
    if constexpr ((F & kSpheres) != 0) {
      if (rh.hit.geomID == s_.sphereGeomId) {
        const Sphere& sp = s_.spheres[rh.hit.primID];
        // Reproject onto the surface: removes the error of o + t d along the ray.
        const V3 n = normalize(V3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
        hit.p = sp.center + sp.radius * n;
        hit.scale = sp.offsetScale();
        hit.ng = hit.ns = n;
        hit.material = sp.material;
        hit.face = nullptr;
        hit.sphere = &sp;
        hit.disk = nullptr;
        if constexpr ((F & kTextures) != 0) hit.uv = sp.uvAt(n);
        return true;
      }
    }
    if constexpr ((F & kDisks) != 0) {
      if (rh.hit.geomID == s_.diskGeomId) {
        const Disk& dk = s_.disks[rh.hit.primID];
        // The object point (x, y) the intersection left in u, v, put on the disk's plane: removes
        // the error of o + t d along the ray.
        hit.p = dk.pointAt(rh.hit.u, rh.hit.v);
        hit.scale = dk.scale;
        hit.ng = hit.ns = dk.n;
        hit.material = dk.material;
        hit.face = nullptr;
        hit.sphere = nullptr;
        hit.disk = &dk;
        if constexpr ((F & kTextures) != 0) dk.surfaceUv(rh.hit.u, rh.hit.v, hit.uv.u, hit.uv.v);
        return true;
      }
    }
    const Mesh& m = s_.meshes[rh.hit.geomID];
    const uint32_t prim = rh.hit.primID;
    Mesh::Face computed;
    const Mesh::Face& face = faceOf(m, prim, computed);
    const float u = rh.hit.u, v = rh.hit.v, w = 1.0f - u - v;
    // Barycentric point: accurate to a few ulps of the vertices, unlike o + t d.
    hit.p = w * face.p0 + u * face.p1 + v * face.p2;
    hit.scale = face.scale;
    hit.ng = face.n;
    hit.ns = hit.ng;
    hit.face = m.faces.empty() ? nullptr : &face;
    hit.sphere = nullptr;
    hit.disk = nullptr;
    if constexpr ((F & kTextures) != 0) hit.uv = meshUv(m, prim, u, v);
    if ((F & kShadingNormals) && !m.normals.empty()) {
      const uint32_t i0 = m.indices[size_t(3) * prim], i1 = m.indices[size_t(3) * prim + 1], i2 = m.indices[size_t(3) * prim + 2];
      const V3 n = w * m.normals[i0] + u * m.normals[i1] + v * m.normals[i2];
      const float len = length(n);
      if (len > 0) {
        hit.ns = n * (1.0f / len);
        if (dot(hit.ns, hit.ng) < 0) hit.ns = -hit.ns;  // shading normal on the side of ng
      }
    }
    hit.material = m.materials[prim];
    return true;
  }

  // The texture coordinates at barycentrics (u, v) of triangle prim (Embree's: the weights of its
  // second and third corners).
  static tex::TexCoord meshUv(const Mesh& m, uint32_t prim, float u, float v) {
    if (m.uvs.empty()) return {u + v, v};  // corners (0,0), (1,0), (1,1): pbrt-v4's default
    const tex::TexCoord* c = &m.uvs[size_t(3) * prim];
    const float w = 1.0f - u - v;
    return {w * c[0].u + u * c[1].u + v * c[2].u, w * c[0].v + u * c[1].v + v * c[2].v};
  }

  bool occluded(V3 o, V3 d, float tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
    r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
    r.tnear = 0, r.tfar = tfar, r.time = 0, r.mask = ~0u, r.id = 0, r.flags = 0;
    rtcOccluded1(s_.rtc, &ctx, &r);
    return r.tfar < 0;
  }

 private:
  const Scene& s_;

  // The triangle's cached Face, or the same floats computed into `computed` (big meshes, see Mesh).
  [[gnu::always_inline]] static const Mesh::Face& faceOf(const Mesh& m, uint32_t prim, Mesh::Face& computed) {
    if (!m.faces.empty()) return m.faces[prim];
    computed = m.faceOf(prim);
    return computed;
  }

  // A triangle of a prototype placed by an instance: the point and normals computed in
  // prototype space (as for a scene mesh), then mapped to the world (normals by the inverse
  // transpose, so a non-uniform scale keeps them perpendicular to the surface).
  bool instanceHit(const RTCRayHit& rh, Hit& hit) const {
    const Instance& in = s_.instances[rh.hit.instID[0] - s_.firstInstanceGeomId];
    const Mesh& m = s_.prototypes[in.prototype].meshes[rh.hit.geomID];
    const uint32_t prim = rh.hit.primID;
    Mesh::Face computed;
    const Mesh::Face& face = faceOf(m, prim, computed);
    const float u = rh.hit.u, v = rh.hit.v, w = 1.0f - u - v;
    hit.p = in.point(w * face.p0 + u * face.p1 + v * face.p2);
    hit.scale = in.offsetScale(face.scale);
    hit.ng = normalize(in.normal(face.n));
    hit.ns = hit.ng;
    hit.face = nullptr;
    hit.sphere = nullptr;
    hit.disk = nullptr;
    if constexpr ((F & kTextures) != 0) hit.uv = meshUv(m, prim, u, v);
    if ((F & kShadingNormals) && !m.normals.empty()) {
      const uint32_t i0 = m.indices[size_t(3) * prim], i1 = m.indices[size_t(3) * prim + 1], i2 = m.indices[size_t(3) * prim + 2];
      const V3 n = in.normal(w * m.normals[i0] + u * m.normals[i1] + v * m.normals[i2]);
      const float len = length(n);
      if (len > 0) {
        hit.ns = n * (1.0f / len);
        if (dot(hit.ns, hit.ng) < 0) hit.ns = -hit.ns;
      }
    }
    hit.material = m.materials[prim];
    return true;
  }
};

}  // namespace sph::render
