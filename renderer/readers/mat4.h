// The 4x4 affine matrix the scene readers compose transforms in: row-major, column vectors
// (p' = M p), double (the formats compose in float or double; the renderer's meshes are float:
// double keeps the composition from adding error).
#pragma once
#include <array>
#include <cstddef>

namespace sph::render::readers {

struct Mat4 {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // the identity
  double operator()(int r, int c) const { return m[size_t(r) * 4 + size_t(c)]; }
  double& operator()(int r, int c) { return m[size_t(r) * 4 + size_t(c)]; }
};

inline Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a(i, k) * b(k, j);
      r(i, j) = s;
    }
  return r;
}

}  // namespace sph::render::readers
