// Point files: one direction "x,y,z" per line, as `discrepancy points` writes them. Read by every
// tool that takes a point set (discrepancy eval, quadrature), so they accept the same files and
// report the same file:line errors.
#pragma once
#include <istream>
#include <string>
#include <vector>

#include "samplers/vec3.h"

namespace sph {

struct PointFile {
  std::string name;
  std::vector<Vec3> points;
  std::vector<int> lines;  // source line of each point
  std::string where(size_t i) const { return name + ":" + std::to_string(lines[i]); }
};

// The one rule of every reader of point sets: a point is a unit vector to within this (what
// `discrepancy points` writes with %.17g meets it by nine orders of magnitude). A point off the
// sphere is an error, never silently normalised: D(N) and the quadrature errors are defined for
// points on the sphere, and a file of non-unit points is not the set its author meant.
inline constexpr double kPointUnitTolerance = 1e-9;

// Blank lines and lines starting with '#' are skipped, and an optional header "x,y,z" before the
// first point. Every field must be a finite number and every point of length 1 within
// unitTolerance. Throws std::invalid_argument naming the file and line ("name:line: ..."), or the
// file if it holds no point.
PointFile readPointFile(std::istream& in, const std::string& name, double unitTolerance = kPointUnitTolerance);
// The same from a file; "-" reads standard input. A directory or an unreadable file is an error.
PointFile readPointFile(const std::string& path, double unitTolerance = kPointUnitTolerance);

}  // namespace sph
