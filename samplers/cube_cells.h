// Geometry of the separation methods: spherical triangles and quadrangles obtained by projecting
// pieces of a cube's faces from its centre (the paper's Fig. 1; facts in data/paper/facts.md).
//
// Canonical triangle T = {0 <= y <= x <= z}: the cube face z = 1 cut into eighths; area pi/12.
// Canonical quadrangle Q = {(1, y, z)/|.| : 0 <= y, z <= 1}: a quarter of face x = 1; area pi/6.
// Every cell is the image of T or Q under a signed permutation of the axes.
#pragma once
#include <array>
#include <vector>

#include "samplers/method.h"
#include "samplers/vec3.h"

namespace sph::cube {

enum class Shape { Triangle, Quadrangle };
enum class CellMap {
  Paper,     // the paper's maps (triangle: face point (v, v tan(u pi/4), 1); quadrangle: (1, tan(u pi/4), v))
  EqualArea  // exact equal-area maps of the same cells (closed forms derived in cube_cells.cpp)
};

// out[axis[k]] = sign[k] * canonical[k].
struct Cell {
  Shape shape;
  std::array<int, 3> axis;
  std::array<double, 3> sign;
  int slots;  // how many equal-probability slots the cell gets in its method
};

Vec3 toWorld(const Cell& c, Vec3 canonical);
Vec3 toCanonical(const Cell& c, Vec3 w);

// Area of the canonical cells.
double area(Shape s);

// Canonical-cell maps, (u, v) in [0,1]^2 -> unit vector in the canonical cell, and inverses.
Vec3 mapCanonical(Shape s, CellMap m, Point2 uv);
Point2 invertCanonical(Shape s, CellMap m, Vec3 canonical);
// Density w.r.t. solid angle of mapCanonical for uniform (u, v), at a canonical direction.
double densityCanonical(Shape s, CellMap m, Vec3 canonical);
// Whether a canonical-frame direction lies in the closed canonical cell (tolerance 1e-12).
bool inCanonical(Shape s, Vec3 canonical);

// Cell families.
std::vector<Cell> triangles(Domain d);  // 48 (sphere) / 24 (hemisphere)
std::vector<Cell> quadrangles(Domain d);  // 24 / 12
// Combined: triangles on the faces +-z, quadrangles on the side faces: 16 T + 16 Q / 8 T + 8 Q.
// areaProportional: a quadrangle gets 2 slots (it has twice the area), otherwise 1.
std::vector<Cell> combined(Domain d, bool areaProportional);

// The cell of `cells` that contains w (the one the separation methods' pdf uses), or -1.
// For families built above this is exact up to boundaries, where either neighbour is returned.
int locate(const std::vector<Cell>& cells, Vec3 w);

}  // namespace sph::cube
