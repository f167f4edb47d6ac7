// Single-precision vector maths for the renderer's hot path (Embree works in float).
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace sph::render {

struct V3 {
  float x = 0, y = 0, z = 0;
  constexpr V3() = default;
  constexpr V3(float a, float b, float c) : x(a), y(b), z(c) {}
  constexpr explicit V3(float s) : x(s), y(s), z(s) {}
  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

constexpr V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
constexpr V3 operator*(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
constexpr V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
constexpr V3 operator*(V3 a, float s) { return {s * a.x, s * a.y, s * a.z}; }
constexpr V3 operator/(V3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
constexpr V3& operator+=(V3& a, V3 b) { return a = a + b; }
constexpr V3& operator*=(V3& a, V3 b) { return a = a * b; }
constexpr V3& operator*=(V3& a, float s) { return a = a * s; }
constexpr float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 normalize(V3 a) { return a * (1.0f / length(a)); }
constexpr float maxComp(V3 a) { return std::max(a.x, std::max(a.y, a.z)); }
inline float maxAbsComp(V3 a) { return std::max(std::fabs(a.x), std::max(std::fabs(a.y), std::fabs(a.z))); }
constexpr V3 vmin(V3 a, V3 b) { return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)}; }
constexpr V3 vmax(V3 a, V3 b) { return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}; }
// Rec. 709 luminance weights.
constexpr float luminance(V3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }
constexpr bool isBlack(V3 c) { return c.x == 0 && c.y == 0 && c.z == 0; }
inline bool isFinite(V3 c) { return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z); }

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.318309886183790671538f;

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
struct Frame {
  V3 t, b, n;
  Frame() = default;
  explicit Frame(V3 nn) : n(nn) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float bb = n.x * n.y * a;
    t = {1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x};
    b = {bb, sign + n.y * n.y * a, -n.y};
  }
  [[gnu::always_inline]] V3 toLocal(V3 v) const { return {dot(v, t), dot(v, b), dot(v, n)}; }
  [[gnu::always_inline]] V3 toWorld(V3 v) const { return v.x * t + v.y * b + v.z * n; }
};

// Robust ray origin offset: Wächter & Binder, "A Fast and Robust Method for Avoiding
// Self-Intersection", Ray Tracing Gems (2019) ch. 6. The origin is moved along the geometric
// normal n by a fixed number of float ulps (scale-independent far from 0) and, near 0 where ulps
// are tiny, by a fixed absolute amount. The chapter's constants (1/32, 1/65536) assume points
// computed from unit-magnitude data; `scale` is the magnitude of the data the point was computed
// from (the largest absolute vertex coordinate of its triangle, |centre| + radius of its sphere),
// which bounds the point's rounding error. A local scale, not the scene's extent: a thin pane at
// the origin of a large scene must get an offset far below its thickness.
inline V3 offsetRayOrigin(V3 p, V3 n, float scale = 1.0f) {
  constexpr float kIntScale = 256.0f;
  const float origin = scale * (1.0f / 32.0f), floatScale = scale * (1.0f / 65536.0f);
  V3 r;
  for (int i = 0; i < 3; ++i) {
    const int of = int(kIntScale * n[i]);
    const int32_t bits = std::bit_cast<int32_t>(p[i]);
    const float pi = std::bit_cast<float>(bits + (p[i] < 0 ? -of : of));
    r[i] = std::fabs(p[i]) < origin ? p[i] + floatScale * n[i] : pi;
  }
  return r;
}

}  // namespace sph::render
